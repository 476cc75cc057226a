/**
 * Worker side: a window preview for codecs whose whole-clip picture is too slow for a moving
 * knob. On a 5 000-frame clip a whole-clip picture costs the worker 100–350 ms for `wavelet`,
 * `spiht` (even as a cut: the decode and the bone data alone are ~100 ms) and `lossless`, and
 * seconds for `primitives`. While the knob moves, only a window of frames around the playhead is
 * encoded and decoded (`Clip.slice`), and only that window's bone data goes to the page, which
 * splices it into the picture it holds (`spliceMotion`, motion-animation.ts). The page runs the
 * full encode once the knob rests, as it does after a `spiht` cut.
 *
 * The rule is per codec and clip, from measured speed: the newest picture (whole clip or
 * window) gives the worker's ms per frame for a picture — encode or cut, decode and bone data
 * (a window's figures come after it, `WindowDecode.figures`). A codec whose whole-clip picture would take longer than
 * PICTURE_BUDGET_MS is previewed, in a window of about that time, unless that window would be
 * half the clip or more. Without a measurement the clip is coded whole, which provides the
 * measurement.
 */
import type { CodecModule, CodecParams, EvaluationReport, WasmClip } from './wasm-codec.ts';
import type { ErrorReport } from './boundary-types.ts';
import type { FrameWindow, WindowFigures } from './codec-protocol.ts';

/**
 * Worker time a picture may take while the knob moves. The issue's target is a picture 100 ms
 * after the slider moves; the wait for the next display frame and its render take ~65–80 ms on
 * SwiftShader with two busy cores (bench:playground, `pictureFloorMedianMs`), which leaves about
 * this much for the worker. At ~0.06 ms per frame (wavelet) the window reaches
 * MAX_WINDOW_SECONDS; at primitives' slowest (~1 ms per frame) it is MIN_WINDOW_SECONDS.
 */
export const PICTURE_BUDGET_MS = 20;
/** Shortest window: under a quarter second the preview shows too little motion to judge. */
export const MIN_WINDOW_SECONDS = 0.25;
/** Longest window: 2.5 s (300 frames at 120 fps) is enough to judge while dragging. */
export const MAX_WINDOW_SECONDS = 2.5;
/** The window starts this share of its length before the playhead, so playback runs into it. */
const LEAD_SHARE = 0.1;

/** Which frames to preview: `frames` frames (at most the clip) starting shortly before `playhead`. */
export function windowAround(playhead: number, frames: number, clipFrames: number): FrameWindow {
  const frameCount = Math.max(1, Math.min(Math.round(frames), clipFrames));
  const wanted = Math.round(playhead) - Math.round(frameCount * LEAD_SHARE);
  const firstFrame = Math.min(Math.max(wanted, 0), clipFrames - frameCount);
  return { firstFrame, frameCount };
}

/**
 * A window's decode, and what its figures are measured from. The figures (the error
 * computation: half a window picture's time or more) are asked once the picture is on screen,
 * as a whole clip's are, so they do not delay it. Holds WASM clips: `free()` it.
 */
export class WindowDecode {
  private measured: WindowFigures | undefined;

  constructor(
    /** The window's frames alone, decoded. */
    readonly decoded: WasmClip,
    /** The original's same frames. */
    private readonly part: WasmClip,
    readonly stream: Uint8Array,
    readonly window: FrameWindow,
    private readonly measure: (part: WasmClip, decoded: WasmClip) => Omit<WindowFigures, keyof FrameWindow>,
  ) {}

  /** The window's own figures, measured on the first call. */
  figures(): WindowFigures {
    this.measured ??= { ...this.window, ...this.measure(this.part, this.decoded) };
    return this.measured;
  }

  free(): void {
    this.decoded.free();
    this.part.free();
  }
}

/** Encodes and decodes `window` of `clip` alone; its figures are those of its own stream. */
export function decodeWindow(module: CodecModule, clip: WasmClip, codec: string, params: CodecParams, window: FrameWindow): WindowDecode {
  const part = clip.slice(window.firstFrame, window.frameCount);
  try {
    const started = performance.now();
    const stream = module.encodeClip(part, codec, JSON.stringify(params));
    const encodeMs = performance.now() - started;
    const decoded = module.decodeStream(stream);
    const decodeMs = performance.now() - started - encodeMs;
    const kept = stream.slice(); // the worker's answer moves `stream` to the page
    return new WindowDecode(decoded, part, stream, window, (original, decodedWindow) => {
      const report = JSON.parse(module.measureDecoded(original, codec, JSON.stringify(params), kept, decodedWindow, encodeMs, decodeMs)) as EvaluationReport;
      return { cr: report.cr, kbps: report.kbps, errMeanCm: report.pos_err_mean_cm, errMaxCm: report.pos_err_max_cm, encodeMs };
    });
  } catch (error) {
    part.free();
    throw error;
  }
}

/**
 * The frames of `stream` (an encode of `clip` whose segments decode alone, e.g. a `spiht` cut)
 * that `window` touches: those segments decoded and nothing else, so a cut costs no encode and
 * shows exactly the cut's frames there. The window grows to whole segments; its figures are
 * those segments' own (payload bytes, errors against the clip's same frames).
 */
export function decodeStreamWindow(module: CodecModule, clip: WasmClip, stream: Uint8Array, window: FrameWindow): WindowDecode {
  const decoder = new module.StreamDecoder(stream);
  try {
    const end = window.firstFrame + window.frameCount;
    const segments = Array.from({ length: decoder.segmentCount }, (_, i) => i).filter((i) => {
      const first = decoder.segmentFirstFrame(i)!;
      return first < end && first + decoder.segmentFrameCount(i)! > window.firstFrame;
    });
    const firstFrame = decoder.segmentFirstFrame(segments[0])!;
    const last = segments[segments.length - 1];
    const frameCount = decoder.segmentFirstFrame(last)! + decoder.segmentFrameCount(last)! - firstFrame;
    const channels = decoder.channelCount;
    // Samples of the whole clip's length, filled only where the window is: toClip wants a whole stream's.
    const samples = new Float32Array(decoder.frameCount * channels);
    let bytes = 0;
    for (const i of segments) {
      const offset = decoder.segmentOffset(i)!;
      const length = decoder.segmentLength(i)!;
      samples.set(decoder.decodeSegment(i, stream.subarray(offset, offset + length)), decoder.segmentFirstFrame(i)! * channels);
      bytes += length;
    }
    const whole = decoder.toClip(samples);
    const decoded = whole.slice(firstFrame, frameCount);
    whole.free();
    const seconds = frameCount / clip.frameRate;
    return new WindowDecode(decoded, clip.slice(firstFrame, frameCount), stream, { firstFrame, frameCount }, (original, decodedWindow) => {
      const errors = JSON.parse(original.errorAgainst(decodedWindow)) as ErrorReport;
      const cr = (channels * frameCount * 4) / bytes;
      return { cr, kbps: (bytes * 8) / 1000 / seconds, errMeanCm: errors.pos_err_mean_cm, errMaxCm: errors.pos_err_max_cm, encodeMs: 0 };
    });
  } finally {
    decoder.free();
  }
}

/** Measured picture speed per clip and codec, and the windows it calls for. */
export class WindowPreviews {
  private readonly msPerFrame = new Map<string, number>();

  /** Records a picture of `frames` frames (the whole clip or a window) that took the worker `pictureMs`. */
  notePicture(clipKey: string, codec: string, frames: number, pictureMs: number): void {
    if (frames > 0 && pictureMs >= 0) this.msPerFrame.set(key(clipKey, codec), pictureMs / frames);
  }

  /** The window to preview at `playhead`, or undefined when the codec pictures the whole clip fast enough. */
  window(clipKey: string, codec: string, clipFrames: number, fps: number, playhead: number): FrameWindow | undefined {
    const perFrame = this.msPerFrame.get(key(clipKey, codec));
    if (perFrame === undefined || perFrame * clipFrames <= PICTURE_BUDGET_MS) return undefined;
    const frames = Math.min(Math.max(PICTURE_BUDGET_MS / perFrame, MIN_WINDOW_SECONDS * fps), MAX_WINDOW_SECONDS * fps);
    // A window of half the clip or more saves at most half the time: the whole clip is worth it.
    if (frames * 2 > clipFrames) return undefined;
    return windowAround(playhead, frames, clipFrames);
  }

  release(clipKey: string): void {
    for (const k of [...this.msPerFrame.keys()]) if (k.startsWith(`${clipKey}\n`)) this.msPerFrame.delete(k);
  }
}

function key(clipKey: string, codec: string): string {
  return `${clipKey}\n${codec}`;
}

/**
 * Worker side: a window preview for codecs too slow to encode a whole clip per knob position
 * (`primitives` costs ~1 ms per frame in WASM, ~5 s on a 5 000-frame clip). While the knob
 * moves, only a window of frames around the playhead is encoded and decoded (`Clip.slice`),
 * and that decode is spliced (`Clip.spliceFrames`) into the previous whole-clip decode of the
 * same codec — or the original where there is none — so the viewer still gets a whole clip and
 * shows the new knob value where the user is looking. The page runs the full encode once the
 * knob rests, as it does after a `spiht` cut.
 *
 * The rule is per codec and clip, from measured speed: the newest real encode (full or window)
 * gives ms per frame; a codec whose whole-clip encode would take longer than SLOW_ENCODE_MS is
 * previewed. Without a measurement the clip is encoded whole, which provides the measurement.
 */
import type { CodecModule, CodecParams, EvaluationReport, WasmClip } from './wasm-codec.ts';
import type { WindowFigures } from './codec-protocol.ts';

/**
 * Whole-clip encodes above this are previewed. wavelet and lossless take 60–130 ms on the
 * benchmark's 5 000 frames (the worker's round trip ~60–210 ms) and stay direct; primitives
 * takes 0.2–5 s depending on Et.
 */
export const SLOW_ENCODE_MS = 250;
/**
 * Encode time a window may take. The issue's target is a picture 100 ms after the slider
 * moves; bone data for 5 000 frames (~25 ms), the transfer and the wait for the next display
 * frame take the rest. At primitives' slowest (~0.9 ms per frame, Et = 0.01) that is ~65
 * frames; at Et = 0.5 (~0.05 ms per frame) the window reaches MAX_WINDOW_SECONDS.
 */
export const WINDOW_ENCODE_BUDGET_MS = 60;
/** Shortest window: under a quarter second the preview shows too little motion to judge. */
export const MIN_WINDOW_SECONDS = 0.25;
/** Longest window: 2.5 s (300 frames at 120 fps) is enough to judge while dragging. */
export const MAX_WINDOW_SECONDS = 2.5;
/** The window starts this share of its length before the playhead, so playback runs into it. */
const LEAD_SHARE = 0.1;

export interface FrameWindow {
  firstFrame: number;
  frameCount: number;
}

/** Which frames to preview: `frames` frames (at most the clip) starting shortly before `playhead`. */
export function windowAround(playhead: number, frames: number, clipFrames: number): FrameWindow {
  const frameCount = Math.max(1, Math.min(Math.round(frames), clipFrames));
  const wanted = Math.round(playhead) - Math.round(frameCount * LEAD_SHARE);
  const firstFrame = Math.min(Math.max(wanted, 0), clipFrames - frameCount);
  return { firstFrame, frameCount };
}

export interface WindowDecode {
  /** The whole clip: the window's decode inside `base`. The caller frees it. */
  spliced: WasmClip;
  stream: Uint8Array;
  figures: WindowFigures;
}

/**
 * Encodes and decodes `window` of `clip` alone and splices that decode into `base` (a decode of
 * the whole clip, or the clip itself). The figures are the window's, measured on its own stream.
 */
export function decodeWindow(
  module: CodecModule,
  clip: WasmClip,
  base: WasmClip,
  codec: string,
  params: CodecParams,
  window: FrameWindow,
): WindowDecode {
  const part = clip.slice(window.firstFrame, window.frameCount);
  try {
    const started = performance.now();
    const stream = module.encodeClip(part, codec, JSON.stringify(params));
    const encodeMs = performance.now() - started;
    const decoded = module.decodeStream(stream);
    const decodeMs = performance.now() - started - encodeMs;
    try {
      const spliced = base.spliceFrames(decoded, window.firstFrame);
      const measured = JSON.parse(module.measureDecoded(part, codec, JSON.stringify(params), stream, decoded, encodeMs, decodeMs)) as EvaluationReport;
      const figures: WindowFigures = {
        ...window,
        cr: measured.cr,
        kbps: measured.kbps,
        errMeanCm: measured.pos_err_mean_cm,
        errMaxCm: measured.pos_err_max_cm,
        encodeMs,
      };
      return { spliced, stream, figures };
    } finally {
      decoded.free();
    }
  } finally {
    part.free();
  }
}

/** Measured encode speed per clip and codec, and the windows it calls for. */
export class WindowPreviews {
  private readonly msPerFrame = new Map<string, number>();

  /** Records a real encode (not a cut) of `frames` frames that took `encodeMs`. */
  noteEncode(clipKey: string, codec: string, frames: number, encodeMs: number): void {
    if (frames > 0 && encodeMs >= 0) this.msPerFrame.set(key(clipKey, codec), encodeMs / frames);
  }

  /** The window to preview at `playhead`, or undefined when the codec encodes the clip fast enough. */
  window(clipKey: string, codec: string, clipFrames: number, fps: number, playhead: number): FrameWindow | undefined {
    const perFrame = this.msPerFrame.get(key(clipKey, codec));
    if (perFrame === undefined || perFrame * clipFrames <= SLOW_ENCODE_MS) return undefined;
    const frames = Math.min(Math.max(WINDOW_ENCODE_BUDGET_MS / perFrame, MIN_WINDOW_SECONDS * fps), MAX_WINDOW_SECONDS * fps);
    if (frames >= clipFrames) return undefined;
    return windowAround(playhead, frames, clipFrames);
  }

  release(clipKey: string): void {
    for (const k of [...this.msPerFrame.keys()]) if (k.startsWith(`${clipKey}\n`)) this.msPerFrame.delete(k);
  }
}

function key(clipKey: string, codec: string): string {
  return `${clipKey}\n${codec}`;
}

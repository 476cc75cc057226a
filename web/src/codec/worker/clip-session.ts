/**
 * A loaded clip and everything the worker derived from it, in one object, so dropping a clip
 * cannot forget a cache: replacing or releasing it frees the session with one `free()`.
 */
import type { CodecModule, CodecParams, EvaluationReport, WasmClip } from '../wasm-codec.ts';
import { DecodedFigures } from '../decoded-figures.ts';
import { EmbeddedCuts } from '../embedded-cuts.ts';
import type { FrameWindow, WindowFigures } from '../codec-protocol.ts';
import { WindowPreviews, type WindowDecode } from '../window-preview.ts';

/** The views that encode the clip once and reuse that stream while their settings stay. */
export type SourcePurpose = 'crowd' | 'streaming';

/**
 * Streams kept per purpose, newest used last: an error-bounded crowd encodes once per bound
 * level and moving the camera mostly revisits levels (at most 12 characters, so 12 levels).
 */
const SOURCES_KEPT = 12;

/** A `decode`'s parameters, stream and timings, so a `measure` of its picture need not encode again. */
export interface DecodedPicture {
  params: CodecParams;
  stream: Uint8Array;
  encodeMs: number;
  decodeMs: number;
}

export class ClipSession {
  /** The newest whole-clip decode (never a window preview): exported as BVH. */
  private decoded: WasmClip | undefined;
  /** The newest window preview, when it came after the newest whole-clip decode: its figures are asked next. */
  private window: WindowDecode | undefined;
  private readonly sources = new Map<SourcePurpose, Map<string, Uint8Array>>();
  // The helpers below are keyed by clip; each session has its own, holding this clip only.
  private readonly cuts = new EmbeddedCuts();
  private readonly pictures = new DecodedFigures();
  private readonly previews = new WindowPreviews();

  constructor(
    private readonly key: string,
    readonly clip: WasmClip,
  ) {}

  /** Releases the WASM objects the session owns: the clip and its kept decode. */
  free(): void {
    this.clip.free();
    this.decoded?.free();
    this.decoded = undefined;
    this.dropWindow();
  }

  /** An embedded codec's knob value as a cut of one cached encode, or undefined (embedded-cuts.ts). */
  cut(module: CodecModule, codec: string, params: CodecParams): Uint8Array | undefined {
    return this.cuts.cut(module, this.key, this.clip, codec, params);
  }

  /** Records a picture's worker time, the measured speed that decides on window previews. */
  notePicture(codec: string, frames: number, pictureMs: number): void {
    this.previews.notePicture(this.key, codec, frames, pictureMs);
  }

  /** The frames to preview at `playhead`, or undefined when `codec` pictures the whole clip fast enough. */
  previewWindow(codec: string, playhead: number): FrameWindow | undefined {
    return this.previews.window(this.key, codec, this.clip.frameCount, this.clip.frameRate, playhead);
  }

  /**
   * Keeps `clip` (the session now owns it) as the newest whole-clip decode; with `picture`, its
   * figures can be reported later without an encode, otherwise older figures are dropped.
   */
  keepDecoded(codec: string, clip: WasmClip, picture?: DecodedPicture): void {
    this.decoded?.free();
    this.decoded = clip;
    this.dropWindow();
    if (picture === undefined) this.pictures.release(this.key);
    else this.pictures.keep(this.key, codec, picture.params, picture.stream, picture.encodeMs, picture.decodeMs);
  }

  /** Keeps `preview` (the session now owns it) as the newest picture, until its figures are asked or a later one comes. */
  keepWindow(preview: WindowDecode): void {
    this.dropWindow();
    this.window = preview;
  }

  /** The figures of the newest window preview. */
  windowFigures(): WindowFigures {
    if (this.window === undefined) throw new Error('no window preview since the last whole-clip decode');
    return this.window.figures();
  }

  private dropWindow(): void {
    this.window?.free();
    this.window = undefined;
  }

  /** The report of the newest decode when it is exactly `codec` with `params`, else undefined. */
  pictureReport(module: CodecModule, codec: string, params: CodecParams): EvaluationReport | undefined {
    return this.pictures.report(module, this.key, this.clip, this.decoded, codec, params);
  }

  /** The newest whole-clip decode as BVH text. */
  decodedBvh(): string {
    if (this.decoded === undefined) throw new Error('nothing decoded yet for this clip: move the knob first');
    return this.decoded.toBvh();
  }

  /** The clip encoded with `codec` and `params` for `purpose`; one of the last `SOURCES_KEPT` such encodes when it is kept. */
  sourceStream(purpose: SourcePurpose, module: CodecModule, codec: string, params: CodecParams): Uint8Array {
    const settings = JSON.stringify({ codec, params });
    let kept = this.sources.get(purpose);
    if (kept === undefined) this.sources.set(purpose, (kept = new Map()));
    const stream = kept.get(settings) ?? module.encodeClip(this.clip, codec, JSON.stringify(params));
    kept.delete(settings);
    kept.set(settings, stream);
    if (kept.size > SOURCES_KEPT) kept.delete(kept.keys().next().value!);
    return stream;
  }
}

/** The loaded clips by the page's clip key, one session each (the page keeps several at once). */
export class ClipSessions {
  private readonly sessions = new Map<string, ClipSession>();

  /** Makes `clip` the loaded clip `key`, freeing the session loaded there before. */
  open(key: string, clip: WasmClip): ClipSession {
    this.release(key);
    const session = new ClipSession(key, clip);
    this.sessions.set(key, session);
    return session;
  }

  get(key: string): ClipSession {
    const session = this.sessions.get(key);
    if (session === undefined) throw new Error(`clip ${key} is not loaded`);
    return session;
  }

  /** Frees the session of `key`, if one is loaded. */
  release(key: string): void {
    this.sessions.get(key)?.free();
    this.sessions.delete(key);
  }
}

/**
 * The playground's knob session, without DOM: the clip on screen, the codec and parameters
 * coding it, and one generation counter. Every move — a pick, a join, a codec or knob change —
 * bumps the generation; work started under an older one never reaches the screen, so one
 * guard (`unlessStale`) stands where a pick counter, a picture counter and per-call key/codec
 * checks stood. Clip work (reading, joining) gives way only to a later clip move: moving the
 * knob while a clip loads codes the new clip with the new knob value.
 *
 * Per knob position: `decode` (the picture), then, once it is drawn, `measure` (its figures,
 * no second encode).
 * The worker may answer with an approximation — a `spiht` cut of one encode, or a window
 * preview of a codec too slow to picture the whole clip (window-preview.ts; a `spiht` cut is
 * then decoded only there), which this session splices into the picture it holds
 * (window-picture.ts) — and the direct encode follows once the knob has rested
 * `REST_BEFORE_DIRECT_ENCODE_MS`.
 */
import { StaleRequestError, type CodecClient } from '../codec/codec-client.ts';
import type { CodecDescription, CodecParams, EvaluationReport } from '../codec/wasm-codec.ts';
import type { LibraryClip } from '../library/clip-library.ts';
import type { RiggedMotion } from '../viewer/motion-animation.ts';
import { formatCm, formatRatio } from './figures.ts';
import { LatencyMeter, type LatencySummary } from './latency-meter.ts';
import { asRigged, type PlaygroundClip, type PlaygroundMotion } from './panel.ts';
import { WindowPicture } from './window-picture.ts';

/** An approximation is replaced by the direct encode once the knob rests this long. */
export const REST_BEFORE_DIRECT_ENCODE_MS = 200;

/** A knob position's final result (not an approximation): what exports and plots use. */
export interface KnobResult {
  clip: PlaygroundClip;
  codec: CodecDescription;
  knobValue: number | string;
  stream: Uint8Array;
  report: EvaluationReport;
}

/** What the session tells the page. */
export interface SessionEvents {
  /** Shows a busy label while `work` runs (busy-indicator.ts). */
  track<T>(label: string, work: Promise<T>): Promise<T>;
  status(text: string): void;
  /** A new clip is on screen (the viewer and panels take it). */
  clip(clip: PlaygroundClip): void;
  /** Puts the decoded motion on screen; resolves with the time of the first render showing it. */
  picture(decoded: RiggedMotion): Promise<number>;
  /** The frame on screen: where a window preview goes. */
  playhead(): number;
  figures(report: EvaluationReport): void;
  /** A window preview is on screen: the whole-clip figures are the previous encode's. */
  figuresStale(): void;
  latency(summary: LatencySummary | undefined): void;
  result(result: KnobResult): void;
  /** Whether a codec that needs the primitive database can run. */
  hasDatabase(): boolean;
  /** A failure of work no caller awaits (the direct encode after the knob rests). */
  error(error: unknown): void;
}

export class KnobSession {
  /** Slider → first render of the new motion (the page's own figure). */
  readonly latency = new LatencyMeter();
  /** Request → decoded motion back from the worker: the codec's share of `latency`. */
  readonly roundTrip = new LatencyMeter();
  /** Slider → the direct encode's picture, where `latency` ended at an approximation. */
  readonly exactLatency = new LatencyMeter();
  private generation = 0;
  /** The generation of the newest clip move: clip work started before it is dropped. */
  private clipMove = 0;
  private current: PlaygroundClip | undefined;
  private codec: CodecDescription | undefined;
  private params: CodecParams | undefined;
  private directEncodeTimer: ReturnType<typeof setTimeout> | undefined;
  /** The newest pick's key until a clip shows: a superseded read of that same clip must not release it. */
  private newestPick: string | undefined;
  /** The newest whole-clip picture put on screen and its codec: a window preview of that codec splices into it. */
  private wholePicture: { codec: string; motion: PlaygroundMotion } | undefined;
  private readonly windowPicture = new WindowPicture();

  constructor(
    private readonly client: CodecClient,
    private readonly events: SessionEvents,
  ) {}

  get clip(): PlaygroundClip | undefined {
    return this.current;
  }

  /** The generation now; a join started under it stands until the next clip move. */
  get now(): number {
    return this.generation;
  }

  /** Whether a clip was ever picked, dropped or joined (the page opens one only if not). */
  get clipMoved(): boolean {
    return this.clipMove > 0;
  }

  /** Whether no clip move came after generation `at` (the join panel's check). */
  clipStillWanted(at: number): boolean {
    return at >= this.clipMove;
  }

  /** Reads a library or dropped clip into the worker and puts it on screen; a later clip move wins. */
  async open(pick: LibraryClip): Promise<void> {
    const at = this.move(true);
    const wanted = () => this.clipStillWanted(at);
    this.newestPick = pick.key;
    this.events.status(`Reading ${pick.label}…`);
    let motion;
    try {
      const source = await this.unlessStale(this.events.track(`Reading ${pick.label}…`, pick.load()), wanted);
      if (source === undefined) return;
      const loadClip = this.client.call({ kind: 'loadClip', clipKey: pick.key, source, rig: true }, 'load');
      motion = await this.unlessStale(this.events.track(`Parsing ${pick.label}…`, loadClip), wanted);
    } catch (error) {
      if (!wanted()) return;
      // The previous clip stays on screen; the message says what was wrong.
      const still = this.current;
      this.events.status(still ? `Could not open ${pick.label}; still showing ${still.name}.` : `Could not open ${pick.label}. No clip open.`);
      throw new Error(`Could not open ${pick.label}: ${error instanceof Error ? error.message : String(error)}`);
    }
    if (motion === undefined) {
      if (pick.key !== this.current?.key && pick.key !== this.newestPick) void this.client.call({ kind: 'releaseClip', clipKey: pick.key });
      return;
    }
    await this.show({ key: pick.key, name: motion.info.clip, skeleton: pick.skeleton, fps: pick.fps ?? motion.frameRate, motion: asRigged(motion) });
  }

  /** Puts a clip the worker holds (a join) on screen unless a clip move came after generation `at`. */
  async showJoined(clip: PlaygroundClip, at: number): Promise<void> {
    if (!this.clipStillWanted(at)) {
      void this.client.call({ kind: 'releaseClip', clipKey: clip.key });
      return;
    }
    await this.show(clip);
  }

  /** A codec picked, with its parameters; `inputAt` when a user's input asked for it. */
  async setCodec(codec: CodecDescription, params: CodecParams, inputAt?: number): Promise<void> {
    this.codec = codec;
    this.resetMeters();
    await this.setParams(params, inputAt);
  }

  /** A knob or parameter move: supersedes all knob work in flight. */
  async setParams(params: CodecParams, inputAt?: number): Promise<void> {
    this.params = params;
    await this.encode(this.move(false), inputAt);
  }

  /** Codes the current knob position again (a database just loaded makes the codec usable). */
  async refresh(): Promise<void> {
    await this.encode(this.move(false), performance.now());
  }

  /** A clip move supersedes everything in flight; a knob move supersedes knob work only. */
  private move(clip: boolean): number {
    clearTimeout(this.directEncodeTimer);
    this.generation++;
    if (clip) this.clipMove = this.generation;
    return this.generation;
  }

  /** `work`'s answer, or undefined when it was superseded (by the worker's lane or by a move). */
  private async unlessStale<T>(work: Promise<T>, stillWanted: () => boolean): Promise<T | undefined> {
    try {
      const value = await work;
      return stillWanted() ? value : undefined;
    } catch (error) {
      if (error instanceof StaleRequestError || !stillWanted()) return undefined;
      throw error;
    }
  }

  private async show(next: PlaygroundClip): Promise<void> {
    const at = this.move(true);
    this.newestPick = undefined;
    const previous = this.current;
    if (previous !== undefined && previous.key !== next.key) void this.client.call({ kind: 'releaseClip', clipKey: previous.key });
    this.current = next;
    this.wholePicture = undefined;
    this.resetMeters();
    this.events.clip(next);
    this.events.status(describeClip(next));
    await this.encode(at);
  }

  private resetMeters(): void {
    for (const meter of [this.latency, this.roundTrip, this.exactLatency]) meter.reset();
    this.events.latency(undefined);
  }

  private async encode(at: number, inputAt?: number): Promise<void> {
    const { current: clip, codec, params } = this;
    if (clip === undefined || codec === undefined || params === undefined) return;
    if (codec.capabilities.needsDatabase && !this.events.hasDatabase()) {
      this.events.status('Build or load a primitive database (next to the codec) to encode with primitives.');
      return;
    }
    const wanted = () => this.generation === at;
    const knobValue = params[codec.knob];
    const started = performance.now();
    const request = { kind: 'decode', clipKey: clip.key, codec: codec.name, params, rig: true, embeddedCut: true, previewFrame: this.events.playhead() } as const;
    const answer = await this.unlessStale(this.events.track(`Encoding with ${codec.name}…`, this.client.call(request, 'preview')), wanted);
    if (answer === undefined) return;
    const { decoded, stream, cut, window } = answer;
    const codecMs = performance.now() - started;
    if (inputAt !== undefined) this.roundTrip.record(codecMs);
    const shownAt = await this.events.picture(this.pictureOf(clip, codec.name, asRigged(decoded), window?.firstFrame));
    if (inputAt !== undefined) this.latency.record(shownAt - inputAt);
    this.events.latency(this.latency.summary());
    if (!wanted()) return;
    // The figures of the picture on screen, asked only once it is drawn: on a machine with few
    // cores, measuring while the picture renders slowed it by about one frame (bench:playground,
    // pageAfterAnswerMs). A whole clip's: the worker measures the stream it just decoded. A window
    // preview's: the window's own; the whole clip's wait for the direct encode.
    const windowFigures = window && this.client.call({ kind: 'windowFigures', clipKey: clip.key }, 'report');
    const figures = window ? undefined : this.client.call({ kind: 'measure', clipKey: clip.key, codec: codec.name, params, ofPicture: true }, 'report');
    const describe = `${describeClip(clip)} · ${codec.name} ${codec.knob}=${knobValue}`;
    const frames = window && `preview of frames ${window.firstFrame}–${window.firstFrame + window.frameCount - 1}`;
    const approximation = cut ? ['cut of one encode', frames].filter(Boolean).join(', ') : frames;
    const shownAfter = `shown after ${Math.round(codecMs)} ms; the full encode follows when the knob rests`;
    if (approximation === undefined) {
      this.events.status(`${describe} decoded in ${Math.round(codecMs)} ms`);
    } else {
      this.events.status(`${describe}: ${approximation} ${shownAfter}`);
      if (window) this.events.figuresStale();
      const shown = `its ${approximation} was on screen after ${Math.round(codecMs)} ms`;
      this.directEncodeTimer = setTimeout(() => void this.encodeDirectly(at, inputAt, describe, shown).catch((error: unknown) => this.events.error(error)), REST_BEFORE_DIRECT_ENCODE_MS);
    }
    if (windowFigures !== undefined) {
      // Superseded (stale) once the direct encode is asked: its status then stands.
      const measured = await this.unlessStale(windowFigures, wanted);
      if (measured === undefined) return;
      const own = `window only: ${formatRatio(measured.cr)}, mean error ${formatCm(measured.errMeanCm)}, max ${formatCm(measured.errMaxCm)}`;
      this.events.status(`${describe}: ${approximation} (${own}; the figures below are the previous full encode's) ${shownAfter}`);
      return;
    }
    const report = figures && (await this.unlessStale(figures, wanted));
    if (report === undefined) return;
    this.events.figures(report);
    if (approximation === undefined) this.events.result({ clip, codec, knobValue, stream, report });
  }

  /**
   * The motion to show for a decode: a whole clip as it is (and the base of later windows), a
   * window from `windowStart` spliced into the newest whole-clip picture of the same codec, else
   * into the original.
   */
  private pictureOf(clip: PlaygroundClip, codec: string, decoded: PlaygroundMotion, windowStart?: number): PlaygroundMotion {
    if (windowStart === undefined) {
      this.wholePicture = { codec, motion: decoded };
      return decoded;
    }
    const base = this.wholePicture?.codec === codec ? this.wholePicture.motion : clip.motion;
    return this.windowPicture.show(base, decoded, windowStart);
  }

  /** The direct encode of a knob position first shown as an approximation: picture, figures, result. */
  private async encodeDirectly(at: number, inputAt: number | undefined, describe: string, shown: string): Promise<void> {
    const { current: clip, codec, params } = this;
    if (clip === undefined || codec === undefined || params === undefined) return;
    const wanted = () => this.generation === at;
    const request = { kind: 'evaluate', clipKey: clip.key, codec: codec.name, params, rig: true } as const;
    const result = await this.unlessStale(this.events.track(`Encoding with ${codec.name}…`, this.client.call(request, 'report')), wanted);
    if (result === undefined) return;
    const shownAt = await this.events.picture(this.pictureOf(clip, codec.name, asRigged(result.decoded)));
    if (inputAt !== undefined) this.exactLatency.record(shownAt - inputAt);
    if (!wanted()) return;
    this.events.status(`${describe} encoded directly (${shown})`);
    this.events.figures(result.report);
    this.events.result({ clip, codec, knobValue: params[codec.knob], stream: result.stream, report: result.report });
  }
}

/** The clip on screen in the status line; a joined clip says where its transition is. */
export function describeClip(clip: PlaygroundClip): string {
  const { motion } = clip;
  const join = clip.join ? ` (joined: ${clip.join.summary})` : '';
  const height = `rest height ${Math.round(motion.info.rest_height_cm)} cm`;
  return `${clip.name}: ${motion.frameCount} frames, ${motion.jointCount} joints, ${clip.fps} fps, ${height}${join}`;
}

/**
 * Produces a trial's stimuli with the WASM codec in the worker during the session. `load`
 * first brings everything the session needs into the worker — the codec, every protocol clip,
 * the primitive database (from the build folder, or trained here on the dev server) — with
 * progress for the loading screen, so nothing is downloaded once trials run. Each trial's
 * clip is then encoded+decoded at its knob value; results are cached by (clip, codec,
 * params), so preparing the possible next trials while the current one plays makes the next
 * screen instant.
 */
import type { CodecClient } from '../codec/codec-client.ts';
import type { SkeletonMotion } from '../codec/codec-protocol.ts';
import { buildLibraryDatabase, THESIS_TRAINING_CLIPS } from '../codec/primitive-database.ts';
import type { CodecParams } from '../codec/wasm-codec.ts';
import { loadIndexedClip } from '../library/clip-library.ts';
import type { LibraryIndex, LibraryIndexEntry } from '../library/library-index.ts';
import { fetchBytes } from '../site/fetch-progress.ts';
import { sha256Hex } from '../site/sha256.ts';
import type { SiteDatabase } from '../site/site-manifest.ts';
import type { Protocol } from './protocol.ts';
import type { TrialSpec } from './trial-plan.ts';

/** The loading screen's steps, in order. */
export type LoadStep = 'codec' | 'clips' | 'database';

/** Progress of `load`: bytes where they are known, and which steps are done. */
export interface LoadProgress {
  step: LoadStep;
  /** Bytes of this step downloaded so far, and expected (null when the site does not say). */
  bytesDone: number;
  bytesTotal: number | null;
  done: boolean;
}

export interface PreparedMotion {
  motion: SkeletonMotion;
  cr: number | null;
}

export interface Stimulus {
  original: SkeletonMotion;
  /** The compressed version at the trial's knob value. */
  test: PreparedMotion;
  /** Crowd layouts: the characters behind, each at its own knob value. */
  crowd: PreparedMotion[];
  fps: number;
  /** SHA-256 of the primitive database the stimuli were encoded with; null for codecs without one. */
  databaseSha256: string | null;
}

export function codecParamsOf(trial: TrialSpec, knobValue = trial.knobValue): CodecParams {
  return { ...trial.params, [trial.knob]: knobValue };
}

export class StimulusPreparer {
  private readonly originals = new Map<string, { motion: SkeletonMotion; fps: number }>();
  private readonly decoded = new Map<string, Promise<PreparedMotion>>();
  private readonly entries: Map<string, LibraryIndexEntry>;
  private databaseSha256: string | null = null;

  /** `database`: the one the build folder ships for this protocol, if any. */
  constructor(
    private readonly client: CodecClient,
    private readonly protocol: Protocol,
    private readonly index: LibraryIndex,
    private readonly database: SiteDatabase | undefined,
  ) {
    this.entries = new Map(index.clips.map((entry) => [entry.id, entry]));
    const missing = protocol.stimuli.clips.filter((c) => !this.entries.has(c.file));
    if (missing.length > 0) {
      throw new Error(`stimuli.clips: ${missing.map((c) => `"${c.file}"`).join(', ')} not in the data folder (${index.folder ?? 'this build'})`);
    }
  }

  /**
   * Loads the codec, every clip and the database; a failure names the step that failed. The
   * downloads start at once, beside the codec's own download and compile, and reach the worker
   * once it is ready.
   */
  async load(onProgress: (progress: LoadProgress) => void): Promise<void> {
    const tell = (step: LoadStep, bytesDone: number, bytesTotal: number | null, done = false) => onProgress({ step, bytesDone, bytesTotal, done });
    const codec = runStep('codec', () => this.checkCodec()).then(() => tell('codec', 0, null, true));

    const clips = this.protocol.stimuli.clips;
    const sizes = clips.map((c) => this.entries.get(c.file)!.stream?.bytes ?? null);
    const total = sizes.every((b) => b !== null) ? sizes.reduce((a, b) => a! + b!, 0) : null;
    const done = clips.map(() => 0);
    const sum = () => done.reduce((a, b) => a + b, 0);
    const originals = runStep('clips', () => Promise.all(clips.map(async (clip, i) => {
      const entry = this.entries.get(clip.file)!;
      const source = await loadIndexedClip(entry, (bytes) => {
        done[i] = bytes;
        tell('clips', sum(), total);
      });
      await codec;
      const motion = await this.client.call({ kind: 'loadClip', clipKey: `study:${clip.id}`, source });
      this.originals.set(clip.id, { motion, fps: entry.fps ?? motion.frameRate });
    }))).then(() => tell('clips', sum(), total, true));

    const database = !this.needsDatabase()
      ? Promise.resolve()
      : runStep('database', () => this.loadDatabase(codec, (bytes) => tell('database', bytes, this.database?.bytes ?? null)))
        .then(() => tell('database', this.database?.bytes ?? 0, this.database?.bytes ?? null, true));
    await Promise.all([codec, originals, database]);
  }

  private async checkCodec(): Promise<void> {
    const codecs = await this.client.call({ kind: 'listCodecs' });
    const codec = codecs.find((c) => c.name === this.protocol.stimuli.codec);
    if (codec === undefined) {
      throw new Error(`stimuli.codec: codec "${this.protocol.stimuli.codec}" is not registered; available: ${codecs.map((c) => c.name).join(', ')}`);
    }
    if (!codec.params.some((p) => p.name === this.protocol.stimuli.knob)) {
      throw new Error(`stimuli.knob: codec "${codec.name}" has no parameter "${this.protocol.stimuli.knob}"`);
    }
  }

  /** The `primitives` codec cannot encode without a database; other codecs need none. */
  needsDatabase(): boolean {
    const { codec, primitiveDatabase } = this.protocol.stimuli;
    return codec === 'primitives' || primitiveDatabase !== undefined;
  }

  /**
   * The build's database (checked against its SHA-256), or, on the dev server, one trained
   * here; either goes to the worker once `codec` (its start) resolved.
   */
  private async loadDatabase(codec: Promise<void>, onBytes: (bytes: number) => void): Promise<void> {
    if (this.database !== undefined) {
      const bytes = await fetchBytes(this.database.file, onBytes);
      const sha256 = await sha256Hex(bytes);
      if (sha256 !== this.database.sha256) throw new Error(`${this.database.file}: the download is damaged (SHA-256 ${sha256.slice(0, 12)}…, expected ${this.database.sha256.slice(0, 12)}…)`);
      await codec;
      await this.client.call({ kind: 'loadPrimitiveDatabase', bytes });
      this.databaseSha256 = sha256;
      return;
    }
    const training = this.protocol.stimuli.primitiveDatabase?.training ?? THESIS_TRAINING_CLIPS;
    await codec;
    const { bytes } = await buildLibraryDatabase(this.client, this.index, training);
    this.databaseSha256 = await sha256Hex(bytes);
  }

  prepare(trial: TrialSpec): Promise<Stimulus> {
    const original = this.originals.get(trial.clip);
    if (original === undefined) return Promise.reject(new Error(`stimuli: clip "${trial.clip}" was not loaded (load() first)`));
    return Promise.all([this.decode(trial, trial.knobValue), Promise.all(trial.crowd.map((m) => this.decode(trial, m.knobValue)))])
      .then(([test, crowd]) => ({ original: original.motion, test, crowd, fps: original.fps, databaseSha256: this.databaseSha256 }));
  }

  private decode(trial: TrialSpec, knobValue: number): Promise<PreparedMotion> {
    const params = codecParamsOf(trial, knobValue);
    const key = JSON.stringify([trial.clip, trial.codec, Object.entries(params).sort()]);
    let pending = this.decoded.get(key);
    if (pending === undefined) {
      pending = this.client.call({ kind: 'evaluate', clipKey: `study:${trial.clip}`, codec: trial.codec, params })
        .then(({ report, decoded }) => ({ motion: decoded, cr: report.cr }))
        .catch((error: unknown) => {
          const reason = error instanceof Error ? error.message : String(error);
          throw new Error(`stimuli: codec "${trial.codec}" with ${JSON.stringify(params)} on clip "${trial.clip}" failed: ${reason}`);
        });
      // A failed preparation is retried on the next request instead of being cached.
      pending.catch(() => this.decoded.delete(key));
      this.decoded.set(key, pending);
    }
    return pending;
  }
}

/** Runs one loading step; its failure names the step. */
async function runStep(name: LoadStep, work: () => Promise<unknown>): Promise<void> {
  const what = { codec: 'the codec', clips: 'the motion clips', database: 'the primitive database' }[name];
  try {
    await work();
  } catch (error) {
    throw new LoadError(name, `Could not load ${what}: ${error instanceof Error ? error.message : String(error)}`);
  }
}

/** A failed loading step; the loading screen names it. */
export class LoadError extends Error {
  constructor(
    readonly step: LoadStep,
    message: string,
  ) {
    super(message);
  }
}

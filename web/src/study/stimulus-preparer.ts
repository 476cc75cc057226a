/**
 * Produces a trial's stimuli with the WASM codec in the worker during the session: loads each
 * protocol clip once, then encodes+decodes it at the trial's knob value. Results are cached by
 * (clip, codec, params), so preparing the possible next trials while the current one plays
 * makes the next screen instant.
 */
import type { CodecClient } from '../codec/codec-client.ts';
import type { SkeletonMotion } from '../codec/codec-protocol.ts';
import { buildLibraryDatabase, THESIS_TRAINING_CLIPS } from '../codec/primitive-database.ts';
import type { CodecParams } from '../codec/wasm-codec.ts';
import { libraryClips, type LibraryClip } from '../library/clip-library.ts';
import type { LibraryIndex } from '../library/library-index.ts';
import type { Protocol } from './protocol.ts';
import type { TrialSpec } from './trial-plan.ts';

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
  private readonly originals = new Map<string, Promise<{ motion: SkeletonMotion; fps: number }>>();
  private readonly decoded = new Map<string, Promise<PreparedMotion>>();
  private readonly clipsByFile: Map<string, LibraryClip>;
  private database: Promise<unknown> | undefined;

  constructor(
    private readonly client: CodecClient,
    private readonly protocol: Protocol,
    private readonly index: LibraryIndex,
  ) {
    this.clipsByFile = new Map(libraryClips(index).map((clip) => [clip.key.replace(/^data:/, ''), clip]));
    const missing = protocol.stimuli.clips.filter((c) => !this.clipsByFile.has(c.file));
    if (missing.length > 0) {
      throw new Error(`stimuli.clips: ${missing.map((c) => `"${c.file}"`).join(', ')} not in the data folder (${index.dataDir ?? 'none'})`);
    }
  }

  /** Checks the protocol's codec and knob exist before the participant starts. */
  async checkCodec(): Promise<void> {
    const codecs = await this.client.call({ kind: 'listCodecs' });
    const codec = codecs.find((c) => c.name === this.protocol.stimuli.codec);
    if (codec === undefined) {
      throw new Error(`stimuli.codec: codec "${this.protocol.stimuli.codec}" is not registered; available: ${codecs.map((c) => c.name).join(', ')}`);
    }
    if (!codec.params.some((p) => p.name === this.protocol.stimuli.knob)) {
      throw new Error(`stimuli.knob: codec "${codec.name}" has no parameter "${this.protocol.stimuli.knob}"`);
    }
    await this.primitiveDatabase();
  }

  /**
   * Trains the protocol's primitive database in the worker once (the `primitives` codec cannot
   * encode without one); other codecs need nothing. A failure is retried on the next call.
   */
  private primitiveDatabase(): Promise<unknown> {
    const { codec, primitiveDatabase } = this.protocol.stimuli;
    if (codec !== 'primitives' && primitiveDatabase === undefined) return Promise.resolve();
    if (this.database === undefined) {
      const training = primitiveDatabase?.training ?? THESIS_TRAINING_CLIPS;
      const pending = buildLibraryDatabase(this.client, this.index, training).catch((error: unknown) => {
        this.database = undefined;
        throw new Error(`stimuli.primitiveDatabase: ${error instanceof Error ? error.message : String(error)}`);
      });
      this.database = pending;
    }
    return this.database;
  }

  prepare(trial: TrialSpec): Promise<Stimulus> {
    return Promise.all([
      this.original(trial.clip),
      this.decode(trial, trial.knobValue),
      Promise.all(trial.crowd.map((m) => this.decode(trial, m.knobValue))),
    ]).then(([original, test, crowd]) => ({ original: original.motion, test, crowd, fps: original.fps }));
  }

  private original(clipId: string): Promise<{ motion: SkeletonMotion; fps: number }> {
    let pending = this.originals.get(clipId);
    if (pending === undefined) {
      const file = this.protocol.stimuli.clips.find((c) => c.id === clipId)!.file;
      const clip = this.clipsByFile.get(file)!;
      pending = clip
        .load()
        .then((source) => this.client.call({ kind: 'loadClip', clipKey: `study:${clipId}`, source }))
        .then((motion) => ({ motion, fps: clip.fps ?? motion.frameRate }));
      this.originals.set(clipId, pending);
    }
    return pending;
  }

  private decode(trial: TrialSpec, knobValue: number): Promise<PreparedMotion> {
    const params = codecParamsOf(trial, knobValue);
    const key = JSON.stringify([trial.clip, trial.codec, Object.entries(params).sort()]);
    let pending = this.decoded.get(key);
    if (pending === undefined) {
      pending = Promise.all([this.original(trial.clip), this.primitiveDatabase()])
        .then(() => this.client.call({ kind: 'evaluate', clipKey: `study:${trial.clip}`, codec: trial.codec, params }))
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

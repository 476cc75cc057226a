/**
 * Messages between the page and the codec worker. Every request carries an id; the answer
 * echoes it. Requests with the same `lane` supersede each other: the worker answers an older
 * one still waiting in its queue with `stale` instead of running it.
 */
import type { ClipInfo, CodecDescription, CodecParams, EvaluationReport } from './wasm-codec.ts';
import type { BitAllocation, DatabaseSummary as PrimitiveDatabaseInfo, Transition as BlendTransition } from './boundary-types.ts';

/**
 * The codec crate's answers to `spihtBitAllocation`, `BlendedClip.transition()` and
 * `loadPrimitiveDatabase` (generated, boundary-types.ts).
 */
export type { BitAllocation, BlendTransition, PrimitiveDatabaseInfo };
import type { LinkSettings, PacketOutcome } from '../playground/link-simulation.ts';

export type ClipSource =
  /** `fps`: the true frame rate when the file's `Frame Time` is wrong (from the clip metadata). */
  | { format: 'bvh'; name: string; bvhText: string; unitCm: number; fps?: number }
  | { format: 'asf-amc'; name: string; asfText: string; amcText: string; fps: number }
  /** A stream of any codec (build folders ship clips as `lossless` streams: exact, skeleton and rate inside). */
  | { format: 'stream'; name: string; bytes: Uint8Array };

/** A clip ready to draw: world joint positions in cm, frames × joints × 3, Y up. */
export interface SkeletonMotion {
  info: ClipInfo;
  jointNames: string[];
  jointParents: Int32Array;
  frameCount: number;
  jointCount: number;
  frameRate: number;
  positionsCm: Float32Array;
  /** Present when the request asked for `rig`: what a three.js bone hierarchy needs. */
  rig?: MotionRig;
}

/**
 * Local (parent-frame) bone data, enough to drive a three.js `Skeleton` exactly like FK.
 * Joint-major so each joint's samples are one keyframe track, used without copying.
 */
export interface MotionRig {
  /** Rest offset of each joint from its parent, cm, joints × 3. */
  restOffsetsCm: Float32Array;
  /** Local joint positions (offset + translation channels), cm, joint-major: joints × frames × 3. */
  localPositionsCm: Float32Array;
  /** Local joint rotations as x, y, z, w, joint-major: joints × frames × 4. */
  localRotations: Float32Array;
  /** Joints with translation channels: the only ones whose local position changes. */
  translatingJoints: Uint32Array;
}

export type CodecRequestBody =
  | { kind: 'listCodecs' }
  | { kind: 'loadClip'; clipKey: string; source: ClipSource; rig?: boolean }
  | { kind: 'releaseClip'; clipKey: string }
  /**
   * Temporal blending (thesis ch. 4, `blendClips`): loaded clip `clipKey`, a SLERP transition of
   * `frames` frames at the most similar frames, then loaded clip `thenKey` (the same key: a
   * loop). The joined clip becomes loaded clip `resultKey`, exactly as if `loadClip` had read it.
   */
  | { kind: 'blend'; clipKey: string; thenKey: string; resultKey: string; frames: number; boneWeighted: boolean; rig?: boolean }
  | { kind: 'evaluate'; clipKey: string; codec: string; params: CodecParams; rig?: boolean }
  /**
   * Encode + decode only, no error report: the fast path to a new picture while tuning. With
   * `embeddedCut`, a `spiht` picture may come from one cached encode cut to the knob's rate
   * (`truncateStreamToParams`) instead of a direct encode; the answer says so in `cut`. With
   * `previewFrame` (the playhead), a codec too slow to picture the whole clip per knob position
   * encodes only a window of frames there and answers with that window alone, which the page
   * splices into the picture it holds (window-preview.ts); the answer says so in `window`.
   */
  | {
      kind: 'decode';
      clipKey: string;
      codec: string;
      params: CodecParams;
      rig?: boolean;
      embeddedCut?: boolean;
      previewFrame?: number;
    }
  /**
   * The figures of the clip's newest window preview (a `decode` answered with `window`), asked
   * once that picture is on screen: measuring is most of a window's cost.
   */
  | { kind: 'windowFigures'; clipKey: string }
  /** Where a `spiht` stream's bits went (`spihtBitAllocation`): spent bits per channel and joint. */
  | { kind: 'bitAllocation'; stream: Uint8Array }
  /**
   * Report only (no decoded motion, no stream): for sweeps and the figures next to a `decode`.
   * `ofPicture`: the figures of the clip's newest `decode` when it had these parameters (no
   * second encode; for a `spiht` cut, the cut's figures).
   */
  | { kind: 'measure'; clipKey: string; codec: string; params: CodecParams; ofPicture?: boolean }
  /** BVH text of the clip's most recent `evaluate` or `decode` result (the decoded motion). */
  | { kind: 'exportDecodedBvh'; clipKey: string }
  /** Crowd (thesis § 6.5): characters at `distances` (any one unit), each decoded from its `share` of the scene. */
  | { kind: 'crowd'; clipKey: string; distances: number[]; share: CrowdShare }
  /**
   * Streaming view: the clip encoded as `source` says in segments of `window` frames, its segments
   * sent as packets over the simulated `link`, decoded as they arrive.
   */
  | { kind: 'stream'; clipKey: string; source: StreamSource; window: number; link: LinkSettings }
  /** Makes a database file (`mocap-codec db build`) the one every later codec call uses. */
  | { kind: 'loadPrimitiveDatabase'; bytes: Uint8Array }
  /**
   * Trains a database on these clips (in order, default settings, as the CLI does) and loads
   * it; the same training names again reuse the database already built in this worker.
   */
  | { kind: 'buildPrimitiveDatabase'; training: ClipSource[] }
  /** The database in use, or null. */
  | { kind: 'primitiveDatabase' };

/**
 * How a crowd shares the scene. `rate`: `totalKbps` split by distance (`crowdBudgets`, eq. 6.4),
 * each character a cut of one encode by the embedded codec. `error`: the error-bounded codec at
 * `nearestCm` for the nearest character and proportionally more for the farther ones
 * (`crowdBounds`), so every character's worst error covers the same angle at the camera.
 */
export type CrowdShare = { by: 'rate'; totalKbps: number } | { by: 'error'; nearestCm: number };

/**
 * The streaming view's source. `rate`: the embedded codec at `kbps`, whose packets the `fit`
 * sender can cut. `error`: the error-bounded codec at `boundCm`, whose packets go whole or not
 * at all.
 */
export type StreamSource = { by: 'rate'; kbps: number } | { by: 'error'; boundCm: number };

export type CodecRequest = CodecRequestBody & { id: number; lane?: string };

/** A request's kind, which names its answer in `CodecAnswers`. */
export type CodecRequestKind = CodecRequestBody['kind'];

/** The request body of one kind. */
export type CodecRequestOf<K extends CodecRequestKind> = Extract<CodecRequestBody, { kind: K }>;

export interface CodecAnswers {
  listCodecs: CodecDescription[];
  loadClip: SkeletonMotion;
  releaseClip: null;
  blend: BlendAnswer;
  evaluate: { report: EvaluationReport; decoded: SkeletonMotion; stream: Uint8Array };
  /** With `window`, `stream` is the window's stream (or the cut it is decoded from) and `decoded` the window's frames only. */
  decode: { decoded: SkeletonMotion; stream: Uint8Array; cut?: boolean; window?: FrameWindow };
  windowFigures: WindowFigures;
  bitAllocation: BitAllocation;
  measure: EvaluationReport;
  exportDecodedBvh: string;
  crowd: CrowdAnswer;
  stream: StreamAnswer;
  loadPrimitiveDatabase: PrimitiveDatabaseInfo;
  buildPrimitiveDatabase: { info: PrimitiveDatabaseInfo; bytes: Uint8Array };
  primitiveDatabase: PrimitiveDatabaseInfo | null;
}

export interface BlendAnswer {
  motion: SkeletonMotion;
  transition: BlendTransition;
  /** `blendClips` alone, in the worker. */
  blendMs: number;
}

/** Frames `firstFrame` … `firstFrame + frameCount - 1` of a clip. */
export interface FrameWindow {
  firstFrame: number;
  frameCount: number;
}

/** A window preview's frames and its figures: of the window's own encode (or cut segments), not the whole clip's. */
export interface WindowFigures extends FrameWindow {
  cr: number;
  kbps: number;
  errMeanCm: number;
  errMaxCm: number;
  encodeMs: number;
}

export interface CrowdCharacter {
  kbps: number;
  streamBytes: number;
  /** The error bound this character was encoded to (`error` shares), cm. */
  boundCm?: number;
  errMeanCm: number;
  errMaxCm: number;
  /** (Truncate +) decode + bone data for this character, in the worker. */
  decodeMs: number;
  decoded: SkeletonMotion;
}

export interface CrowdAnswer {
  /** The codec the characters were encoded with. */
  codec: string;
  characters: CrowdCharacter[];
  /** Clip duration / mean per-character decode time: characters one core decodes in real time. */
  realTimeCharacters: number;
}

export interface StreamSegment extends PacketOutcome {
  firstFrame: number;
  frameCount: number;
  /** Mean joint error of the segment's frames as played (decoded or concealed), cm. */
  errMeanCm: number;
}

export interface StreamAnswer {
  /** The codec the source was encoded with. */
  codec: string;
  segments: StreamSegment[];
  /** Size of the encoded stream's motion (all payloads) as kbit/s. */
  sourceKbps: number;
  /** Bytes of packets that arrived in time, as kbit/s over the clip. */
  usableKbps: number;
  /** `Clip.errorAgainst` of the played motion: whole-clip error. */
  errMeanCm: number;
  errMaxCm: number;
  /** Receiving side in the worker: segment decodes, concealment, bone data. */
  decodeMs: number;
  played: SkeletonMotion;
}

export type CodecResponse =
  | { id: number; ok: true; value: CodecAnswers[CodecRequestKind] }
  | { id: number; ok: false; error: string }
  | { id: number; stale: true };

/**
 * Messages between the page and the codec worker. Every request carries an id; the answer
 * echoes it. Requests with the same `lane` supersede each other: the worker answers an older
 * one still waiting in its queue with `stale` instead of running it.
 */
import type { ClipInfo, CodecDescription, CodecParams, EvaluationReport } from './wasm-codec.ts';

export type ClipSource =
  | { format: 'bvh'; name: string; bvhText: string; unitCm: number }
  | { format: 'asf-amc'; name: string; asfText: string; amcText: string; fps: number };

/** A clip ready to draw: world joint positions in cm, frames × joints × 3, Y up. */
export interface SkeletonMotion {
  info: ClipInfo;
  jointNames: string[];
  jointParents: Int32Array;
  frameCount: number;
  jointCount: number;
  frameRate: number;
  positionsCm: Float32Array;
}

export type CodecRequestBody =
  | { kind: 'listCodecs' }
  | { kind: 'loadClip'; clipKey: string; source: ClipSource }
  | { kind: 'releaseClip'; clipKey: string }
  | { kind: 'evaluate'; clipKey: string; codec: string; params: CodecParams };

export type CodecRequest = CodecRequestBody & { id: number; lane?: string };

export interface CodecAnswers {
  listCodecs: CodecDescription[];
  loadClip: SkeletonMotion;
  releaseClip: null;
  evaluate: { report: EvaluationReport; decoded: SkeletonMotion; stream: Uint8Array };
}

export type CodecResponse =
  | { id: number; ok: true; value: unknown }
  | { id: number; ok: false; error: string }
  | { id: number; stale: true };

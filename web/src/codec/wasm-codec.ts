/**
 * Loads the wasm-bindgen module built from wasm/ (`--target web`) and gives its JSON answers
 * types. Only the codec worker calls this, so the main thread never runs codec work.
 */
import init, * as wasm from '../../../wasm/pkg/mocap_codec.js';

export type CodecModule = typeof wasm;
export type WasmClip = wasm.Clip;

export interface CodecParam {
  name: string;
  kind: 'number' | 'choice';
  default: number | string;
  min?: number;
  max?: number;
  step?: number;
  choices?: string[];
  description: string;
}

export interface CodecDescription {
  name: string;
  description: string;
  /** The one parameter that trades size against quality; the playground's main slider. */
  knob: string;
  params: CodecParam[];
}

export type CodecParams = Record<string, number | string>;

export interface ClipInfo {
  name: string;
  joints: number;
  channels: number;
  frames: number;
  fps: number;
  unit_cm: number;
  source: string;
}

/** What `Evaluation.report()` returns; all errors in cm, rates in kbit/s. */
export interface EvaluationReport {
  clip: string;
  codec: string;
  params: CodecParams;
  frames: number;
  fps: number;
  channels: number;
  raw_bytes: number;
  payload_bytes: number;
  skeleton_bytes: number;
  cr: number;
  kbps: number;
  pos_err_mean_cm: number;
  pos_err_rms_cm: number;
  pos_err_max_cm: number;
  vtx_err_max_cm: number;
  rot_err_mean_deg: number;
  encode_us_per_frame: number;
  decode_us_per_frame: number;
  /** Per-joint breakdown; its fields are the codec crate's to define. */
  per_joint: Record<string, unknown>[];
}

let loading: Promise<CodecModule> | undefined;

/** Instantiates the module once; the .wasm URL is resolved by the glue relative to itself. */
export function loadCodecModule(): Promise<CodecModule> {
  loading ??= init().then(() => wasm);
  return loading;
}

export function listCodecs(module: CodecModule): CodecDescription[] {
  return JSON.parse(module.codecList()) as CodecDescription[];
}

export function clipInfo(clip: WasmClip): ClipInfo {
  return JSON.parse(clip.info()) as ClipInfo;
}

export function defaultParams(codec: CodecDescription): CodecParams {
  return Object.fromEntries(codec.params.map((p) => [p.name, p.default]));
}

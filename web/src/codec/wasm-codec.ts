/**
 * Loads the wasm-bindgen module built from wasm/ (`--target web`) and gives its JSON answers
 * generated types. Only the codec worker calls this, so the main thread never runs codec work.
 */
import init, * as wasm from '../../../wasm/pkg/mocap_codec.js';
import type { Capabilities, ClipSummary, CodecInfo, Params } from './boundary-types.ts';

export type CodecModule = typeof wasm;
export type WasmClip = wasm.Clip;

/**
 * The codec crate's answers, under the names the web code uses. The shapes are generated from
 * the crate's serde structs (boundary-types.ts; wasm/src/boundary.rs), never written here.
 */
export type {
  ClipSummary as ClipInfo,
  CodecInfo as CodecDescription,
  EvalReport as EvaluationReport,
  ParamSpec as CodecParam,
  Params as CodecParams,
} from './boundary-types.ts';

let loading: Promise<CodecModule> | undefined;

/** Instantiates the module once; the .wasm URL is resolved by the glue relative to itself. */
export function loadCodecModule(): Promise<CodecModule> {
  loading ??= init().then(() => wasm);
  return loading;
}

export function listCodecs(module: CodecModule): CodecInfo[] {
  return JSON.parse(module.codecList()) as CodecInfo[];
}

/** What each capability means, for the error when no codec has it. */
const CAPABILITY_MEANINGS: Record<keyof Capabilities, string> = {
  embedded: 'embedded (cuttable without re-encoding)',
  needsDatabase: 'database-driven',
  sequential: 'sequential',
  errorBound: 'error-bounded (its knob a worst-error bound)',
};

/**
 * The first registered codec with `capability`: views that need a kind of codec ask for it by
 * what it can do, never by name.
 */
export function codecWith(module: CodecModule, capability: keyof Capabilities): CodecInfo {
  const codec = listCodecs(module).find((c) => c.capabilities[capability]);
  if (codec === undefined) throw new Error(`no registered codec is ${CAPABILITY_MEANINGS[capability]}`);
  return codec;
}

/** `use(clip)`, then frees the clip whatever happened. */
export function freeAfter<T>(clip: WasmClip, use: (clip: WasmClip) => T): T {
  try {
    return use(clip);
  } finally {
    clip.free();
  }
}

export function clipInfo(clip: WasmClip): ClipSummary {
  return JSON.parse(clip.info()) as ClipSummary;
}

export function defaultParams(codec: CodecInfo): Params {
  return Object.fromEntries(codec.params.map((p) => [p.name, p.default]));
}

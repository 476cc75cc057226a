/**
 * Worker side: `spiht` is embedded, so while the knob moves one encode per clip and non-knob
 * parameters, made at the top of the knob's rate range, serves every lower rate as a cut
 * (`truncateStreamToParams`, the segment budgets a direct encode would get) in well under a
 * millisecond instead of a full encode with its error-feedback search.
 *
 * A cut is not byte-identical to a direct encode: the error feedback picks each segment's
 * boosts for the rate it encodes at, so a cut keeps the boosts chosen at the top rate. The
 * page therefore shows a cut first and the direct encode (with its figures) after it.
 */
import type { CodecModule, CodecParams, WasmClip } from './wasm-codec.ts';

export const EMBEDDED_CODEC = 'spiht';
/** Rate of the encode every cut comes from: knob values asking for more encode directly. */
export const TOP_CR = 4;

interface Master {
  /** The parameters other than the rate, as JSON. */
  settings: string;
  stream: Uint8Array;
}

export class EmbeddedCuts {
  private readonly masters = new Map<string, Master>();

  /** A cut of the clip's top-rate encode to `params`' rate, or undefined when none applies. */
  cut(codec: CodecModule, clipKey: string, clip: WasmClip, name: string, params: CodecParams): Uint8Array | undefined {
    if (name !== EMBEDDED_CODEC) return undefined;
    const { cr, kbps, ...rest } = params;
    if (Number(kbps ?? 0) > 0 || !(Number(cr) >= TOP_CR)) return undefined;
    const settings = JSON.stringify(rest);
    let master = this.masters.get(clipKey);
    if (master === undefined || master.settings !== settings) {
      master = { settings, stream: codec.encodeClip(clip, name, JSON.stringify({ ...rest, cr: TOP_CR, kbps: 0 })) };
      this.masters.set(clipKey, master);
    }
    return codec.truncateStreamToParams(master.stream, JSON.stringify(params));
  }
}

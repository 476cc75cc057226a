/**
 * Worker side: the figures of the picture on screen without encoding it again. A `decode`
 * request keeps its stream here (the decoded clip stays in the worker for export); a `measure`
 * with `ofPicture` for the same codec and parameters is answered from them with
 * `measureDecoded` (the crate's evaluation report of it), so it costs the error computation only and the next knob
 * position's picture does not wait behind a second encode. A `spiht` cut is measured as the
 * cut it is (same size as a direct encode, its own errors).
 */
import type { CodecModule, CodecParams, EvaluationReport, WasmClip } from './wasm-codec.ts';

interface Picture {
  codec: string;
  params: string;
  /** A copy: the stream sent to the page is transferred. */
  stream: Uint8Array;
  encodeMs: number;
  decodeMs: number;
}

export class DecodedFigures {
  private readonly pictures = new Map<string, Picture>();

  /** Remembers the stream behind the clip's newest decoded picture. */
  keep(clipKey: string, codec: string, params: CodecParams, stream: Uint8Array, encodeMs: number, decodeMs: number): void {
    this.pictures.set(clipKey, { codec, params: JSON.stringify(params), stream: stream.slice(), encodeMs, decodeMs });
  }

  /** The report of `decoded` when it is the picture of exactly this codec and these parameters. */
  report(
    module: CodecModule,
    clipKey: string,
    clip: WasmClip,
    decoded: WasmClip | undefined,
    codec: string,
    params: CodecParams,
  ): EvaluationReport | undefined {
    const picture = this.pictures.get(clipKey);
    if (decoded === undefined || picture?.codec !== codec || picture.params !== JSON.stringify(params)) return undefined;
    const report = module.measureDecoded(clip, codec, picture.params, picture.stream, decoded, picture.encodeMs, picture.decodeMs);
    return JSON.parse(report) as EvaluationReport;
  }

  release(clipKey: string): void {
    this.pictures.delete(clipKey);
  }
}

/**
 * The streaming view's sender and receiver on the WASM codec: a stream's segments go over the
 * simulated link as packets (`simulateLink`); the ones on time are decoded as they arrive
 * (`StreamDecoder`; packets the sender cut with `truncateSegment` through `decodeCutSegment`),
 * the others concealed (`playoutSamples`). Used by the codec worker and, unchanged, by the
 * Node tests.
 */
import { isUsable, simulateLink, usableKbps, type LinkSettings } from '../playground/link-simulation.ts';
import { playoutSamples, segmentErrorsCm } from '../playground/stream-playout.ts';
import type { ErrorReport } from './boundary-types.ts';
import type { StreamSegment, StreamSource } from './codec-protocol.ts';
import { codecWith, type CodecDescription, type CodecModule, type CodecParams, type WasmClip } from './wasm-codec.ts';

export interface LinkReception {
  segments: StreamSegment[];
  /** The motion as played; the caller frees it. */
  played: WasmClip;
  sourceKbps: number;
  usableKbps: number;
  errMeanCm: number;
  errMaxCm: number;
}

/**
 * The codec and parameters of the streaming view's `source`, in segments of `window` frames of
 * a clip at `fps`: the embedded codec at a rate, or the error-bounded codec at its bound.
 */
export function streamSource(module: CodecModule, source: StreamSource, window: number, fps: number): { codec: CodecDescription; params: CodecParams } {
  if (source.by === 'rate') {
    const codec = codecWith(module, 'embedded');
    return { codec, params: { kbps: source.kbps, window } };
  }
  const codec = codecWith(module, 'errorBound');
  return { codec, params: { [codec.knob]: source.boundCm, segment_seconds: window / fps } };
}

/**
 * `stream` (an encode of `original`) received over `link`; `cuttable`: its codec is embedded,
 * so the `fit` sender may cut packets.
 */
export function receiveOverLink(codec: CodecModule, original: WasmClip, stream: Uint8Array, link: LinkSettings, cuttable: boolean): LinkReception {
  const decoder = new codec.StreamDecoder(stream);
  try {
    const packets = Array.from({ length: decoder.segmentCount }, (_, i) => ({
      firstFrame: decoder.segmentFirstFrame(i)!,
      frameCount: decoder.segmentFrameCount(i)!,
      bytes: decoder.segmentLength(i)!,
    }));
    const outcomes = simulateLink(packets, decoder.frameRate, link, cuttable);
    const decoded = outcomes.map((outcome, i) => {
      if (!isUsable(outcome)) return undefined;
      if (outcome.status === 'truncated') return decoder.decodeCutSegment(i, codec.truncateSegment(stream, i, outcome.sentBytes));
      const offset = decoder.segmentOffset(i)!;
      return decoder.decodeSegment(i, stream.subarray(offset, offset + packets[i].bytes));
    });
    const played = decoder.toClip(playoutSamples(packets, decoded, decoder.channelCount, decoder.frameCount));
    try {
      const errors = JSON.parse(original.errorAgainst(played)) as ErrorReport;
      const segmentErrors = segmentErrorsCm(original.positionsCm(), played.positionsCm(), original.jointCount, packets);
      const durationS = decoder.frameCount / decoder.frameRate;
      const payloadBytes = packets.reduce((sum, p) => sum + p.bytes, 0);
      return {
        segments: outcomes.map((outcome, i) => {
          const { firstFrame, frameCount } = packets[i];
          return { ...outcome, firstFrame, frameCount, errMeanCm: segmentErrors[i] };
        }),
        played,
        sourceKbps: durationS > 0 ? (payloadBytes * 8) / 1000 / durationS : 0,
        usableKbps: usableKbps(outcomes, durationS),
        errMeanCm: errors.pos_err_mean_cm,
        errMaxCm: errors.pos_err_max_cm,
      };
    } catch (error) {
      played.free();
      throw error;
    }
  } finally {
    decoder.free();
  }
}

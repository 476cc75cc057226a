/**
 * The streaming view's sender and receiver on the WASM codec: a `spiht` stream's segments go
 * over the simulated link as packets (`simulateLink`); the ones on time are decoded as they
 * arrive (`StreamDecoder`; packets the sender cut with `truncateSegment` through
 * `decodeCutSegment`), the others concealed (`playoutSamples`). Used by the codec worker and,
 * unchanged, by the Node tests.
 */
import { isUsable, simulateLink, usableKbps, type LinkSettings } from '../playground/link-simulation.ts';
import { playoutSamples, segmentErrorsCm } from '../playground/stream-playout.ts';
import type { ErrorReport } from './boundary-types.ts';
import type { StreamSegment } from './codec-protocol.ts';
import type { CodecModule, WasmClip } from './wasm-codec.ts';

export interface LinkReception {
  segments: StreamSegment[];
  /** The motion as played; the caller frees it. */
  played: WasmClip;
  sourceKbps: number;
  usableKbps: number;
  errMeanCm: number;
  errMaxCm: number;
}

/** `stream` (a `spiht` encode of `original`) received over `link`. */
export function receiveOverLink(codec: CodecModule, original: WasmClip, stream: Uint8Array, link: LinkSettings): LinkReception {
  const decoder = new codec.StreamDecoder(stream);
  try {
    const packets = Array.from({ length: decoder.segmentCount }, (_, i) => ({
      firstFrame: decoder.segmentFirstFrame(i)!,
      frameCount: decoder.segmentFrameCount(i)!,
      bytes: decoder.segmentLength(i)!,
    }));
    const outcomes = simulateLink(packets, decoder.frameRate, link);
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

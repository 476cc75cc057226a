/**
 * The crowd view's characters (thesis § 6.5), decoded from their share of the scene.
 *
 * `rate`: one encode by the embedded codec at the total rate serves every character, each cut
 * to its `crowdBudgets` share. `error`: each character is encoded by the error-bounded codec to
 * its `crowdBounds` bound, rounded down to a quarter octave above the nearest one's, so moving
 * the camera mostly revisits encodes the session keeps instead of encoding again.
 */
import type { ErrorReport } from '../boundary-types.ts';
import type { CrowdAnswer, CrowdCharacter, CrowdShare } from '../codec-protocol.ts';
import { codecWith, freeAfter, type CodecDescription, type CodecModule } from '../wasm-codec.ts';
import { skeletonMotion } from './clip-conversion.ts';
import type { ClipSession } from './clip-session.ts';

/** Bound levels per octave: the farther characters' bounds are at most this much tighter than asked (2^¼ ≈ 1.19). */
const LEVELS_PER_OCTAVE = 4;

export function crowdScene(module: CodecModule, session: ClipSession, distances: number[], share: CrowdShare): CrowdAnswer {
  const { clip } = session;
  const durationS = clip.frameCount / clip.frameRate;
  const character = (stream: Uint8Array, started: number, known: Partial<CrowdCharacter>): CrowdCharacter =>
    freeAfter(module.decodeStream(stream), (decodedClip) => {
      const decoded = skeletonMotion(decodedClip, true);
      const decodeMs = performance.now() - started;
      const errors = JSON.parse(clip.errorAgainst(decodedClip)) as ErrorReport;
      return {
        kbps: known.kbps ?? (payloadBytes(module, stream) * 8) / 1000 / durationS,
        streamBytes: stream.length,
        boundCm: known.boundCm,
        errMeanCm: errors.pos_err_mean_cm,
        errMaxCm: errors.pos_err_max_cm,
        decodeMs,
        decoded,
      };
    });

  let codec: CodecDescription;
  let characters: CrowdCharacter[];
  if (share.by === 'rate') {
    codec = codecWith(module, 'embedded');
    // Every share is at most the total, so one encode at the total serves every character.
    const master = session.sourceStream('crowd', module, codec.name, { kbps: share.totalKbps });
    const budgets = JSON.parse(module.crowdBudgets(JSON.stringify(distances), share.totalKbps)) as number[];
    characters = budgets.map((kbps) => {
      const started = performance.now();
      return character(module.truncateStream(master, kbps), started, { kbps });
    });
  } else {
    codec = codecWith(module, 'errorBound');
    const bounds = JSON.parse(module.crowdBounds(JSON.stringify(distances), share.nearestCm)) as number[];
    characters = bounds.map((bound) => {
      const boundCm = boundLevel(codec, share.nearestCm, bound);
      const stream = session.sourceStream('crowd', module, codec.name, { [codec.knob]: boundCm });
      return character(stream, performance.now(), { boundCm });
    });
  }
  const meanDecodeMs = characters.reduce((sum, c) => sum + c.decodeMs, 0) / Math.max(characters.length, 1);
  return { codec: codec.name, characters, realTimeCharacters: Math.floor((durationS * 1000) / meanDecodeMs) };
}

/**
 * `bound` rounded down to `nearestCm` × 2^(k / LEVELS_PER_OCTAVE) and held inside the knob's
 * range: never looser than asked, and few distinct encodes.
 */
export function boundLevel(codec: CodecDescription, nearestCm: number, bound: number): number {
  const knob = codec.params.find((p) => p.name === codec.knob);
  if (knob?.kind !== 'number') throw new Error(`${codec.name}'s knob ${codec.knob} is not a number`);
  if (nearestCm < knob.min) throw new Error(`${codec.name}'s ${codec.knob} must be at least ${knob.min}, got ${nearestCm}`);
  const steps = Math.floor(LEVELS_PER_OCTAVE * Math.log2(bound / nearestCm) + 1e-9);
  return Math.min(nearestCm * 2 ** (Math.max(steps, 0) / LEVELS_PER_OCTAVE), knob.max);
}

/** Bytes of a stream's segment payloads: its motion, without header, skeleton and index. */
function payloadBytes(module: CodecModule, stream: Uint8Array): number {
  const decoder = new module.StreamDecoder(stream);
  try {
    let bytes = 0;
    for (let i = 0; i < decoder.segmentCount; i++) bytes += decoder.segmentLength(i)!;
    return bytes;
  } finally {
    decoder.free();
  }
}

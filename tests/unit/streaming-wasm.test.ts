/**
 * The streaming view's receiver on the real WASM build and a real clip (CMU 05_02, 1 123
 * frames): the new bindings (`truncateSegment`, `decodeCutSegment`, `toClip`) agree with the
 * whole-stream ones, and `receiveOverLink` (what the codec worker runs) loses quality as the
 * link gets slower, cuts packets instead of missing deadlines, and conceals lost segments.
 */
import { readFileSync } from 'node:fs';
import path from 'node:path';
import { afterAll, beforeAll, describe, expect, it } from 'vitest';
import * as wasm from '../../wasm/pkg/mocap_codec.js';
import { receiveOverLink } from '../../web/src/codec/stream-over-link.ts';
import { countByStatus, type LinkSettings } from '../../web/src/playground/link-simulation.ts';
import { hasMocapData, mocapFile, repoRoot } from '../data-dir.ts';

const { Clip, StreamDecoder, decodeStream, encodeClip, initSync, truncateSegment, truncateStream } = wasm;

const LINK: LinkSettings = { kbps: 64, lossPercent: 0, latencyMs: 50, jitterMs: 20, startupMs: 500, seed: 1, mode: 'fit', minCutBytes: 48 };

beforeAll(() => {
  initSync({ module: readFileSync(path.join(repoRoot, 'wasm', 'pkg', 'mocap_codec_bg.wasm')) });
});

describe.skipIf(!hasMocapData)('streaming 05_02 over a simulated link', () => {
  let clip: wasm.Clip;
  let stream: Uint8Array;
  beforeAll(() => {
    const asf = readFileSync(mocapFile('asf-amc/05/05.asf'), 'utf8');
    clip = Clip.fromAsfAmc('05_02', asf, readFileSync(mocapFile('asf-amc/05/05_02.amc'), 'utf8'), 120);
    stream = encodeClip(clip, 'spiht', JSON.stringify({ kbps: 16, window: 64 }));
  });
  afterAll(() => clip?.free());

  it('cut packets decode like the segments of truncateStream, and toClip joins them', () => {
    const cut = truncateStream(stream, 4);
    const cutDecoder = new StreamDecoder(cut);
    const decoder = new StreamDecoder(stream);
    const whole = decodeStream(cut);
    try {
      expect(decoder.segmentCount).toBe(cutDecoder.segmentCount);
      expect(decoder.segmentCount).toBeGreaterThan(10);
      const samples: number[] = [];
      for (let i = 0; i < decoder.segmentCount; i++) {
        const offset = cutDecoder.segmentOffset(i)!;
        const length = cutDecoder.segmentLength(i)!;
        const packet = truncateSegment(stream, i, length);
        expect(packet).toEqual(cut.subarray(offset, offset + length));
        samples.push(...decoder.decodeCutSegment(i, packet));
      }
      const joined = decoder.toClip(Float32Array.from(samples));
      try {
        expect(joined.positionsCm()).toEqual(whole.positionsCm());
      } finally {
        joined.free();
      }
      expect(() => decoder.toClip(new Float32Array(7))).toThrow(/samples/);
      const first = stream.subarray(decoder.segmentOffset(0)!, decoder.segmentOffset(0)! + decoder.segmentLength(0)! + 1);
      expect(() => decoder.decodeCutSegment(0, first)).toThrow(/longer than/);
      expect(() => truncateSegment(stream, decoder.segmentCount, 10)).toThrow(/does not exist/);
    } finally {
      whole.free();
      decoder.free();
      cutDecoder.free();
    }
  });

  it('plays the whole stream at a generous rate, and cuts packets, with more error, on slower links', () => {
    const reference = decodeStream(stream);
    const errorOf = (link: LinkSettings) => {
      const reception = receiveOverLink(wasm, clip, stream, link, true);
      reception.played.free();
      return reception;
    };
    try {
      const generous = errorOf(LINK);
      expect(countByStatus(generous.segments).delivered).toBe(generous.segments.length);
      const direct = JSON.parse(clip.errorAgainst(reference)) as { pos_err_mean_cm: number };
      expect(generous.errMeanCm).toBeCloseTo(direct.pos_err_mean_cm, 9);
      expect(generous.usableKbps).toBeCloseTo(generous.sourceKbps, 9);

      let last = generous;
      for (const kbps of [12, 8, 4, 2]) {
        const slow = errorOf({ ...LINK, kbps });
        const counts = countByStatus(slow.segments);
        expect(counts.truncated).toBeGreaterThan(0);
        expect(counts.late + counts.lost).toBe(0);
        expect(slow.usableKbps).toBeLessThanOrEqual(kbps * 1.05 + 1);
        expect(slow.errMeanCm).toBeGreaterThan(last.errMeanCm);
        last = slow;
      }
    } finally {
      reference.free();
    }
  });

  it('whole packets on a slow link arrive late and are concealed, worse than cutting them', () => {
    const run = (link: LinkSettings) => {
      const reception = receiveOverLink(wasm, clip, stream, link, true);
      reception.played.free();
      return reception;
    };
    const whole = run({ ...LINK, kbps: 8, mode: 'whole' });
    const fit = run({ ...LINK, kbps: 8, mode: 'fit' });
    expect(countByStatus(whole.segments).late).toBeGreaterThan(whole.segments.length / 2);
    expect(whole.errMeanCm).toBeGreaterThan(fit.errMeanCm);
    // A late segment holds the last pose shown: its error is that of a frozen character.
    const late = whole.segments.filter((s) => s.status === 'late');
    const onTime = whole.segments.filter((s) => s.status === 'delivered');
    expect(Math.min(...late.map((s) => s.errMeanCm))).toBeGreaterThan(Math.max(...onTime.map((s) => s.errMeanCm)));

    const lossy = run({ ...LINK, lossPercent: 30, seed: 3 });
    expect(countByStatus(lossy.segments).lost).toBeGreaterThan(0);
    expect(lossy.errMeanCm).toBeGreaterThan(run(LINK).errMeanCm);
    expect(run({ ...LINK, lossPercent: 30, seed: 3 }).segments).toEqual(lossy.segments);
  });
});

/**
 * The playground's fast path to a new picture, in the worker's modules on the real WASM build
 * and a real clip: `spiht` knob values as cuts of one top-rate encode (the size of a direct
 * encode; the very same bytes without error feedback), the figures of a decoded picture
 * without a second encode (the same report `evaluateCodec` gives), and the bone data of one
 * forward-kinematics pass (what `positionsCm` and `localRotations` give).
 */
import { readFileSync } from 'node:fs';
import path from 'node:path';
import { beforeAll, describe, expect, it, vi } from 'vitest';
import * as wasm from '../../wasm/pkg/mocap_codec.js';
import { DecodedFigures } from '../../web/src/codec/decoded-figures.ts';
import { EmbeddedCuts, TOP_CR } from '../../web/src/codec/embedded-cuts.ts';
import type { CodecModule, EvaluationReport } from '../../web/src/codec/wasm-codec.ts';
import { hasMocapData, mocapFile, repoRoot } from '../data-dir.ts';

beforeAll(() => {
  wasm.initSync({ module: readFileSync(path.join(repoRoot, 'wasm', 'pkg', 'mocap_codec_bg.wasm')) });
});

describe.skipIf(!hasMocapData)('the fast path on 02_01', () => {
  let clip: wasm.Clip;
  const module = wasm as unknown as CodecModule;
  beforeAll(() => {
    const asf = readFileSync(mocapFile('asf-amc/02/02.asf'), 'utf8');
    clip = wasm.Clip.fromAsfAmc('02_01', asf, readFileSync(mocapFile('asf-amc/02/02_01.amc'), 'utf8'), 120);
  });

  it('cuts one top-rate encode to each knob value at the size of a direct encode', () => {
    const cuts = new EmbeddedCuts();
    const encodes = vi.fn(module.encodeClip);
    const counting = { ...module, encodeClip: encodes } as CodecModule;
    const rates = [TOP_CR, 40, 300];
    // Without error feedback a cut is the direct encode, byte for byte (embedded prefix, same
    // budgets); with it, the same size but the boosts chosen at the top rate.
    for (const cr of rates) {
      const plain = { cr, feedback: 0 };
      expect(cuts.cut(counting, 'walk', clip, 'spiht', plain)).toEqual(wasm.encodeClip(clip, 'spiht', JSON.stringify(plain)));
    }
    for (const cr of rates) {
      const cut = cuts.cut(counting, 'walk', clip, 'spiht', { cr });
      expect(cut?.length).toBe(wasm.encodeClip(clip, 'spiht', JSON.stringify({ cr })).length);
    }
    // One encode per clip and non-knob settings.
    expect(encodes).toHaveBeenCalledTimes(2);
    expect(cuts.cut(counting, 'walk', clip, 'spiht', { cr: TOP_CR / 2 })).toBeUndefined();
    expect(cuts.cut(counting, 'walk', clip, 'spiht', { cr: 40, kbps: 8 })).toBeUndefined();
    expect(cuts.cut(counting, 'walk', clip, 'wavelet', { alpha: 0.05 })).toBeUndefined();
  });

  it('measures a decoded picture like evaluateCodec, without encoding again', () => {
    const figures = new DecodedFigures();
    for (const [codec, params] of [['wavelet', { alpha: 0.02 }], ['lossless', {}]] as const) {
      const stream = wasm.encodeClip(clip, codec, JSON.stringify(params));
      const decoded = wasm.decodeStream(stream);
      figures.keep('walk', codec, params, stream, 5, 3);
      stream.fill(0); // the page gets the original, transferred; the kept copy is separate
      const report = figures.report(module, 'walk', clip, decoded, codec, params);
      const evaluation = wasm.evaluateCodec(clip, codec, JSON.stringify(params));
      const direct = JSON.parse(evaluation.report()) as EvaluationReport;
      evaluation.free();
      const { encode_us_per_frame: _e, decode_us_per_frame: _d, params: _p, ...same } = direct;
      expect(report).toMatchObject(same);
      expect(report?.encode_us_per_frame).toBeCloseTo((5 * 1000) / clip.frameCount, 9);
      // Another parameter set, codec or decoded clip is not this picture.
      expect(figures.report(module, 'walk', clip, decoded, codec, { alpha: 0.5 })).toBeUndefined();
      expect(figures.report(module, 'walk', clip, decoded, 'spiht', params)).toBeUndefined();
      expect(figures.report(module, 'walk', clip, undefined, codec, params)).toBeUndefined();
      decoded.free();
    }
    figures.release('walk');
    expect(figures.report(module, 'walk', clip, wasm.decodeStream(wasm.encodeClip(clip, 'lossless', '{}')), 'lossless', {})).toBeUndefined();
  });

  it('gives the FK positions and the local rotations from one pass', () => {
    const decoded = wasm.decodeStream(wasm.encodeClip(clip, 'wavelet', JSON.stringify({ alpha: 0.05 })));
    for (const source of [clip, decoded]) {
      const bones = source.boneData();
      expect(bones.takePositionsCm()).toEqual(source.positionsCm());
      const rotations = bones.takeLocalRotations();
      const reference = source.localRotations();
      expect(rotations).toHaveLength(reference.length);
      let worst = 0;
      for (let i = 0; i < reference.length; i += 4) {
        // The same rotation (q and −q are one rotation): |q · r| = 1.
        const dot = rotations[i] * reference[i] + rotations[i + 1] * reference[i + 1] + rotations[i + 2] * reference[i + 2] + rotations[i + 3] * reference[i + 3];
        worst = Math.max(worst, Math.abs(1 - Math.abs(dot)));
      }
      expect(worst).toBeLessThan(1e-5);
      expect(bones.takePositionsCm()).toHaveLength(0); // handed over once
      bones.free();
    }
    decoded.free();
  });
});

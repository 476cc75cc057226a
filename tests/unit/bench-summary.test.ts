/**
 * The bench report's arithmetic (tests/bench/summary.mjs): pooling per-clip reports exactly as
 * the CLI's `sweep` ALL row does, reading bitrate at an error level off an R–D curve, ratios to
 * the best baseline, the real-time crowd size and the knob grid.
 */
import { execFileSync } from 'node:child_process';
import { existsSync } from 'node:fs';
import path from 'node:path';
import { describe, expect, it } from 'vitest';
import { bitrateAtError, compareAtErrorLevels, knobGrid, paretoFront, pooledPoint, realTimeCharacters } from '../bench/summary.mjs';
import { hasMocapData, mocapFile, repoRoot } from '../data-dir.ts';

const point = (kbps: number, err: number) => ({ kbps, pos_err_max_cm: err });

describe('R–D curve reading', () => {
  const curve = [point(10, 4), point(20, 1), point(15, 5), point(40, 0.25)];

  it('keeps only points no cheaper point beats', () => {
    expect(paretoFront(curve).map((p) => p.kbps)).toEqual([10, 20, 40]);
  });

  it('interpolates log bitrate linearly in log error between front neighbours', () => {
    // 2 cm is halfway between 4 and 1 cm in log error, so halfway between 10 and 20 in log rate.
    const at2 = bitrateAtError(curve, 2);
    expect(at2.how).toBe('interpolated');
    expect(at2.kbps).toBeCloseTo(Math.sqrt(10 * 20), 9);
    expect(bitrateAtError(curve, 1)).toEqual({ kbps: 20, how: 'measured' });
  });

  it('says when the level is beyond the curve on either side', () => {
    expect(bitrateAtError(curve, 8)).toEqual({ kbps: 10, how: 'bound' });
    expect(bitrateAtError(curve, 0.1)).toEqual({ kbps: null, how: 'not-reached' });
  });

  it('interpolates linearly in error towards an exact point', () => {
    const at = bitrateAtError([point(10, 2), point(30, 0)], 1);
    expect(at.kbps).toBeCloseTo(Math.sqrt(10 * 30), 9);
  });

  it('compares each curve with the cheapest baseline reaching the level', () => {
    const rows = compareAtErrorLevels(
      {
        ours: { baseline: false, points: [point(5, 2), point(10, 0.5)] },
        zip: { baseline: true, points: [point(50, 0)] },
        uniform: { baseline: true, points: [point(20, 2), point(40, 1)] },
      },
      [2, 0.5],
    );
    const ours2 = rows.find((r) => r.codec === 'ours' && r.error_cm === 2)!;
    expect(ours2.best_baseline).toBe('uniform');
    expect(ours2.ratio_to_best_baseline).toBeCloseTo(4, 9);
    const ours05 = rows.find((r) => r.codec === 'ours' && r.error_cm === 0.5)!;
    expect(ours05.best_baseline).toBe('zip');
    expect(ours05.ratio_to_best_baseline).toBeCloseTo(5, 9);
  });
});

describe('small helpers', () => {
  it('counts whole characters decodable at 120 fps', () => {
    expect(realTimeCharacters(1)).toBe(8333);
    expect(realTimeCharacters(100)).toBe(83);
    expect(realTimeCharacters(0)).toBeNull();
  });

  it('spaces a wide knob range logarithmically, rounded to its step', () => {
    expect(knobGrid({ kind: 'number', min: 0.001, max: 1, step: 0.001, integer: false }, 4)).toEqual([0.001, 0.01, 0.1, 1]);
    expect(knobGrid({ kind: 'number', min: 4, max: 16, step: 1, integer: true }, 3)).toEqual([4, 10, 16]);
    expect(knobGrid({ kind: 'choice', choices: ['a', 'b'] }, 5)).toEqual(['a', 'b']);
  });
});

const CLI = path.join(repoRoot, 'wasm', 'target', 'release', 'mocap-codec');

describe.skipIf(!hasMocapData || !existsSync(CLI))('pooling matches the CLI', () => {
  it('gives the figures of the `sweep` ALL row for the same clips and setting', () => {
    const clips = [mocapFile('asf-amc/02/02_01.amc'), mocapFile('asf-amc/61/61_06.amc')];
    const metadata = ['--clip-metadata', path.join(repoRoot, 'public', 'cmu-clip-metadata.json')];
    const evalOut = execFileSync(CLI, ['eval', ...clips, '--codec', 'wavelet', '--set', 'alpha=0.05', '--json', ...metadata], { encoding: 'utf8' });
    const pooled = pooledPoint(evalOut.trim().split('\n').map((l) => JSON.parse(l)));
    const sweepOut = execFileSync(CLI, ['sweep', ...clips, '--codec', 'wavelet', '--param', 'alpha=0.05:0.05:0.01', '--csv', ...metadata], { encoding: 'utf8' });
    const [head, ...rows] = sweepOut.trim().split('\n').map((l) => l.split(','));
    const all = Object.fromEntries(head.map((k, i) => [k, rows.find((r) => r[0] === 'ALL')![i]]));
    expect(pooled.payload_bytes).toBe(Number(all.payload_bytes));
    expect(pooled.cr).toBeCloseTo(Number(all.cr), 3);
    expect(pooled.kbps).toBeCloseTo(Number(all.kbps), 3);
    expect(pooled.pos_err_mean_cm).toBeCloseTo(Number(all.pos_err_mean_cm), 4);
    expect(pooled.pos_err_max_cm).toBeCloseTo(Number(all.pos_err_max_cm), 4);
    expect(pooled.vtx_err_max_cm).toBeCloseTo(Number(all.vtx_err_max_cm), 4);
  });
});

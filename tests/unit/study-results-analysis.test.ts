import { describe, expect, it } from 'vitest';
import { compareMethods, dscqsTables, groupThresholds, participantThresholds, ratingTable } from '../../web/src/analysis/results-analysis.ts';
import { welchTTest } from '../../web/src/analysis/statistics.ts';
import { RESULT_COLUMNS } from '../../web/src/study/record-schema.ts';
import type { TrialRecord } from '../../web/src/study/study-records.ts';

let sequence = 0;
function row(fields: Partial<TrialRecord>): TrialRecord {
  const blank = Object.fromEntries(RESULT_COLUMNS.map((c) => [c, null])) as unknown as TrialRecord;
  return { ...blank, block: 'test', sequence: sequence++, trialId: `t${sequence}`, ...fields };
}

describe('results analysis', () => {
  it('per-participant thresholds are each track\'s last estimate; group stats over participants', () => {
    const records = ['a', 'b', 'c'].flatMap((p, i) => [
      row({ sessionKey: p, participant: p, procedure: 'staircase', track: 'walk', thresholdAfter: null }),
      row({ sessionKey: p, participant: p, procedure: 'staircase', track: 'walk', thresholdAfter: 0.01 + i * 0.002 }),
      row({ sessionKey: p, participant: p, procedure: 'staircase', track: 'salsa', thresholdAfter: 0.02 }),
      row({ sessionKey: p, participant: p, procedure: 'staircase', block: 'catch', correct: i > 0 }),
    ]);
    const rows = participantThresholds(records);
    expect(rows.map((r) => r.tracks.walk)).toEqual([0.01, 0.012, 0.014]);
    expect(rows[0].mean).toBeCloseTo(0.015, 12);
    expect(rows.map((r) => r.catchCorrect)).toEqual([0, 1, 1]);
    const walk = groupThresholds(rows).find((g) => g.track === 'walk')!.summary;
    expect(walk.mean).toBeCloseTo(0.012, 12);
    expect(walk.sd).toBeCloseTo(0.002, 12);
    expect(walk.ci95).toBeCloseTo((4.302653 * 0.002) / Math.sqrt(3), 6);
  });

  it('rating: mean per condition and one-tailed Welch tests per CR band against the baseline', () => {
    const scores = { perceptual: [4.5, 4, 5, 4.5], uniform: [3.5, 3, 4, 3.5] };
    const records = Object.entries(scores).flatMap(([method, list]) =>
      list.map((score, i) => row({ procedure: 'rating', method, condition: `walk-${method}`, score, cr: 31 + i, sessionKey: `s${i}` })),
    );
    const table = ratingTable(records);
    expect(table.find((r) => r.condition === 'walk-perceptual')!.mean).toBe(4.5);
    const [comparison] = compareMethods(records, 'uniform');
    expect(comparison.crBand).toBe('30–40:1');
    expect(comparison.test).toEqual(welchTTest(scores.perceptual, scores.uniform));
    expect(comparison.test.pGreater).toBeLessThan(0.01);
  });

  it('DSCQS tables use the stored difference per trial', () => {
    const records = [1, 2, 3].map((d, i) => row({ procedure: 'dscqs', condition: 'walk cr 40', difference: d, cr: 40, sessionKey: `s${i}` }));
    const { dmos, screening } = dscqsTables(records);
    expect(dmos[0].mean).toBe(2);
    expect(screening.every((s) => !s.rejected)).toBe(true);
  });
});

import { describe, expect, it } from 'vitest';
import { compareMethods, dscqsTables, groupThresholds, participantThresholds, ratingTable } from '../../web/src/analysis/results-analysis.ts';
import { pairedTTest, welchTTest } from '../../web/src/analysis/statistics.ts';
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

  it('rating: mean per condition; one-tailed t-tests per CR band on each participant\'s mean, paired when they rated both', () => {
    // Four participants, three trials per method each: twelve trials per method, four observers.
    const perParticipant = { perceptual: [[4.5, 4, 5], [4, 4, 4.5], [5, 4.5, 4.5], [3.5, 4, 3.5]], uniform: [[3.5, 3, 4], [4, 3.5, 3.5], [3, 3.5, 4], [3.5, 3.5, 3]] };
    const records = Object.entries(perParticipant).flatMap(([method, lists]) =>
      lists.flatMap((list, p) => list.map((score, i) => row({ procedure: 'rating', method, condition: `walk-${method}`, score, cr: 31 + i, sessionKey: `s${p}` }))),
    );
    const table = ratingTable(records);
    expect(table.find((r) => r.condition === 'walk-perceptual')!.n).toBe(12);
    const [comparison] = compareMethods(records, 'uniform');
    expect(comparison.crBand).toBe('30–40:1');
    const means = (lists: number[][]) => lists.map((l) => l.reduce((a, b) => a + b, 0) / l.length);
    expect(comparison.kind).toBe('paired');
    expect(comparison.n).toEqual([4, 4]);
    expect(comparison.test).toEqual(pairedTTest(means(perParticipant.perceptual), means(perParticipant.uniform)));
    expect(comparison.test.df).toBe(3);
    // Treating the 24 trials as independent claims far more certainty than four observers give.
    const trialLevel = welchTTest(perParticipant.perceptual.flat(), perParticipant.uniform.flat());
    expect(trialLevel.pGreater).toBeLessThan(comparison.test.pGreater / 3);
  });

  it('rating: different participants per method are compared by Welch over their means', () => {
    const scores = { perceptual: { a: [5, 4], b: [4, 4], c: [4.5, 5] }, uniform: { d: [3, 3.5], e: [4, 3], f: [3.5, 3.5] } };
    const records = Object.entries(scores).flatMap(([method, byParticipant]) =>
      Object.entries(byParticipant).flatMap(([p, list]) => list.map((score) => row({ procedure: 'rating', method, condition: method, score, cr: 25, sessionKey: p }))),
    );
    const [comparison] = compareMethods(records, 'uniform');
    expect(comparison.kind).toBe('welch');
    expect(comparison.n).toEqual([3, 3]);
    expect(comparison.test).toEqual(welchTTest([4.5, 4, 4.75], [3.25, 3.5, 3.5]));
  });

  it('DSCQS tables use the stored difference per trial', () => {
    const records = [1, 2, 3].map((d, i) => row({ procedure: 'dscqs', condition: 'walk cr 40', difference: d, cr: 40, sessionKey: `s${i}` }));
    const { dmos, screening } = dscqsTables(records);
    expect(dmos[0].mean).toBe(2);
    expect(screening.every((s) => !s.rejected)).toBe(true);
  });
});

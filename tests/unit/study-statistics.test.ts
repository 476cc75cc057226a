import { describe, expect, it } from 'vitest';
import { dmosByCondition, screenObservers, type DifferenceScore } from '../../web/src/analysis/dscqs-analysis.ts';
import { fitPsychometric, fitWithConfidence, logLikelihood } from '../../web/src/analysis/psychometric-fit.ts';
import { pairedTTest, sampleSd, studentTCdf, studentTQuantile, summarise, welchTTest } from '../../web/src/analysis/statistics.ts';
import { probabilityCorrect, type PsychometricFunction } from '../../web/src/study/psychometric.ts';
import { gaussian, rngFor } from '../../web/src/study/random.ts';

describe('Student t', () => {
  it('matches printed t tables', () => {
    expect(studentTQuantile(0.975, 1)).toBeCloseTo(12.7062, 3);
    expect(studentTQuantile(0.975, 5)).toBeCloseTo(2.5706, 4);
    expect(studentTQuantile(0.975, 10)).toBeCloseTo(2.2281, 4);
    expect(studentTQuantile(0.95, 10)).toBeCloseTo(1.8125, 4);
    expect(studentTQuantile(0.975, 30)).toBeCloseTo(2.0423, 4);
    expect(studentTQuantile(0.975, 1e6)).toBeCloseTo(1.96, 2);
  });

  it('matches the closed forms for 1, 2 and 4 degrees of freedom', () => {
    expect(studentTCdf(1, 1)).toBeCloseTo(0.75, 12); // Cauchy
    expect(studentTCdf(1, 2)).toBeCloseTo(0.5 + 1 / (2 * Math.sqrt(3)), 12);
    const t = 2.5;
    const x = t / Math.sqrt(1 + (t * t) / 4);
    expect(studentTCdf(t, 4)).toBeCloseTo(0.5 + (3 / 8) * x * (1 - (t * t) / (12 * (1 + (t * t) / 4))), 12);
    expect(studentTCdf(-t, 4)).toBeCloseTo(1 - studentTCdf(t, 4), 12);
  });
});

describe('summaries and t-tests', () => {
  it('mean, SD and 95 % CI', () => {
    const s = summarise([4, 5, 4.5, 3.5, 5]);
    expect(s.mean).toBeCloseTo(4.4, 12);
    expect(s.sd).toBeCloseTo(Math.sqrt(0.425), 12);
    expect(s.ci95).toBeCloseTo((2.776445 * Math.sqrt(0.425)) / Math.sqrt(5), 5); // t(0.975, 4)
  });

  it('Welch: t and the Welch–Satterthwaite df by hand', () => {
    const r = welchTTest([2, 4, 6, 8, 10], [1, 2, 3, 4, 5]);
    expect(r.t).toBeCloseTo(3 / Math.sqrt(2.5), 10);
    expect(r.df).toBeCloseTo(6.25 / 1.0625, 10);
    expect(r.pGreater).toBeGreaterThan(0.025);
    expect(r.pGreater).toBeLessThan(0.1);
  });

  it('paired: one-tailed p from the closed-form df = 4 CDF', () => {
    const r = pairedTTest([3, 5, 7, 9, 11], [2, 3, 4, 5, 6]);
    const t = 3 / (Math.sqrt(2.5) / Math.sqrt(5));
    expect(r.t).toBeCloseTo(t, 10);
    const x = t / Math.sqrt(1 + (t * t) / 4);
    const cdf = 0.5 + (3 / 8) * x * (1 - (t * t) / (12 * (1 + (t * t) / 4)));
    expect(r.pGreater).toBeCloseTo(1 - cdf, 10);
    expect(sampleSd([1])).toBeNaN();
  });
});

describe('DSCQS', () => {
  it('DMOS per condition with a Student-t CI', () => {
    const scores: DifferenceScore[] = [
      { participant: 'a', condition: 'walk@40', difference: 0, cr: 40 },
      { participant: 'b', condition: 'walk@40', difference: 1, cr: 40 },
      { participant: 'c', condition: 'walk@40', difference: 2, cr: 40 },
      { participant: 'a', condition: 'walk@80', difference: 2, cr: 80 },
      { participant: 'b', condition: 'walk@80', difference: 3, cr: 82 },
      { participant: 'c', condition: 'walk@80', difference: 4, cr: 84 },
    ];
    const rows = dmosByCondition(scores);
    const at40 = rows.find((r) => r.condition === 'walk@40')!;
    expect(at40.mean).toBe(1);
    expect(at40.ci95).toBeCloseTo((4.302653 * 1) / Math.sqrt(3), 5);
    expect(rows.find((r) => r.condition === 'walk@80')!.cr).toBe(82);
    expect(dmosByCondition(scores, new Set(['c'])).find((r) => r.condition === 'walk@40')!.mean).toBe(0.5);
  });

  it('BT.500 screening rejects an erratic observer, not a consistently strict one', () => {
    const panel = (odd: (i: number) => number) => {
      const random = rngFor('screen');
      const scores: DifferenceScore[] = [];
      for (let p = 0; p < 15; p++) {
        for (let i = 0; i < 48; i++) {
          const difference = (i % 4) * 0.6 + 0.4 * gaussian(random) + (p === 0 ? odd(i) : 0);
          scores.push({ participant: `p${p}`, condition: `c${i}`, difference, cr: null });
        }
      }
      return screenObservers(scores);
    };
    // Erratic: far off the panel, both ways → rejected, and nobody else.
    const erratic = panel((i) => (i % 2 === 0 ? 1.2 : -1.2));
    expect(erratic.find((r) => r.participant === 'p0')!.rejected).toBe(true);
    expect(erratic.filter((r) => r.rejected)).toHaveLength(1);
    // Strict: just as far off, always the same way → kept (BT.500's |P − Q| / (P + Q) rule).
    const strict = panel(() => 1.2);
    expect(strict.find((r) => r.participant === 'p0')!.above).toBeGreaterThan(0);
    expect(strict.filter((r) => r.rejected)).toHaveLength(0);
  });
});

describe('psychometric fit', () => {
  const truth: PsychometricFunction = { shape: 'weibull', threshold: 0.012, slope: 3, guess: 0.5, lapse: 0.02 };
  const levels = [0.004, 0.008, 0.012, 0.016, 0.02, 0.024];
  const data = levels.flatMap((level) => {
    const random = rngFor('fit', level);
    return Array.from({ length: 400 }, () => ({ level, correct: random() < probabilityCorrect(truth, level) }));
  });

  it('recovers the generating function and beats a grid search', () => {
    const { fit, logLikelihood: ll } = fitPsychometric(data, { shape: 'weibull', guess: 0.5, lapse: 0.02 });
    expect(Math.abs(fit.threshold - 0.012) / 0.012).toBeLessThan(0.05);
    expect(Math.abs(fit.slope - 3) / 3).toBeLessThan(0.2);
    let best = -Infinity;
    for (let t = 0.008; t <= 0.016; t += 0.0002) for (let s = 1.5; s <= 5; s += 0.05) best = Math.max(best, logLikelihood({ ...truth, threshold: t, slope: s }, data));
    expect(ll).toBeGreaterThanOrEqual(best - 1e-6);
  });

  it('bootstrap CI covers the truth and narrows with more data', () => {
    const wide = fitWithConfidence(data.filter((_, i) => i % 8 === 0), { shape: 'weibull', guess: 0.5, lapse: 0.02, targetProbability: 0.7071, bootstrap: 60, seed: 'b' });
    const narrow = fitWithConfidence(data, { shape: 'weibull', guess: 0.5, lapse: 0.02, targetProbability: 0.7071, bootstrap: 60, seed: 'b' });
    expect(narrow.thresholdCi[0]).toBeLessThan(0.012);
    expect(narrow.thresholdCi[1]).toBeGreaterThan(0.012);
    expect(narrow.thresholdCi[1] - narrow.thresholdCi[0]).toBeLessThan(wide.thresholdCi[1] - wide.thresholdCi[0]);
  });
});

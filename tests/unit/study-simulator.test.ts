import { readFileSync } from 'node:fs';
import path from 'node:path';
import { describe, expect, it } from 'vitest';
import { adaptiveProcedure } from '../../web/src/study/adaptive-procedure.ts';
import { validateProtocol } from '../../web/src/study/protocol.ts';
import { levelAt, probabilityCorrect, type PsychometricFunction } from '../../web/src/study/psychometric.ts';
import { withQuestPlusDefaults } from '../../web/src/study/quest-plus.ts';
import { rngFor } from '../../web/src/study/random.ts';
import { biasTable, THESIS_OBSERVERS } from '../../web/src/study/simulate-cli.ts';
import { quantile, simulate, simulateRun } from '../../web/src/study/simulator.ts';
import { withStaircaseDefaults, type StaircaseParams } from '../../web/src/study/staircase.ts';

const observer: PsychometricFunction = { shape: 'weibull', threshold: 0.012, slope: 3, guess: 0.5, lapse: 0.02 };

function thesisParams(): StaircaseParams {
  const raw = JSON.parse(readFileSync(path.resolve(__dirname, '../../study-protocols/2afc-staircase-et.json'), 'utf8'));
  const result = validateProtocol(raw);
  if (!result.ok) throw new Error(result.errors.join());
  return result.protocol.procedure.params as StaircaseParams;
}

describe('psychometric functions', () => {
  it('Weibull reference values', () => {
    // At the threshold the Weibull core is 1 − e^−1.
    expect(probabilityCorrect(observer, 0.012)).toBeCloseTo(0.5 + 0.48 * (1 - Math.exp(-1)), 12);
    expect(levelAt(observer, 0.7071)).toBeCloseTo(0.012 * Math.pow(-Math.log(1 - (0.7071 - 0.5) / 0.48), 1 / 3), 12);
    const logistic: PsychometricFunction = { shape: 'logistic', threshold: 0.9, slope: 100, guess: 0.5, lapse: 0 };
    expect(probabilityCorrect(logistic, 0.9)).toBeCloseTo(0.75, 12);
    expect(levelAt(logistic, probabilityCorrect(logistic, 0.93))).toBeCloseTo(0.93, 10);
  });
});

describe('simulator', () => {
  it('an ideal observer (a step at 0.013) gives the exact threshold of the thesis rule', () => {
    const step: PsychometricFunction = { shape: 'weibull', threshold: 0.013, slope: 1e6, guess: 0, lapse: 0 };
    const run = simulateRun(adaptiveProcedure('staircase', thesisParams()), step, rngFor('x'));
    // Levels above 0.013 are always right, below always wrong: reversals alternate 0.014 / 0.012.
    expect(run.estimate).toBeCloseTo((0.012 + 0.014 + 0.012) / 3, 9);
  });

  it('is reproducible from its seed', () => {
    const proc = adaptiveProcedure('staircase', thesisParams());
    const a = simulate(proc, observer, { runs: 50, seed: 's', targetProbability: 0.7071 });
    expect(simulate(proc, observer, { runs: 50, seed: 's', targetProbability: 0.7071 })).toEqual(a);
  });

  it('a small-step, long 2-down-1-up converges near the textbook 70.7 % point', () => {
    const fine = withStaircaseDefaults({ startVal: 0.024, stepSizes: [0.002, 0.001, 0.0005], nDown: 2, nUp: 1, minVal: 0.0005, stopReversals: 40, thresholdReversals: 30, maxTrials: 1000 });
    const s = simulate(adaptiveProcedure('staircase', fine), observer, { runs: 300, seed: 'fine', targetProbability: 0.7071 });
    expect(Math.abs(s.convergedProbability - 0.7071)).toBeLessThan(0.03);
    expect(Math.abs(s.relativeBias)).toBeLessThan(0.05);
  });

  it('bias table of the thesis rule: the fixed 0.002 step lands where the slope puts it, not at 70.7 %', () => {
    const rows = biasTable(thesisParams(), THESIS_OBSERVERS, 1500, 'thesis-bias');
    const at = (threshold: number, slope: number) => rows.find((r) => r.observer.threshold === threshold && r.observer.slope === slope)!.summary;
    for (const threshold of [0.008, 0.012, 0.016]) {
      // Shallow observers: converges above the 70.7 % level (≈ 0.75–0.77 correct), biased high by > 10 %.
      expect(at(threshold, 1.5).convergedProbability).toBeGreaterThan(0.73);
      expect(at(threshold, 1.5).relativeBias).toBeGreaterThan(0.1);
      // Steep observers: below it (≈ 0.62–0.67 correct), biased low.
      expect(at(threshold, 6).convergedProbability).toBeLessThan(0.68);
      expect(at(threshold, 6).bias).toBeLessThan(0);
    }
    // The spread is about the step size or more: one run says little about one observer.
    for (const row of rows) expect(row.summary.sd).toBeGreaterThan(0.0013);
  });

  it('QUEST+ estimates a Weibull threshold with less spread than the thesis staircase', () => {
    const params = withQuestPlusDefaults({
      levels: { min: 0.002, max: 0.06, count: 30, spacing: 'log' },
      thresholds: { min: 0.002, max: 0.06, count: 30, spacing: 'log' },
      slopes: [1.5, 3, 6],
      stopTrials: 35,
    });
    const q = simulate(adaptiveProcedure('quest-plus', params), observer, { runs: 60, seed: 'q', targetProbability: 0.7071 });
    const estimatesVsThreshold = Math.abs(q.mean - observer.threshold) / observer.threshold;
    expect(estimatesVsThreshold).toBeLessThan(0.1);
    const s = simulate(adaptiveProcedure('staircase', thesisParams()), observer, { runs: 300, seed: 'q', targetProbability: 0.7071 });
    expect(q.sd / observer.threshold).toBeLessThan(s.sd / s.targetLevel);
  });

  it('quantile interpolates', () => {
    expect(quantile([1, 2, 3, 4], 0.5)).toBe(2.5);
    expect(quantile([1, 2, 3, 4], 0)).toBe(1);
  });
});

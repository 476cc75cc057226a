import { readFileSync } from 'node:fs';
import path from 'node:path';
import { describe, expect, it } from 'vitest';
import { adaptiveProcedure } from '../../web/src/study/adaptive-procedure.ts';
import { validateProtocol } from '../../web/src/study/protocol.ts';
import { levelAt, probabilityCorrect, type PsychometricFunction } from '../../web/src/study/psychometric.ts';
import { gridValues, questPlusLevelAt, questPlusStart } from '../../web/src/study/quest-plus.ts';
import { rngFor } from '../../web/src/study/random.ts';
import { biasTable, THESIS_OBSERVERS, THESIS_RANGE_QUEST_PLUS } from '../../web/src/study/simulate-cli.ts';
import { estimandOf, precisionByTrials, quantile, simulate, simulateRun, trueValue } from '../../web/src/study/simulator.ts';
import { nominalTarget, withStaircaseDefaults, type StaircaseParams } from '../../web/src/study/staircase.ts';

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
    const a = simulate(proc, observer, { runs: 50, seed: 's', estimand: { kind: 'level', probability: 0.7071 } });
    expect(simulate(proc, observer, { runs: 50, seed: 's', estimand: { kind: 'level', probability: 0.7071 } })).toEqual(a);
  });

  it('a small-step, long 2-down-1-up converges near the textbook 70.7 % point', () => {
    const fine = withStaircaseDefaults({ startVal: 0.024, stepSizes: [0.002, 0.001, 0.0005], nDown: 2, nUp: 1, minVal: 0.0005, stopReversals: 40, thresholdReversals: 30, maxTrials: 1000 });
    const s = simulate(adaptiveProcedure('staircase', fine), observer, { runs: 300, seed: 'fine', estimand: estimandOf('staircase', fine) });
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

  it('QUEST+ is judged on its α, not on a staircase\'s target level', () => {
    const params = { ...THESIS_RANGE_QUEST_PLUS, stopTrials: 35 };
    const estimand = estimandOf('quest-plus', params);
    expect(estimand).toEqual({ kind: 'alpha', shape: 'weibull' });
    const q = simulate(adaptiveProcedure('quest-plus', params), observer, { runs: 60, seed: 'q', estimand });
    expect(q.truth).toBe(observer.threshold);
    expect(Math.abs(q.relativeBias)).toBeLessThan(0.05);
    // Against the 75 % point (what `run` compared with before) the same estimates read as > +10 % "bias".
    expect((q.mean - levelAt(observer, 0.75)) / levelAt(observer, 0.75)).toBeGreaterThan(0.1);
    // α of one family says nothing about an observer of another.
    expect(() => trueValue({ ...observer, shape: 'logistic' }, estimand)).toThrow(/compare at a level/);
  });

  it('QUEST+\'s level at a probability is the posterior mean of each hypothesis\' level', () => {
    const params = THESIS_RANGE_QUEST_PLUS;
    const start = questPlusStart(params);
    // All mass on one hypothesis (threshold-major grid: threshold 10, slope 3, the one lapse): its level exactly.
    const k = 10 * params.slopes.length + params.slopes.indexOf(3);
    const certain = { ...start, logPosterior: start.logPosterior.map((_, i) => (i === k ? 0 : -1e9)) };
    const alpha = gridValues(params.thresholds)[10];
    expect(questPlusLevelAt(params, certain, 0.7071)).toBeCloseTo(levelAt({ ...observer, threshold: alpha }, 0.7071), 12);
    // Half on slope 1.5, half on slope 6 at that threshold: the mean of the two levels.
    const split = { ...start, logPosterior: start.logPosterior.map((_, i) => (i === k - 1 || i === k + 1 ? 0 : -1e9)) };
    const level = (slope: number) => levelAt({ ...observer, threshold: alpha, slope }, 0.7071);
    expect(questPlusLevelAt(params, split, 0.7071)).toBeCloseTo((level(1.5) + level(6)) / 2, 12);
  });

  it('trials to precision, like with like: both estimate the level at 70.7 %; QUEST+ tightens with trials, the fixed-step staircase does not', () => {
    const options = { runs: 60, seed: 'precision', trials: [10, 30, 60], probability: nominalTarget(thesisParams()) };
    const q = precisionByTrials('quest-plus', THESIS_RANGE_QUEST_PLUS, observer, options);
    const s = precisionByTrials('staircase', thesisParams(), observer, options);
    expect(q.map((r) => r.trials)).toEqual([10, 30, 60]);
    expect(q[2].relativeRmse).toBeLessThan(q[0].relativeRmse / 2);
    expect(Math.abs(q[2].relativeBias)).toBeLessThan(0.06);
    // The staircase's estimate stays the mean of three reversals a 0.002 step apart.
    expect(s[2].relativeSd).toBeGreaterThan(0.7 * s[1].relativeSd);
    expect(q[2].relativeSd).toBeLessThan(s[2].relativeSd);
    // Before its first reversal a staircase has no estimate; QUEST+ always has one.
    expect(s[0].missing).toBeGreaterThan(0);
    expect(q[0].missing).toBe(0);
    // A staircase has no estimate of a level other than its own target.
    expect(() => precisionByTrials('staircase', thesisParams(), observer, { ...options, probability: 0.75 })).toThrow(/converges on 0.7071/);
  });

  it('quantile interpolates', () => {
    expect(quantile([1, 2, 3, 4], 0.5)).toBe(2.5);
    expect(quantile([1, 2, 3, 4], 0)).toBe(1);
  });
});

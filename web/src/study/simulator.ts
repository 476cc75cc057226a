/**
 * Runs an adaptive procedure against simulated observers whose psychometric function is known
 * and reports where its estimate lands: mean, bias (against the function's value at the rule's
 * nominal target and against its threshold parameter), spread and percentiles. The same code
 * predicts the spread the end-to-end test checks the browser's estimate against.
 */
import type { AdaptiveProcedure } from './adaptive-procedure.ts';
import { levelAt, probabilityCorrect, type PsychometricFunction } from './psychometric.ts';
import { rngFor } from './random.ts';

export interface SimulationSummary {
  runs: number;
  /** Runs that ended without an estimate (no reversal), left out of the statistics. */
  missing: number;
  mean: number;
  sd: number;
  p025: number;
  p50: number;
  p975: number;
  meanTrials: number;
  /** The observer's level at the target probability (the "truth" the rule aims at). */
  targetLevel: number;
  bias: number;
  /** Bias relative to targetLevel, as a fraction. */
  relativeBias: number;
  /** P(correct) of the observer at the mean estimate: where the rule actually converged. */
  convergedProbability: number;
}

export interface SimulatedRun {
  estimate: number | null;
  trials: number;
  levels: number[];
}

/** One run; `random` decides every simulated answer. */
export function simulateRun(procedure: AdaptiveProcedure, observer: PsychometricFunction, random: () => number): SimulatedRun {
  let state = procedure.start();
  const levels: number[] = [];
  // The procedures cap their own trials; the guard only protects against a broken procedure.
  for (let guard = 0; !state.finished && guard < 100_000; guard++) {
    levels.push(state.level);
    state = procedure.step(state, random() < probabilityCorrect(observer, state.level));
  }
  return { estimate: procedure.threshold(state), trials: state.trials, levels };
}

export function simulate(
  procedure: AdaptiveProcedure,
  observer: PsychometricFunction,
  options: { runs: number; seed: string; targetProbability: number },
): SimulationSummary {
  const estimates: number[] = [];
  let trials = 0;
  let missing = 0;
  for (let r = 0; r < options.runs; r++) {
    const run = simulateRun(procedure, observer, rngFor(options.seed, 'run', r));
    trials += run.trials;
    if (run.estimate === null) missing++;
    else estimates.push(run.estimate);
  }
  estimates.sort((a, b) => a - b);
  const n = estimates.length;
  const mean = estimates.reduce((a, b) => a + b, 0) / n;
  const sd = Math.sqrt(estimates.reduce((a, b) => a + (b - mean) ** 2, 0) / (n - 1));
  const targetLevel = levelAt(observer, options.targetProbability);
  return {
    runs: options.runs,
    missing,
    mean,
    sd,
    p025: quantile(estimates, 0.025),
    p50: quantile(estimates, 0.5),
    p975: quantile(estimates, 0.975),
    meanTrials: trials / options.runs,
    targetLevel,
    bias: mean - targetLevel,
    relativeBias: (mean - targetLevel) / targetLevel,
    convergedProbability: probabilityCorrect(observer, mean),
  };
}

/** Linear-interpolated quantile of sorted values. */
export function quantile(sorted: readonly number[], q: number): number {
  if (sorted.length === 0) return Number.NaN;
  const pos = (sorted.length - 1) * q;
  const lo = Math.floor(pos);
  const hi = Math.ceil(pos);
  return sorted[lo] + (sorted[hi] - sorted[lo]) * (pos - lo);
}

/**
 * Maximum-likelihood fit of a 2AFC psychometric function (threshold and slope; guess and lapse
 * fixed) to pooled binary answers, with a parametric-bootstrap 95 % confidence interval of the
 * threshold. Optimised by Nelder–Mead over (log threshold, log slope).
 */
import { levelAt, probabilityCorrect, type PsychometricFunction, type PsychometricShape } from '../study/psychometric.ts';
import { rngFor } from '../study/random.ts';

export interface BinaryObservation {
  level: number;
  correct: boolean;
}

export interface PsychometricFit {
  fit: PsychometricFunction;
  logLikelihood: number;
  /** Level at the target probability (e.g. 0.7071), with its bootstrap 95 % interval. */
  targetProbability: number;
  targetLevel: number;
  targetLevelCi: [number, number];
  thresholdCi: [number, number];
}

/** Answers counted per level: the likelihood depends on nothing else, and adaptive procedures revisit few levels. */
interface LevelCount {
  level: number;
  trials: number;
  correct: number;
}

function countByLevel(data: readonly BinaryObservation[]): LevelCount[] {
  const counts = new Map<number, LevelCount>();
  for (const d of data) {
    const c = counts.get(d.level) ?? { level: d.level, trials: 0, correct: 0 };
    c.trials++;
    if (d.correct) c.correct++;
    counts.set(d.level, c);
  }
  return [...counts.values()];
}

function countedLogLikelihood(f: PsychometricFunction, counts: readonly LevelCount[]): number {
  let ll = 0;
  for (const c of counts) {
    const p = Math.min(1 - 1e-12, Math.max(1e-12, probabilityCorrect(f, c.level)));
    ll += c.correct * Math.log(p) + (c.trials - c.correct) * Math.log(1 - p);
  }
  return ll;
}

export function logLikelihood(f: PsychometricFunction, data: readonly BinaryObservation[]): number {
  return countedLogLikelihood(f, countByLevel(data));
}

/** Nelder–Mead minimisation in 2-D. */
function nelderMead(f: (x: [number, number]) => number, start: [number, number], scale: [number, number]): [number, number] {
  let simplex: [number, number][] = [start, [start[0] + scale[0], start[1]], [start[0], start[1] + scale[1]]];
  let values = simplex.map(f);
  for (let iter = 0; iter < 400; iter++) {
    const order = [0, 1, 2].sort((a, b) => values[a] - values[b]);
    simplex = order.map((i) => simplex[i]);
    values = order.map((i) => values[i]);
    if (Math.abs(values[2] - values[0]) < 1e-10) break;
    const centroid: [number, number] = [(simplex[0][0] + simplex[1][0]) / 2, (simplex[0][1] + simplex[1][1]) / 2];
    const along = (t: number): [number, number] => [centroid[0] + t * (simplex[2][0] - centroid[0]), centroid[1] + t * (simplex[2][1] - centroid[1])];
    const reflected = along(-1);
    const fr = f(reflected);
    if (fr < values[0]) {
      const expanded = along(-2);
      const fe = f(expanded);
      [simplex[2], values[2]] = fe < fr ? [expanded, fe] : [reflected, fr];
    } else if (fr < values[1]) {
      [simplex[2], values[2]] = [reflected, fr];
    } else {
      const contracted = along(0.5);
      const fc = f(contracted);
      if (fc < values[2]) [simplex[2], values[2]] = [contracted, fc];
      else {
        for (const i of [1, 2]) {
          simplex[i] = [(simplex[i][0] + simplex[0][0]) / 2, (simplex[i][1] + simplex[0][1]) / 2];
          values[i] = f(simplex[i]);
        }
      }
    }
  }
  return simplex[values.indexOf(Math.min(...values))];
}

export interface FitOptions {
  shape: PsychometricShape;
  guess: number;
  lapse: number;
}

/** ML estimate of threshold and slope. Logistic thresholds are fitted directly (they may be ≤ 0). */
export function fitPsychometric(data: readonly BinaryObservation[], options: FitOptions): { fit: PsychometricFunction; logLikelihood: number } {
  return fitCounts(countByLevel(data), options);
}

/**
 * The search is bounded (as psignifit's priors bound it): the threshold within a decade of the
 * tested levels (logistic: two ranges), the Weibull slope in [0.3, 50]. Answers that do not
 * rise with the level (a random responder) would otherwise send it to a flat function with an
 * infinite threshold; bounded, the threshold sits at the edge, far outside the tested range.
 */
function fitCounts(counts: readonly LevelCount[], options: FitOptions): { fit: PsychometricFunction; logLikelihood: number } {
  const levels = counts.flatMap((c) => Array<number>(c.trials).fill(c.level));
  const middle = levels.slice().sort((a, b) => a - b)[Math.floor(levels.length / 2)];
  const [lo, hi] = [Math.min(...levels), Math.max(...levels)];
  const spread = hi - lo || Math.abs(middle) || 1;
  const weibull = options.shape === 'weibull';
  const make = ([a, b]: [number, number]): PsychometricFunction => ({
    shape: options.shape,
    threshold: weibull ? Math.exp(a) : a,
    slope: Math.exp(b),
    guess: options.guess,
    lapse: options.lapse,
  });
  const inBounds = ([a, b]: [number, number]) => weibull
    ? a >= Math.log(lo / 10) && a <= Math.log(hi * 10) && b >= Math.log(0.3) && b <= Math.log(50)
    : a >= lo - 2 * spread && a <= hi + 2 * spread && b >= Math.log(0.1 / spread) && b <= Math.log(1000 / spread);
  const start: [number, number] = weibull ? [Math.log(middle), Math.log(3)] : [middle, Math.log(4 / spread)];
  const best = nelderMead((x) => (inBounds(x) ? -countedLogLikelihood(make(x), counts) : Number.POSITIVE_INFINITY), start, weibull ? [0.3, 0.5] : [spread / 4, 0.5]);
  const fit = make(best);
  return { fit, logLikelihood: countedLogLikelihood(fit, counts) };
}

/** Fit plus a parametric bootstrap (data re-simulated from the fit at the same levels). */
export function fitWithConfidence(data: readonly BinaryObservation[], options: FitOptions & { targetProbability: number; bootstrap: number; seed: string }): PsychometricFit {
  const counts = countByLevel(data);
  const { fit, logLikelihood: ll } = fitCounts(counts, options);
  const thresholds: number[] = [];
  const targets: number[] = [];
  for (let b = 0; b < options.bootstrap; b++) {
    const random = rngFor(options.seed, 'bootstrap', b);
    const resampled = counts.map((c) => {
      const p = probabilityCorrect(fit, c.level);
      let correct = 0;
      for (let i = 0; i < c.trials; i++) if (random() < p) correct++;
      return { ...c, correct };
    });
    const refit = fitCounts(resampled, options).fit;
    thresholds.push(refit.threshold);
    targets.push(levelAt(refit, options.targetProbability));
  }
  const interval = (values: number[]): [number, number] => {
    const sorted = values.filter(Number.isFinite).sort((a, b) => a - b);
    return [sorted[Math.floor(0.025 * (sorted.length - 1))], sorted[Math.ceil(0.975 * (sorted.length - 1))]];
  };
  return {
    fit,
    logLikelihood: ll,
    targetProbability: options.targetProbability,
    targetLevel: levelAt(fit, options.targetProbability),
    targetLevelCi: interval(targets),
    thresholdCi: interval(thresholds),
  };
}

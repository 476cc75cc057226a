/**
 * Psychometric functions for forced-choice tasks: P(correct | level) = γ + (1 − γ − λ)·F(level).
 * Levels are distortion magnitudes (larger = easier to tell from the original), so F rises with
 * the level. γ is the guess rate (0.5 for 2AFC), λ the lapse rate.
 */

export type PsychometricShape = 'weibull' | 'logistic';

export interface PsychometricFunction {
  shape: PsychometricShape;
  /** Weibull scale / logistic midpoint, in level units. */
  threshold: number;
  /** Weibull exponent β / logistic slope in 1/level units. */
  slope: number;
  guess: number;
  lapse: number;
}

/** The core F(level) in [0, 1], before guess and lapse. */
export function coreProbability(shape: PsychometricShape, level: number, threshold: number, slope: number): number {
  if (shape === 'weibull') return level <= 0 ? 0 : 1 - Math.exp(-Math.pow(level / threshold, slope));
  return 1 / (1 + Math.exp(-slope * (level - threshold)));
}

export function probabilityCorrect(f: PsychometricFunction, level: number): number {
  return f.guess + (1 - f.guess - f.lapse) * coreProbability(f.shape, level, f.threshold, f.slope);
}

/** The level at which P(correct) = p; NaN if p is outside (γ, 1 − λ). */
export function levelAt(f: PsychometricFunction, p: number): number {
  const core = (p - f.guess) / (1 - f.guess - f.lapse);
  if (!(core > 0 && core < 1)) return Number.NaN;
  if (f.shape === 'weibull') return f.threshold * Math.pow(-Math.log(1 - core), 1 / f.slope);
  return f.threshold + Math.log(core / (1 - core)) / f.slope;
}

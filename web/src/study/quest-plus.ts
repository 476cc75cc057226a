/**
 * QUEST+ (Watson 2017) for one forced-choice psychometric function: a posterior over a grid of
 * (threshold, slope, lapse); each trial presents the level that minimises the expected entropy
 * of the posterior after the answer. The state keeps the log posterior as a plain array, so it
 * is saved and restored like the staircase's.
 */
import { levelAt, probabilityCorrect, type PsychometricShape } from './psychometric.ts';

export interface GridSpec {
  min: number;
  max: number;
  count: number;
  spacing: 'lin' | 'log';
}

export interface QuestPlusParams {
  shape: PsychometricShape;
  guess: number;
  levels: GridSpec;
  thresholds: GridSpec;
  slopes: number[];
  lapses: number[];
  stopTrials: number;
}

const GRID_SCHEMA = {
  type: 'object',
  additionalProperties: false,
  required: ['min', 'max', 'count'],
  properties: {
    min: { type: 'number' },
    max: { type: 'number' },
    count: { type: 'integer', minimum: 2, maximum: 400 },
    spacing: { enum: ['lin', 'log'], default: 'lin' },
  },
} as const;

export const QUEST_PLUS_PARAMS_SCHEMA = {
  type: 'object',
  additionalProperties: false,
  required: ['levels', 'thresholds', 'slopes', 'stopTrials'],
  properties: {
    shape: { enum: ['weibull', 'logistic'], default: 'weibull', description: 'Psychometric function family.' },
    guess: { type: 'number', minimum: 0, maximum: 1, default: 0.5, description: 'Guess rate γ (0.5 for 2AFC).' },
    levels: { ...GRID_SCHEMA, description: 'Levels the procedure may present.' },
    thresholds: { ...GRID_SCHEMA, description: 'Grid of candidate thresholds.' },
    slopes: { type: 'array', minItems: 1, items: { type: 'number', exclusiveMinimum: 0 }, description: 'Candidate slopes.' },
    lapses: { type: 'array', minItems: 1, items: { type: 'number', minimum: 0, maximum: 0.5 }, default: [0.02], description: 'Candidate lapse rates.' },
    stopTrials: { type: 'integer', minimum: 1, description: 'Trials per track.' },
  },
} as const;

export interface QuestPlusState {
  level: number;
  trials: number;
  logPosterior: number[];
  finished: boolean;
}

export function gridValues(grid: GridSpec): number[] {
  const out: number[] = [];
  for (let i = 0; i < grid.count; i++) {
    const t = i / (grid.count - 1);
    out.push(grid.spacing === 'log' ? grid.min * Math.pow(grid.max / grid.min, t) : grid.min + t * (grid.max - grid.min));
  }
  return out;
}

interface Hypothesis {
  threshold: number;
  slope: number;
  lapse: number;
}

/** The parameter grid, threshold-major; precomputed P(correct) per hypothesis and level. */
class QuestPlusModel {
  readonly hypotheses: Hypothesis[] = [];
  readonly levels: number[];
  /** pCorrect[h * levels.length + l] */
  readonly pCorrect: Float64Array;

  constructor(readonly params: QuestPlusParams) {
    this.levels = gridValues(params.levels);
    for (const threshold of gridValues(params.thresholds))
      for (const slope of params.slopes) for (const lapse of params.lapses) this.hypotheses.push({ threshold, slope, lapse });
    this.pCorrect = new Float64Array(this.hypotheses.length * this.levels.length);
    this.hypotheses.forEach((h, i) => {
      this.levels.forEach((level, l) => {
        this.pCorrect[i * this.levels.length + l] = probabilityCorrect(
          { shape: params.shape, threshold: h.threshold, slope: h.slope, guess: params.guess, lapse: h.lapse },
          level,
        );
      });
    });
  }

  posterior(logPosterior: number[]): Float64Array {
    const max = Math.max(...logPosterior);
    const p = Float64Array.from(logPosterior, (v) => Math.exp(v - max));
    const sum = p.reduce((a, b) => a + b, 0);
    for (let i = 0; i < p.length; i++) p[i] /= sum;
    return p;
  }

  /** Level index minimising the expected posterior entropy. */
  bestLevel(logPosterior: number[]): number {
    const prior = this.posterior(logPosterior);
    const L = this.levels.length;
    let best = 0;
    let bestEntropy = Number.POSITIVE_INFINITY;
    for (let l = 0; l < L; l++) {
      let expected = 0;
      for (const outcome of [true, false]) {
        let total = 0;
        let plogp = 0;
        for (let h = 0; h < prior.length; h++) {
          const pc = this.pCorrect[h * L + l];
          const joint = prior[h] * (outcome ? pc : 1 - pc);
          total += joint;
          if (joint > 0) plogp += joint * Math.log(joint);
        }
        // H(posterior | outcome) · P(outcome) = −Σ j log j + total·log total.
        if (total > 0) expected += -plogp + total * Math.log(total);
      }
      if (expected < bestEntropy - 1e-12) {
        bestEntropy = expected;
        best = l;
      }
    }
    return best;
  }
}

const models = new WeakMap<QuestPlusParams, QuestPlusModel>();
function modelFor(params: QuestPlusParams): QuestPlusModel {
  let model = models.get(params);
  if (model === undefined) {
    model = new QuestPlusModel(params);
    models.set(params, model);
  }
  return model;
}

export function withQuestPlusDefaults(params: Partial<QuestPlusParams> & Omit<QuestPlusParams, 'shape' | 'guess' | 'lapses'>): QuestPlusParams {
  return { shape: 'weibull', guess: 0.5, lapses: [0.02], ...params };
}

export function questPlusStart(params: QuestPlusParams): QuestPlusState {
  const model = modelFor(params);
  const logPosterior = new Array<number>(model.hypotheses.length).fill(0);
  return { level: model.levels[model.bestLevel(logPosterior)], trials: 0, logPosterior, finished: false };
}

export function questPlusStep(params: QuestPlusParams, state: QuestPlusState, correct: boolean): QuestPlusState {
  if (state.finished) return state;
  const model = modelFor(params);
  const L = model.levels.length;
  let l = model.levels.indexOf(state.level);
  if (l < 0) l = nearestIndex(model.levels, state.level);
  const logPosterior = state.logPosterior.map((v, h) => {
    const pc = model.pCorrect[h * L + l];
    return v + Math.log(Math.max(correct ? pc : 1 - pc, 1e-300));
  });
  const trials = state.trials + 1;
  return { level: model.levels[model.bestLevel(logPosterior)], trials, logPosterior, finished: trials >= params.stopTrials };
}

/** Posterior mean of the threshold parameter. */
export function questPlusThreshold(params: QuestPlusParams, state: QuestPlusState): number {
  const model = modelFor(params);
  const p = model.posterior(state.logPosterior);
  let mean = 0;
  model.hypotheses.forEach((h, i) => (mean += p[i] * h.threshold));
  return mean;
}

/**
 * Posterior mean of the level at P(correct) = p: the quantity a staircase estimates, so the
 * two procedures can be compared on it (α alone is that level only at one p per slope).
 */
export function questPlusLevelAt(params: QuestPlusParams, state: QuestPlusState, p: number): number {
  const model = modelFor(params);
  const posterior = model.posterior(state.logPosterior);
  let mean = 0;
  let mass = 0;
  model.hypotheses.forEach((h, i) => {
    const level = levelAt({ shape: params.shape, threshold: h.threshold, slope: h.slope, guess: params.guess, lapse: h.lapse }, p);
    // p above 1 − λ of a hypothesis: no level reaches it; leave that hypothesis out.
    if (Number.isFinite(level)) {
      mean += posterior[i] * level;
      mass += posterior[i];
    }
  });
  return mean / mass;
}

function nearestIndex(values: number[], x: number): number {
  let best = 0;
  for (let i = 1; i < values.length; i++) if (Math.abs(values[i] - x) < Math.abs(values[best] - x)) best = i;
  return best;
}

/**
 * Transformed up-down staircase (Levitt 1971; PsychoPy's StairHandler semantics): after
 * `nDown` correct answers in a row the task gets harder by one step, after `nUp` wrong answers
 * in a row it gets easier. The step size may shrink at each reversal (`stepSizes[k]` is used
 * after k reversals, the last one sticks), steps are linear or multiplicative, and the level is
 * clamped to [minVal, maxVal]. The state is plain JSON so it can be saved after every trial and
 * restored on reload; `staircaseStep` is pure.
 *
 * The nominal target of an n-down-1-up rule is P(correct) = 0.5^(1/n) (0.7071 for 2-down),
 * but with a fixed step and a short run the estimate does not converge there (García-Pérez
 * 1998): the simulator (simulator.ts) measures how far it lands for a given observer.
 */

export interface StaircaseParams {
  startVal: number;
  stepSizes: number[];
  stepType: 'lin' | 'log' | 'db';
  nUp: number;
  nDown: number;
  minVal: number;
  maxVal: number;
  /** 'down': a correct run lowers the level (the level is a distortion); 'up' for the opposite. */
  harder: 'down' | 'up';
  /** Stop after this many reversals (0 = no reversal criterion). */
  stopReversals: number;
  /** Stop after this many trials (0 = no trial criterion). */
  stopTrials: number;
  /** 'any': stop when either criterion is met; 'all': when every set criterion is met. */
  stopRule: 'any' | 'all';
  /** Hard cap on trials whatever the rule says, so a participant cannot be trapped. */
  maxTrials: number;
  /** Threshold = mean of the last N reversal levels (geometric mean for log/dB steps). */
  thresholdReversals: number;
}

export const STAIRCASE_DEFAULTS: StaircaseParams = {
  startVal: 1,
  stepSizes: [0.1],
  stepType: 'lin',
  nUp: 1,
  nDown: 2,
  minVal: Number.NEGATIVE_INFINITY,
  maxVal: Number.POSITIVE_INFINITY,
  harder: 'down',
  stopReversals: 8,
  stopTrials: 0,
  stopRule: 'any',
  maxTrials: 200,
  thresholdReversals: 6,
};

/** The parameter schema; the protocol schema embeds it for `"type": "staircase"`. */
export const STAIRCASE_PARAMS_SCHEMA = {
  type: 'object',
  additionalProperties: false,
  required: ['startVal', 'stepSizes'],
  properties: {
    startVal: { type: 'number', description: 'First level presented.' },
    stepSizes: {
      type: 'array',
      minItems: 1,
      items: { type: 'number', exclusiveMinimum: 0 },
      description: 'Step after 0, 1, 2… reversals; the last entry is used from then on.',
    },
    stepType: { enum: ['lin', 'log', 'db'], default: 'lin', description: 'lin: ±step; log: ×10^±step; db: ×10^(±step/20).' },
    nUp: { type: 'integer', minimum: 1, default: 1, description: 'Wrong answers in a row before the level gets easier.' },
    nDown: { type: 'integer', minimum: 1, default: 2, description: 'Correct answers in a row before the level gets harder.' },
    minVal: { type: 'number', description: 'Lowest level (clamped).' },
    maxVal: { type: 'number', description: 'Highest level (clamped).' },
    harder: { enum: ['down', 'up'], default: 'down', description: 'Which direction makes the task harder.' },
    stopReversals: { type: 'integer', minimum: 0, default: 8, description: 'Reversals before stopping (0: not a criterion).' },
    stopTrials: { type: 'integer', minimum: 0, default: 0, description: 'Trials before stopping (0: not a criterion).' },
    stopRule: { enum: ['any', 'all'], default: 'any', description: 'Stop when any / all set criteria are met.' },
    maxTrials: { type: 'integer', minimum: 1, default: 200, description: 'Hard cap on trials.' },
    thresholdReversals: { type: 'integer', minimum: 1, default: 6, description: 'Threshold = mean of the last N reversals.' },
  },
} as const;

export interface StaircaseState {
  level: number;
  trials: number;
  correctRun: number;
  wrongRun: number;
  /** Direction of the last step, in level terms; null before the first step. */
  lastStep: 'up' | 'down' | null;
  reversalLevels: number[];
  finished: boolean;
}

export function withStaircaseDefaults(params: Partial<StaircaseParams> & Pick<StaircaseParams, 'startVal' | 'stepSizes'>): StaircaseParams {
  return { ...STAIRCASE_DEFAULTS, ...params };
}

export function staircaseStart(params: StaircaseParams): StaircaseState {
  return {
    level: clamp(params.startVal, params),
    trials: 0,
    correctRun: 0,
    wrongRun: 0,
    lastStep: null,
    reversalLevels: [],
    finished: false,
  };
}

/** The state after answering the trial presented at `state.level`. */
export function staircaseStep(params: StaircaseParams, state: StaircaseState, correct: boolean): StaircaseState {
  if (state.finished) return state;
  let { correctRun, wrongRun } = state;
  if (correct) {
    correctRun += 1;
    wrongRun = 0;
  } else {
    wrongRun += 1;
    correctRun = 0;
  }
  let move: 'harder' | 'easier' | null = null;
  if (correctRun >= params.nDown) {
    move = 'harder';
    correctRun = 0;
  } else if (wrongRun >= params.nUp) {
    move = 'easier';
    wrongRun = 0;
  }

  let { level, lastStep } = state;
  const reversalLevels = state.reversalLevels.slice();
  if (move !== null) {
    const direction: 'up' | 'down' = (move === 'harder') === (params.harder === 'down') ? 'down' : 'up';
    // A reversal is a step against the previous one; its level is the one just presented.
    if (lastStep !== null && direction !== lastStep) reversalLevels.push(state.level);
    const step = params.stepSizes[Math.min(reversalLevels.length, params.stepSizes.length - 1)];
    level = clamp(applyStep(state.level, step, direction, params.stepType), params);
    lastStep = direction;
  }
  const next: StaircaseState = { level, trials: state.trials + 1, correctRun, wrongRun, lastStep, reversalLevels, finished: false };
  next.finished = staircaseShouldStop(params, next);
  return next;
}

export function staircaseShouldStop(params: StaircaseParams, state: StaircaseState): boolean {
  if (state.trials >= params.maxTrials) return true;
  const criteria: boolean[] = [];
  if (params.stopReversals > 0) criteria.push(state.reversalLevels.length >= params.stopReversals);
  if (params.stopTrials > 0) criteria.push(state.trials >= params.stopTrials);
  if (criteria.length === 0) return false;
  return params.stopRule === 'all' ? criteria.every(Boolean) : criteria.some(Boolean);
}

/** Mean of the last N reversal levels (geometric for multiplicative steps); null if none yet. */
export function staircaseThreshold(params: StaircaseParams, state: StaircaseState): number | null {
  const last = state.reversalLevels.slice(-params.thresholdReversals);
  if (last.length === 0) return null;
  if (params.stepType === 'lin') return last.reduce((a, b) => a + b, 0) / last.length;
  return Math.exp(last.reduce((a, b) => a + Math.log(b), 0) / last.length);
}

/**
 * Nominal convergence point (Levitt 1971): P(correct) where a "harder" run is as likely as an
 * "easier" one — 0.5^(1/nDown) for 1-up rules, 1 − 0.5^(1/nUp) for 1-down rules. Other
 * combinations have no closed form worth trusting; they return NaN (use the simulator).
 */
export function nominalTarget(params: Pick<StaircaseParams, 'nUp' | 'nDown'>): number {
  if (params.nUp === 1) return Math.pow(0.5, 1 / params.nDown);
  if (params.nDown === 1) return 1 - Math.pow(0.5, 1 / params.nUp);
  return Number.NaN;
}

function applyStep(level: number, step: number, direction: 'up' | 'down', stepType: StaircaseParams['stepType']): number {
  const sign = direction === 'up' ? 1 : -1;
  if (stepType === 'lin') return level + sign * step;
  const factor = stepType === 'log' ? Math.pow(10, sign * step) : Math.pow(10, (sign * step) / 20);
  return level * factor;
}

function clamp(level: number, params: StaircaseParams): number {
  // Rounding keeps 0.024 − 6×0.002 from printing as 0.011999999.
  const rounded = Math.round(level * 1e9) / 1e9;
  return Math.min(params.maxVal, Math.max(params.minVal, rounded));
}

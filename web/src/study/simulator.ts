/**
 * Runs an adaptive procedure against simulated observers whose psychometric function is known
 * and reports where its estimate lands against the same quantity of the observer (a staircase:
 * the level at its nominal target; QUEST+: the threshold parameter α of its own shape), spread
 * and percentiles, and how the spread shrinks with the number of trials. The same code predicts
 * the spread the end-to-end test checks the browser's estimate against, and simulates whole
 * participants' records for testing the analysis.
 */
import { mean, quantile, sampleSd } from '../analysis/statistics.ts';
import { adaptiveProcedure, type AdaptiveProcedure, type AdaptiveState } from './adaptive-procedure.ts';
import { hashAssignment, type Assignment } from './conditions.ts';
import { protocolForCondition, type Protocol } from './protocol.ts';
import { levelAt, probabilityCorrect, type PsychometricFunction, type PsychometricShape } from './psychometric.ts';
import { questPlusLevelAt, type QuestPlusParams, type QuestPlusState } from './quest-plus.ts';
import { gaussian, rngFor } from './random.ts';
import { RESULT_COLUMNS } from './record-schema.ts';
import { nominalTarget, staircaseThreshold, type StaircaseParams, type StaircaseState } from './staircase.ts';
import type { TrialRecord } from './study-records.ts';
import { kindOf, trialKind, type TrialKindName } from './trial-kinds/index.ts';
import { scaleValues } from './trial-kinds/scale.ts';
import { procedureParams, type ResponseColumns } from './trial-kinds/trial-kind.ts';
import { advancePlan, initialPlanState, nextTestTrial, nextTrainingTrial, specColumns, trackColumns, type TrialSpec } from './trial-plan.ts';

/** Re-exported for the callers that read the simulator's percentiles with it. */
export { quantile };

/** What an estimate estimates: the level at a P(correct), or the threshold parameter α of a shape. */
export type Estimand = { kind: 'level'; probability: number } | { kind: 'alpha'; shape: PsychometricShape };

/** What the procedure's own `threshold` reports. */
export function estimandOf(type: string, params: unknown): Estimand {
  if (type === 'staircase') return { kind: 'level', probability: nominalTarget(params as StaircaseParams) };
  if (type === 'quest-plus') return { kind: 'alpha', shape: (params as QuestPlusParams).shape };
  throw new Error(`procedure.type: "${type}" is not an adaptive procedure`);
}

export function describeEstimand(e: Estimand): string {
  return e.kind === 'level' ? `level at ${(100 * e.probability).toFixed(1)} % correct` : `${e.shape} threshold α`;
}

/** The observer's value of the estimand: what an unbiased procedure would report. */
export function trueValue(observer: PsychometricFunction, e: Estimand): number {
  if (e.kind === 'level') return levelAt(observer, e.probability);
  // α of one family is no quantity of an observer of another; compare such a pair at a level.
  if (e.shape !== observer.shape) throw new Error(`a ${e.shape} α is not a parameter of a ${observer.shape} observer; compare at a level`);
  return observer.threshold;
}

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
  estimand: string;
  /** The observer's value of what the procedure estimates. */
  truth: number;
  bias: number;
  /** Bias relative to the truth, as a fraction. */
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

export function simulate(procedure: AdaptiveProcedure, observer: PsychometricFunction, options: { runs: number; seed: string; estimand: Estimand }): SimulationSummary {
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
  const m = mean(estimates);
  const truth = trueValue(observer, options.estimand);
  return {
    runs: options.runs,
    missing,
    mean: m,
    sd: sampleSd(estimates),
    p025: quantile(estimates, 0.025),
    p50: quantile(estimates, 0.5),
    p975: quantile(estimates, 0.975),
    meanTrials: trials / options.runs,
    estimand: describeEstimand(options.estimand),
    truth,
    bias: m - truth,
    relativeBias: (m - truth) / truth,
    convergedProbability: probabilityCorrect(observer, m),
  };
}

export interface PrecisionRow {
  trials: number;
  /** Runs without an estimate yet (a staircase before its first reversal). */
  missing: number;
  mean: number;
  /** Relative to the truth, as fractions. */
  relativeBias: number;
  relativeSd: number;
  relativeRmse: number;
}

/**
 * The spread of a procedure's estimate of the level at `probability` after each number of
 * `trials` on one observer, its own stop rule set aside (a staircase: the mean of its last
 * reversals so far; QUEST+: the posterior mean of that level). Every procedure is judged on the
 * same quantity, so rows of different procedures compare trials-to-precision like with like.
 */
export function precisionByTrials(
  type: string,
  params: unknown,
  observer: PsychometricFunction,
  options: { runs: number; seed: string; trials: readonly number[]; probability: number },
): PrecisionRow[] {
  const longest = Math.max(...options.trials);
  const { procedure, estimate } = openEnded(type, params, longest, options.probability);
  const truth = levelAt(observer, options.probability);
  const at = options.trials.map(() => [] as number[]);
  const missing = options.trials.map(() => 0);
  for (let r = 0; r < options.runs; r++) {
    const random = rngFor(options.seed, 'precision', r);
    let state = procedure.start();
    for (let t = 1; t <= longest; t++) {
      state = procedure.step(state, random() < probabilityCorrect(observer, state.level));
      const k = options.trials.indexOf(t);
      if (k < 0) continue;
      const value = estimate(state);
      if (value === null) missing[k]++;
      else at[k].push(value);
    }
  }
  return options.trials.map((trials, k) => {
    const m = mean(at[k]);
    const rmse = Math.sqrt(mean(at[k].map((v) => (v - truth) ** 2)));
    return { trials, missing: missing[k], mean: m, relativeBias: (m - truth) / truth, relativeSd: sampleSd(at[k]) / truth, relativeRmse: rmse / truth };
  });
}

/** The procedure without its stop rule, run to `trials`, and its estimate of the level at `probability`. */
function openEnded(type: string, params: unknown, trials: number, probability: number): { procedure: AdaptiveProcedure; estimate: (state: AdaptiveState) => number | null } {
  if (type === 'staircase') {
    const p = { ...(params as StaircaseParams), stopReversals: 0, stopTrials: trials, maxTrials: trials };
    const target = nominalTarget(p);
    // A staircase estimates its own target; at another probability it has no estimate to compare.
    if (!(Math.abs(target - probability) < 1e-3)) throw new Error(`this staircase converges on ${target.toFixed(4)} correct, not ${probability}`);
    return { procedure: adaptiveProcedure(type, p), estimate: (state) => staircaseThreshold(p, state as StaircaseState) };
  }
  if (type === 'quest-plus') {
    const p = { ...(params as QuestPlusParams), stopTrials: trials };
    return { procedure: adaptiveProcedure(type, p), estimate: (state) => questPlusLevelAt(p, state as QuestPlusState, probability) };
  }
  throw new Error(`procedure.type: "${type}" is not an adaptive procedure`);
}

/**
 * A simulated participant of a whole protocol, for testing the analysis on data whose
 * truth is known: how they answer, and what their machine and attention record.
 */
export interface SimulatedParticipant {
  id: string;
  /** 2AFC answers follow this function; `null`: presses at random whatever the level. */
  observer?: PsychometricFunction | null;
  /** DSCQS: the reference − test difference the rater means for a trial (before rounding to the scale); `null`: rates both at random. */
  dscqsDifference?: ((trial: TrialSpec) => number) | null;
  /** Spread of a rater's scores around what they mean (scale units). */
  ratingNoise?: number;
  /** What requestAnimationFrame measured on every trial; default 60. */
  refreshHz?: number;
  /** Fullscreen exits, all on the first test trial; `null`: the column was not recorded. Default 0. */
  fullscreenExits?: number | null;
  /** Stops after this many test trials (a drop-out); default: the whole protocol. */
  testTrials?: number;
  /** A protocol with conditions or parts: the group or order (`a>b`) and who decided it; default the hash stand-in's. */
  assignment?: Assignment;
  /** Per part or condition group: the observer there, in place of `observer` (an effect of the part). */
  observerIn?: Record<string, PsychometricFunction | null>;
}

/**
 * The records the study app would store for this participant, answering through the real trial
 * plan: with conditions, their group's protocol; with parts, every part of their order in turn
 * (the session's numbering and columns, study-session.ts).
 */
export function simulateStudyRecords(protocol: Protocol, protocolHash: string, who: SimulatedParticipant): TrialRecord[] {
  const assignment = protocol.conditions === undefined && protocol.parts === undefined ? null : (who.assignment ?? hashAssignment(protocol, who.id));
  const runs = assignment === null
    ? [{ protocol, part: undefined, partIndex: null }]
    : protocol.parts === undefined
      ? [{ protocol: protocolForCondition(protocol, assignment.condition), part: undefined, partIndex: null }]
      : assignment.condition.split('>').map((part, i) => ({ protocol: protocolForCondition(protocol, assignment.condition, i), part, partIndex: i }));
  const sessionKey = `${protocol.id}/${who.id}`;
  const blank = Object.fromEntries(RESULT_COLUMNS.map((c) => [c, null])) as unknown as TrialRecord;
  const records: TrialRecord[] = [];
  const random = rngFor(protocol.seed, who.id, 'simulated answers');
  const start = Date.parse('2026-01-05T10:00:00Z');
  let testDone = 0;
  for (const run of runs) {
    const ctx = { protocol: run.protocol, participant: who.id, part: run.part };
    const kind = kindOf(run.protocol);
    const arm = run.part ?? assignment?.condition;
    const observed = { ...who, observer: arm !== undefined && who.observerIn !== undefined && arm in who.observerIn ? who.observerIn[arm] : who.observer };
    let plan = initialPlanState(run.protocol);
    for (;;) {
      const trial = nextTrainingTrial(ctx, plan) ?? (testDone < (who.testTrials ?? Infinity) ? nextTestTrial(ctx, plan) : null);
      if (trial === null) break;
      const answer = simulatedAnswer(run.protocol, kind, trial, observed, random);
      const before = plan.testDone;
      plan = advancePlan(ctx, plan, trial, answer.correct);
      testDone += plan.testDone - before;
      const firstTest = trial.block !== 'training' && trial.index === 0 && (run.partIndex ?? 0) === 0;
      const at = (ms: number) => new Date(start + records.length * 8000 + ms).toISOString();
      records.push({
        ...blank,
        trialId: `${sessionKey}/${trial.id}`,
        sessionKey,
        sequence: records.length,
        participant: who.id,
        protocolId: protocol.id,
        protocolHash,
        ...specColumns(ctx, trial),
        cr: trial.knob === 'cr' ? trial.knobValue : null,
        ...answer,
        rtMs: 1500,
        ...trackColumns(ctx, trial, plan),
        refreshHz: who.refreshHz ?? 60,
        frames: 300,
        droppedFrames: 0,
        presentationMs: 5000,
        presentedAt: at(0),
        respondedAt: at(6500),
        recruitment: '{}',
        sessionId: `simulated-${who.id}`,
        fullscreenExits: who.fullscreenExits === null ? null : firstTest ? (who.fullscreenExits ?? 0) : 0,
        assignedCondition: assignment?.condition ?? null,
        assignment: assignment?.method ?? null,
        part: run.part ?? null,
        partIndex: run.partIndex,
      });
    }
  }
  return records;
}

function simulatedAnswer(protocol: Protocol, kind: TrialKindName, trial: TrialSpec, who: SimulatedParticipant, random: () => number): ResponseColumns {
  if (kind === '2afc') {
    const right = who.observer == null ? random() < 0.5 : random() < probabilityCorrect(who.observer, trial.level);
    const other = trial.referenceSide === 'left' ? 'right' : 'left';
    return trialKind('2afc').score(trial, { choice: right ? (trial.referenceSide as 'left' | 'right') : other });
  }
  if (kind === 'dscqs') {
    const scale = procedureParams(protocol, 'dscqs').scale;
    const values = scaleValues(scale);
    const pick = () => values[Math.floor(random() * values.length)];
    const onScale = (x: number) => values.reduce((best, v) => (Math.abs(v - x) < Math.abs(best - x) ? v : best));
    let reference: number;
    let test: number;
    if (who.dscqsDifference == null) [reference, test] = [pick(), pick()];
    else {
      const noise = who.ratingNoise ?? 0.4;
      reference = onScale(scale.max - 0.3 + noise * gaussian(random));
      test = onScale(reference - who.dscqsDifference(trial) + noise * gaussian(random));
    }
    const [a, b] = trial.referenceSide === 'A' ? [reference, test] : [test, reference];
    return trialKind('dscqs').score(trial, { a, b });
  }
  throw new Error(`${protocol.id}: simulated participants answer 2AFC and DSCQS trials, not ${kind}`);
}

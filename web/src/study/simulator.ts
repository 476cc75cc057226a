/**
 * Runs an adaptive procedure against simulated observers whose psychometric function is known
 * and reports where its estimate lands: mean, bias (against the function's value at the rule's
 * nominal target and against its threshold parameter), spread and percentiles. The same code
 * predicts the spread the end-to-end test checks the browser's estimate against.
 */
import { quantile } from '../analysis/statistics.ts';
import type { AdaptiveProcedure } from './adaptive-procedure.ts';
import type { Protocol } from './protocol.ts';
import { levelAt, probabilityCorrect, type PsychometricFunction } from './psychometric.ts';
import { gaussian, rngFor } from './random.ts';
import { RESULT_COLUMNS } from './record-schema.ts';
import type { TrialRecord } from './study-records.ts';
import { kindOf, trialKind, type TrialKindName } from './trial-kinds/index.ts';
import { scaleValues } from './trial-kinds/scale.ts';
import { procedureParams, type ResponseColumns } from './trial-kinds/trial-kind.ts';
import { advancePlan, initialPlanState, nextTestTrial, nextTrainingTrial, thresholdEstimates, type TrialSpec } from './trial-plan.ts';

/** Re-exported for the callers that read the simulator's percentiles with it. */
export { quantile };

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
}

/** The records the study app would store for this participant, answering through the real trial plan. */
export function simulateStudyRecords(protocol: Protocol, protocolHash: string, who: SimulatedParticipant): TrialRecord[] {
  const ctx = { protocol, participant: who.id };
  const kind = kindOf(protocol);
  const random = rngFor(protocol.seed, who.id, 'simulated answers');
  const sessionKey = `${protocol.id}/${who.id}`;
  const blank = Object.fromEntries(RESULT_COLUMNS.map((c) => [c, null])) as unknown as TrialRecord;
  const records: TrialRecord[] = [];
  let plan = initialPlanState(protocol);
  const start = Date.parse('2026-01-05T10:00:00Z');
  for (;;) {
    const trial = nextTrainingTrial(ctx, plan) ?? (plan.testDone < (who.testTrials ?? Infinity) ? nextTestTrial(ctx, plan) : null);
    if (trial === null) break;
    const answer = simulatedAnswer(protocol, kind, trial, who, random);
    plan = advancePlan(ctx, plan, trial, answer.correct);
    const trackState = trial.track !== null ? plan.tracks[trial.track] : undefined;
    const firstTest = trial.block !== 'training' && trial.index === 0;
    const at = (ms: number) => new Date(start + records.length * 8000 + ms).toISOString();
    records.push({
      ...blank,
      trialId: `${sessionKey}/${trial.id}`,
      sessionKey,
      sequence: records.length,
      participant: who.id,
      protocolId: protocol.id,
      protocolHash,
      trial: trial.id,
      block: trial.block,
      index: trial.index,
      procedure: trial.procedure,
      track: trial.track,
      caseId: trial.caseId,
      condition: trial.condition,
      method: trial.method,
      run: trial.run,
      clip: trial.clip,
      clipFile: protocol.stimuli.clips.find((c) => c.id === trial.clip)?.file ?? '',
      codec: trial.codec,
      knob: trial.knob,
      knobValue: trial.knobValue,
      level: trial.level,
      params: JSON.stringify(trial.params),
      cr: trial.knob === 'cr' ? trial.knobValue : null,
      referenceSide: trial.referenceSide,
      ...answer,
      rtMs: 1500,
      levelAfter: trackState?.level ?? null,
      reversals: trackState !== undefined && 'reversalLevels' in trackState ? trackState.reversalLevels.length : null,
      thresholdAfter: trial.track !== null ? (thresholdEstimates(ctx, plan)[trial.track] ?? null) : null,
      refreshHz: who.refreshHz ?? 60,
      frames: 300,
      droppedFrames: 0,
      presentationMs: 5000,
      presentedAt: at(0),
      respondedAt: at(6500),
      recruitment: '{}',
      sessionId: `simulated-${who.id}`,
      fullscreenExits: who.fullscreenExits === null ? null : firstTest ? (who.fullscreenExits ?? 0) : 0,
    });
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

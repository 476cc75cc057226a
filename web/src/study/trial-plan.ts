/**
 * Which trial comes next, as a pure function of the protocol, the participant and the saved
 * session state. Nothing random is stored: the reference side, the track order and the case
 * order are all drawn from seeded generators keyed by (protocol seed, participant, trial id),
 * so a reloaded session recreates exactly the trial it was showing.
 */
import { adaptiveProcedure, type AdaptiveState } from './adaptive-procedure.ts';
import type { CodecParamValues, Protocol, RatingCase } from './protocol.ts';
import { ADAPTIVE_TYPES } from './protocol-schema.ts';
import { rngFor, shuffled } from './random.ts';
import type { TrialRecord } from './study-records.ts';
import { kindOf, trialKind, type TrialKindName } from './trial-kinds/index.ts';

export type TrialBlock = 'training' | 'test' | 'catch';

export interface TrialSpec {
  /** Stable within a session: `training-0`, `test-17` (`limbs/test-17` in part `limbs`); the idempotency key of its record. */
  id: string;
  /** Position among the trials of its block (0-based). */
  index: number;
  block: TrialBlock;
  kind: TrialKindName;
  procedure: string;
  track: string | null;
  caseId: string | null;
  condition: string | null;
  method: string | null;
  run: string | null;
  question: string;
  clip: string;
  level: number;
  codec: string;
  knob: string;
  knobValue: number;
  params: CodecParamValues;
  /** One of the kind's `referenceSides` (2AFC: `left`/`right`, where the original is; DSCQS: `A`/`B`). */
  referenceSide: string | null;
  crowd: { knobValue: number; distanceM: number; offsetM: number }[];
}

export interface PlanState {
  trainingDone: number;
  testDone: number;
  /** Adaptive procedures: one state per track. */
  tracks: Record<string, AdaptiveState>;
  /** Index of the track of the last adaptive trial (for alternation). */
  lastTrack: number;
}

export interface PlanContext {
  protocol: Protocol;
  participant: string;
  /** The part being run, in a protocol with parts: it prefixes the trial ids, which stay unique per session. */
  part?: string;
}

export function isAdaptive(protocol: Protocol): boolean {
  return ADAPTIVE_TYPES.includes(protocol.procedure.type);
}

export function initialPlanState(protocol: Protocol): PlanState {
  const tracks: Record<string, AdaptiveState> = {};
  if (isAdaptive(protocol)) {
    const procedure = adaptiveProcedure(protocol.procedure.type, protocol.procedure.params);
    for (const track of protocol.procedure.tracks ?? []) tracks[track.id] = procedure.start();
  }
  return { trainingDone: 0, testDone: 0, tracks, lastTrack: -1 };
}

export function knobValueOf(protocol: Protocol, level: number): number {
  const map = protocol.stimuli.knobFromLevel;
  return map === undefined ? level : Math.round((map.offset + map.scale * level) * 1e9) / 1e9;
}

function referenceSide(ctx: PlanContext, kind: TrialKindName, id: string): TrialSpec['referenceSide'] {
  const sides = trialKind(kind).referenceSides;
  if (sides === null) return null;
  return sides[rngFor(ctx.protocol.seed, ctx.participant, 'reference', id)() < 0.5 ? 0 : 1];
}

function makeTrial(
  ctx: PlanContext,
  fields: { block: TrialBlock; index: number; clip: string; level: number; track?: string; ratingCase?: RatingCase; run?: { id: string; question: string } },
): TrialSpec {
  const { protocol } = ctx;
  const kind = kindOf(protocol);
  const base = `${fields.block === 'training' ? 'training' : 'test'}-${fields.index}`;
  const id = ctx.part === undefined ? base : `${ctx.part}/${base}`;
  const c = fields.ratingCase;
  return {
    id,
    index: fields.index,
    block: fields.block,
    kind,
    procedure: protocol.procedure.type,
    track: fields.track ?? null,
    caseId: c?.id ?? null,
    condition: c ? (c.condition ?? c.id) : null,
    method: c?.method ?? null,
    run: fields.run?.id ?? null,
    question: fields.run?.question ?? protocol.presentation.question,
    clip: fields.clip,
    level: fields.level,
    codec: protocol.stimuli.codec,
    knob: protocol.stimuli.knob,
    knobValue: knobValueOf(protocol, fields.level),
    params: { ...protocol.stimuli.params, ...c?.params },
    referenceSide: referenceSide(ctx, kind, id),
    crowd: (c?.crowd ?? []).map((m) => ({ knobValue: knobValueOf(protocol, m.level), distanceM: m.distanceM, offsetM: m.offsetM ?? 0 })),
  };
}

/** Rating procedures: every case (plus the repeats), shuffled per participant, once per run. */
export function caseSequence(ctx: PlanContext): { ratingCase: RatingCase; run?: { id: string; question: string } }[] {
  const { procedure } = ctx.protocol;
  const cases = procedure.cases ?? [];
  const byId = new Map(cases.map((c) => [c.id, c]));
  const one = [...cases, ...(procedure.repeat ?? []).map((id) => byId.get(id)!)];
  const runs = procedure.runs ?? [undefined];
  return runs.flatMap((run, r) => {
    const order = procedure.order === 'fixed' ? one : shuffled(one, rngFor(ctx.protocol.seed, ctx.participant, 'cases', r));
    return order.map((ratingCase) => ({ ratingCase, run }));
  });
}

/** The adaptive track that runs next, or -1 when all are finished. */
function nextTrackIndex(ctx: PlanContext, state: PlanState): number {
  const tracks = ctx.protocol.procedure.tracks ?? [];
  const open = tracks.map((t, i) => (state.tracks[t.id].finished ? -1 : i)).filter((i) => i >= 0);
  if (open.length === 0) return -1;
  if (ctx.protocol.procedure.interleave === 'random') {
    return open[Math.floor(rngFor(ctx.protocol.seed, ctx.participant, 'track', state.testDone)() * open.length)];
  }
  return open.find((i) => i > state.lastTrack) ?? open[0];
}

/** A catch trial after every N adaptive trials: test trial numbers N+1, 2(N+1), … */
function isCatchSlot(ctx: PlanContext, testIndex: number): boolean {
  const every = ctx.protocol.catchTrials?.everyTrials;
  return every !== undefined && (testIndex + 1) % (every + 1) === 0;
}

export function nextTrainingTrial(ctx: PlanContext, state: PlanState): TrialSpec | null {
  const training = ctx.protocol.training?.trials ?? [];
  const t = training[state.trainingDone];
  if (t === undefined) return null;
  // Training of a case procedure gets a case of its own, for its condition label only.
  return makeTrial(ctx, {
    block: 'training',
    index: state.trainingDone,
    clip: t.clip,
    level: t.level,
    ratingCase: isAdaptive(ctx.protocol) ? undefined : { id: `training-${state.trainingDone}`, clip: t.clip, level: t.level, condition: t.label },
  });
}

export function nextTestTrial(ctx: PlanContext, state: PlanState): TrialSpec | null {
  const { protocol } = ctx;
  const index = state.testDone;
  if (isAdaptive(protocol)) {
    const k = nextTrackIndex(ctx, state);
    if (k < 0) return null;
    const track = protocol.procedure.tracks![k];
    if (isCatchSlot(ctx, index)) {
      return makeTrial(ctx, { block: 'catch', index, clip: track.clip, level: protocol.catchTrials!.level });
    }
    return makeTrial(ctx, { block: 'test', index, clip: track.clip, level: state.tracks[track.id].level, track: track.id });
  }
  const item = caseSequence(ctx)[index];
  if (item === undefined) return null;
  return makeTrial(ctx, { block: 'test', index, clip: item.ratingCase.clip, level: item.ratingCase.level, ratingCase: item.ratingCase, run: item.run });
}

/** The plan state after a test or training trial; adaptive tracks step on test trials only. */
export function advancePlan(ctx: PlanContext, state: PlanState, trial: TrialSpec, correct: boolean | null): PlanState {
  if (trial.block === 'training') return { ...state, trainingDone: state.trainingDone + 1 };
  const next: PlanState = { ...state, testDone: state.testDone + 1, tracks: { ...state.tracks } };
  if (trial.block === 'test' && trial.track !== null && correct !== null) {
    const procedure = adaptiveProcedure(ctx.protocol.procedure.type, ctx.protocol.procedure.params);
    next.tracks[trial.track] = procedure.step(state.tracks[trial.track], correct);
    next.lastTrack = (ctx.protocol.procedure.tracks ?? []).findIndex((t) => t.id === trial.track);
  }
  return next;
}

/** Current estimate per track (null before a staircase's first reversal). */
export function thresholdEstimates(ctx: PlanContext, state: PlanState): Record<string, number | null> {
  if (!isAdaptive(ctx.protocol)) return {};
  const procedure = adaptiveProcedure(ctx.protocol.procedure.type, ctx.protocol.procedure.params);
  return Object.fromEntries(Object.entries(state.tracks).map(([id, s]) => [id, procedure.threshold(s)]));
}

/** Total test trials if known in advance (rating procedures), for the progress bar. */
export function plannedTestTrials(ctx: PlanContext): number | null {
  return isAdaptive(ctx.protocol) ? null : caseSequence(ctx).length;
}

/** The record columns a trial's spec decides; the session and the simulator both write them. */
export function specColumns(ctx: PlanContext, trial: TrialSpec): Pick<TrialRecord,
  'trial' | 'block' | 'index' | 'procedure' | 'track' | 'caseId' | 'condition' | 'method' | 'run' | 'clip' | 'clipFile' | 'codec' | 'knob' | 'knobValue' | 'level' | 'params' | 'referenceSide'> {
  return {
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
    clipFile: ctx.protocol.stimuli.clips.find((c) => c.id === trial.clip)?.file ?? '',
    codec: trial.codec,
    knob: trial.knob,
    knobValue: trial.knobValue,
    level: trial.level,
    params: JSON.stringify(trial.params),
    referenceSide: trial.referenceSide,
  };
}

/** The adaptive track's columns after the trial (`plan`: the state its answer led to). */
export function trackColumns(ctx: PlanContext, trial: TrialSpec, plan: PlanState): Pick<TrialRecord, 'levelAfter' | 'reversals' | 'thresholdAfter'> {
  const state = trial.track !== null ? plan.tracks[trial.track] : undefined;
  return {
    levelAfter: state?.level ?? null,
    reversals: state !== undefined && 'reversalLevels' in state ? state.reversalLevels.length : null,
    thresholdAfter: trial.track !== null ? (thresholdEstimates(ctx, plan)[trial.track] ?? null) : null,
  };
}

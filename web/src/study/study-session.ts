/**
 * The participant flow as a state machine: consent → instructions → training → trials (with
 * breaks) → debrief → completion. Every transition is saved before it takes effect on screen;
 * an answer is stored together with the next state in one transaction before the next trial
 * is shown, so a reload resumes exactly where the participant was and nothing is recorded
 * twice (trial ids are stable, see trial-plan.ts).
 */
import { assignmentGroups, hashAssignment, randomAssignment, type Assignment } from './conditions.ts';
import { protocolForCondition, type Protocol } from './protocol.ts';
import type { EnvironmentReport, PreflightVerdict } from './environment.ts';
import type { FrameTiming, Phase, SessionRecord, TrialAttention, TrialDisplay, TrialRecord } from './study-records.ts';
import type { OutboxEntry, StudyStore } from './study-store.ts';
import { eventRecordId, type SessionEventName } from './upload-wire.ts';
import {
  advancePlan,
  initialPlanState,
  nextTestTrial,
  nextTrainingTrial,
  specColumns,
  thresholdEstimates,
  trackColumns,
  type PlanContext,
  type PlanState,
  type TrialSpec,
} from './trial-plan.ts';
import { scoreAnswer, trialKind, type TrialResponse } from './trial-kinds/index.ts';
import type { ResponseColumns } from './trial-kinds/trial-kind.ts';

export interface SessionStart {
  protocol: Protocol;
  protocolHash: string;
  participant: string;
  recruitment: Record<string, string>;
  /** Queue every trial and milestone for a results receiver (upload-sender.ts sends them). */
  uploads: boolean;
  /** Wall clock in ms; injectable so tests can run past a time cap. */
  now?: () => number;
  /**
   * Puts a new session in one of the protocol's condition groups when consent is given
   * (the receiver's balancing, say); without it the protocol's rule runs here (conditions.ts).
   */
  assign?: (session: SessionRecord) => Promise<Assignment>;
}

export interface AnswerDetails {
  response: TrialResponse;
  rtMs: number;
  timing: FrameTiming;
  presentedAt: string;
  /** Compression ratio the stimulus reached (from the codec's report), if known. */
  cr: number | null;
  /** SHA-256 of the primitive database the stimulus was encoded with, if the codec needs one. */
  databaseSha256: string | null;
  display: TrialDisplay;
  attention: TrialAttention;
}

export function sessionKeyOf(protocolId: string, participant: string): string {
  return `${protocolId}/${participant}`;
}

export class StudySession {
  private constructor(
    private readonly store: StudyStore,
    /** The protocol as written; `ctx.protocol` is it as this session runs it (its condition's, its part's). */
    private readonly baseProtocol: Protocol,
    private ctx: PlanContext,
    private state: SessionRecord,
    private readonly now: () => number,
    private readonly uploads: boolean,
    private readonly assign: ((session: SessionRecord) => Promise<Assignment>) | undefined,
  ) {}

  /** Resumes the session of this protocol and participant, or starts one. */
  static async open(store: StudyStore, start: SessionStart): Promise<StudySession> {
    const key = sessionKeyOf(start.protocol.id, start.participant);
    const ctx = { protocol: start.protocol, participant: start.participant };
    const now = start.now ?? Date.now;
    const saved = await store.session(key);
    if (saved !== undefined) return new StudySession(store, start.protocol, contextOf(start.protocol, saved), saved, now, start.uploads, start.assign);
    const createdAt = new Date(now()).toISOString();
    const fresh: SessionRecord = {
      sessionKey: key,
      sessionId: crypto.randomUUID(),
      writeKey: randomHex(32),
      protocolId: start.protocol.id,
      protocolHash: start.protocolHash,
      participant: start.participant,
      recruitment: start.recruitment,
      createdAt,
      updatedAt: createdAt,
      phase: 'consent',
      instructionPage: 0,
      plan: initialPlanState(start.protocol),
      answered: 0,
      testStartedMs: null,
    };
    const session = new StudySession(store, start.protocol, ctx, fresh, now, start.uploads, start.assign);
    await store.saveSession(fresh, session.queued(event('started', fresh, createdAt)));
    return session;
  }

  get record(): Readonly<SessionRecord> {
    return this.state;
  }

  /** The protocol as this session runs it now (its condition's, its current part's). */
  get protocol(): Protocol {
    return this.ctx.protocol;
  }

  /** The protocol as written, with its conditions or parts. */
  get base(): Protocol {
    return this.baseProtocol;
  }

  get phase(): Phase {
    return this.state.phase;
  }

  /** The trial on screen in the training and trials phases, else null. */
  currentTrial(): TrialSpec | null {
    return this.trialFor(this.state.phase, this.state.plan);
  }

  thresholds(): Record<string, number | null> {
    return thresholdEstimates(this.ctx, this.state.plan);
  }

  /** The trials that may follow the current one (one per possible answer), to prepare early. */
  upcomingTrials(): TrialSpec[] {
    const trial = this.currentTrial();
    if (trial === null) return [];
    const out = new Map<string, TrialSpec>();
    for (const correct of trialKind(trial.kind).outcomes) {
      const plan = advancePlan(this.ctx, this.state.plan, trial, correct);
      const next = this.trialFor(this.phaseAfterTrial(trial, plan), plan);
      if (next !== null) out.set(`${next.id}:${next.clip}:${next.knobValue}`, next);
    }
    return [...out.values()];
  }

  /**
   * The machine as the pre-flight found it, stored and queued for the receiver once per
   * session (the first time it passes); later page loads of the session keep the first.
   */
  async recordEnvironment(report: EnvironmentReport, verdict: PreflightVerdict): Promise<void> {
    if (this.state.environment !== undefined) return;
    const next = { ...this.state, environment: report, updatedAt: new Date(this.now()).toISOString() };
    await this.store.saveSession(next, this.queued(event('environment', next, next.updatedAt, { ...report, warnings: verdict.warnings })));
    this.state = next;
  }

  /** The screen's CSS px per cm from the calibration, kept for the session (a reload does not ask again). */
  async recordCalibration(pxPerCm: number): Promise<void> {
    const next = { ...this.state, pxPerCm, updatedAt: new Date(this.now()).toISOString() };
    await this.store.saveSession(next);
    this.state = next;
  }

  /** A refused pre-flight, queued for the receiver (each refusal is its own record). */
  async recordRefusal(reasons: readonly string[], report: EnvironmentReport): Promise<void> {
    const at = new Date(this.now()).toISOString();
    await this.store.saveSession(this.state, this.queued(event('preflight-refused', this.state, at, { reasons, environment: report })));
  }

  /**
   * Consent given: a protocol with conditions (or parts) puts the session in its group (or
   * order) now, so only consenting sessions take a place.
   */
  async acceptConsent(): Promise<void> {
    if (this.state.phase !== 'consent') return;
    const groups = assignmentGroups(this.baseProtocol);
    if (groups === null || this.state.condition !== undefined) return this.transition({ phase: 'instructions', instructionPage: 0 });
    const random = groups.assignment === 'random';
    const { condition, method } = random ? randomAssignment(this.baseProtocol) : this.assign === undefined ? hashAssignment(this.baseProtocol, this.state.participant) : await this.assign(this.state);
    const partIndex = this.baseProtocol.parts === undefined ? undefined : 0;
    const next = { ...this.state, condition, assignment: method, partIndex };
    const ctx = contextOf(this.baseProtocol, next);
    await this.transition({ phase: 'instructions', instructionPage: 0, condition, assignment: method, partIndex, plan: initialPlanState(ctx.protocol) });
    this.ctx = ctx;
  }

  /** "Next"/"Start" on instruction, break and debrief pages. */
  async continue(): Promise<void> {
    const { phase, instructionPage } = this.state;
    if (phase === 'instructions') {
      if (instructionPage + 1 < this.ctx.protocol.instructions.length) await this.transition({ instructionPage: instructionPage + 1 });
      else await this.transition({ phase: this.afterInstructions() });
    } else if (phase === 'break') {
      await this.transition({ phase: 'trials' });
    } else if (phase === 'next-part') {
      const partIndex = (this.state.partIndex ?? 0) + 1;
      const ctx = contextOf(this.baseProtocol, { ...this.state, partIndex });
      const plan = initialPlanState(ctx.protocol);
      const previous = this.ctx;
      this.ctx = ctx;
      try {
        await this.transition({ partIndex, plan, phase: this.afterTraining(plan) });
      } catch (error) {
        this.ctx = previous;
        throw error;
      }
    } else if (phase === 'debrief') {
      await this.transition({ phase: 'completion' });
    }
  }

  /**
   * Records the answer to `trial` and moves on. Answers to anything but the trial on screen
   * (a double click, a late key press) are ignored, so a trial is never recorded twice.
   */
  async answer(trial: TrialSpec, details: AnswerDetails): Promise<TrialRecord | null> {
    const current = this.currentTrial();
    if (current === null || current.id !== trial.id) return null;
    const answer = scoreAnswer(trial, details.response);
    const plan = advancePlan(this.ctx, this.state.plan, trial, answer.correct);
    const record = this.recordOf(trial, details, answer, plan);
    const testStartedMs = this.state.testStartedMs ?? (trial.block === 'training' ? null : this.now());
    const next: SessionRecord = {
      ...this.state,
      plan,
      answered: this.state.answered + 1,
      phase: this.timeIsUp(testStartedMs) ? this.endPhase() : this.phaseAfterTrial(trial, plan),
      updatedAt: record.respondedAt,
      testStartedMs,
    };
    const queued: OutboxEntry[] = [{ recordId: record.trialId, sessionKey: next.sessionKey, order: record.sequence, record: { recordId: record.trialId, kind: 'trial', trial: record } }];
    if (next.phase === 'completion') queued.push(event('finished', next, record.respondedAt));
    await this.store.saveTrial(record, next, this.queued(...queued));
    this.state = next;
    return record;
  }

  trials(): Promise<TrialRecord[]> {
    return this.store.trials(this.state.sessionKey);
  }

  /** Rating procedures may cap the session (thesis ch. 3: 40 minutes); the cap ends the trials. */
  private timeIsUp(testStartedMs: number | null): boolean {
    const params = this.ctx.protocol.procedure.params as { timeCapMinutes?: number };
    const cap = params.timeCapMinutes ?? 0;
    return cap > 0 && testStartedMs !== null && this.now() - testStartedMs >= cap * 60_000;
  }

  private endPhase(): Phase {
    return this.ctx.protocol.debrief !== undefined ? 'debrief' : 'completion';
  }

  private afterInstructions(): Phase {
    return nextTrainingTrial(this.ctx, this.state.plan) !== null ? 'training' : this.afterTraining(this.state.plan);
  }

  private afterTraining(plan: PlanState): Phase {
    return nextTestTrial(this.ctx, plan) !== null ? 'trials' : this.partEnd();
  }

  /** The end of the trials: of this part when another part follows, else of the session. */
  private partEnd(): Phase {
    const order = this.state.condition?.split('>');
    return this.baseProtocol.parts !== undefined && order !== undefined && (this.state.partIndex ?? 0) + 1 < order.length ? 'next-part' : this.endPhase();
  }

  private phaseAfterTrial(trial: TrialSpec, plan: PlanState): Phase {
    if (trial.block === 'training') return nextTrainingTrial(this.ctx, plan) !== null ? 'training' : this.afterTraining(plan);
    if (nextTestTrial(this.ctx, plan) === null) return this.partEnd();
    const every = this.ctx.protocol.breaks?.everyTrials;
    return every !== undefined && plan.testDone % every === 0 ? 'break' : 'trials';
  }

  private trialFor(phase: Phase, plan: PlanState): TrialSpec | null {
    if (phase === 'training') return nextTrainingTrial(this.ctx, plan);
    if (phase === 'trials') return nextTestTrial(this.ctx, plan);
    return null;
  }

  private async transition(change: Partial<SessionRecord>): Promise<void> {
    const next = { ...this.state, ...change, updatedAt: new Date(this.now()).toISOString() };
    const finished = next.phase === 'completion' && this.state.phase !== 'completion';
    await this.store.saveSession(next, finished ? this.queued(event('finished', next, next.updatedAt)) : []);
    this.state = next;
  }

  /** Outbox entries to write with a change, when this session uploads at all. */
  private queued(...entries: OutboxEntry[]): OutboxEntry[] {
    return this.uploads ? entries : [];
  }

  private recordOf(trial: TrialSpec, details: AnswerDetails, answer: ResponseColumns, plan: PlanState): TrialRecord {
    return {
      trialId: `${this.state.sessionKey}/${trial.id}`,
      sessionKey: this.state.sessionKey,
      sequence: this.state.answered,
      participant: this.state.participant,
      protocolId: this.state.protocolId,
      protocolHash: this.state.protocolHash,
      ...specColumns(this.ctx, trial),
      cr: details.cr,
      ...answer,
      rtMs: Math.round(details.rtMs),
      ...trackColumns(this.ctx, trial, plan),
      refreshHz: details.timing.refreshHz,
      frames: details.timing.frames,
      droppedFrames: details.timing.droppedFrames,
      longestFrameMs: details.timing.longestFrameMs,
      presentationMs: Math.round(details.timing.presentationMs),
      presentedAt: details.presentedAt,
      respondedAt: new Date(this.now()).toISOString(),
      recruitment: JSON.stringify(this.state.recruitment),
      sessionId: this.state.sessionId,
      databaseSha256: details.databaseSha256,
      ...details.display,
      ...details.attention,
      assignedCondition: this.state.condition ?? null,
      assignment: this.state.assignment ?? null,
      part: this.ctx.part ?? null,
      partIndex: this.ctx.part === undefined ? null : (this.state.partIndex ?? 0),
    };
  }
}

/** The protocol and plan context a session runs: its condition's overrides, or its current part's. */
function contextOf(base: Protocol, session: SessionRecord): PlanContext {
  const ctx = { protocol: base, participant: session.participant };
  if (session.condition === undefined) return ctx;
  const partIndex = session.partIndex ?? 0;
  const protocol = protocolForCondition(base, session.condition, partIndex);
  return base.parts === undefined ? { ...ctx, protocol } : { ...ctx, protocol, part: session.condition.split('>')[partIndex] };
}

/** A session event's outbox entry; `started` and the pre-flight's sort before every trial, `finished` after. */
function event(name: SessionEventName, session: SessionRecord, at: string, data?: Record<string, unknown>): OutboxEntry {
  const recordId = eventRecordId(session.sessionId, name);
  return {
    recordId,
    sessionKey: session.sessionKey,
    order: name === 'finished' ? Number.MAX_SAFE_INTEGER : -1,
    record: { recordId, kind: 'event', event: name, at, ...(data === undefined ? {} : { data }) },
  };
}

function randomHex(bytes: number): string {
  return [...crypto.getRandomValues(new Uint8Array(bytes))].map((b) => b.toString(16).padStart(2, '0')).join('');
}

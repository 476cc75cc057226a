import 'fake-indexeddb/auto';
import { readFileSync } from 'node:fs';
import path from 'node:path';
import { describe, expect, it } from 'vitest';
import { validateProtocol, type Protocol } from '../../web/src/study/protocol.ts';
import { probabilityCorrect, type PsychometricFunction } from '../../web/src/study/psychometric.ts';
import { rngFor } from '../../web/src/study/random.ts';
import { StudySession, type AnswerDetails } from '../../web/src/study/study-session.ts';
import { StudyStore } from '../../web/src/study/study-store.ts';
import type { TrialRecord } from '../../web/src/study/study-records.ts';

function load(file: string): Protocol {
  const result = validateProtocol(JSON.parse(readFileSync(path.resolve(__dirname, '../../study-protocols', file), 'utf8')));
  if (!result.ok) throw new Error(result.errors.join());
  return result.protocol;
}

const observer: PsychometricFunction = { shape: 'logistic', threshold: 0.95, slope: 120, guess: 0.5, lapse: 0.02 };
const timing = { refreshHz: 60, frames: 10, droppedFrames: 0, longestFrameMs: 17, presentationMs: 160 };

const display = { viewportWidth: 1280, viewportHeight: 720, canvasWidthPx: 1232, canvasHeightPx: 446, fullscreen: false, figureHeightPx: 380, pxPerCm: 38 };
const attention = { fullscreenExits: 0, blurs: 1, hiddenCount: 0, awayMs: 120, pausedMs: 0 };

function details(session: StudySession, random: () => number): AnswerDetails {
  const trial = session.currentTrial()!;
  const right = random() < probabilityCorrect(observer, trial.level);
  const other = trial.referenceSide === 'left' ? 'right' : 'left';
  const response =
    trial.kind === '2afc'
      ? { kind: '2afc' as const, choice: (right ? trial.referenceSide : other) as 'left' | 'right' }
      : trial.kind === 'dscqs'
        ? { kind: 'dscqs' as const, a: 5, b: 3 }
        : { kind: trial.kind as 'rating' | 'crowd', score: 4.5 };
  return { response, rtMs: 500, timing, presentedAt: new Date().toISOString(), cr: null, databaseSha256: null, display, attention };
}

/** Drives a session to the end; `reopenEvery` > 0 closes and reopens it (a reload) that often. */
async function runToEnd(dbName: string, protocol: Protocol, reopenEvery: number, onReopen?: (s: StudySession) => void) {
  const start = { protocol, protocolHash: 'h', participant: 'p01', recruitment: { PROLIFIC_PID: 'abc' }, uploads: true };
  let store = await StudyStore.open(dbName);
  let session = await StudySession.open(store, start);
  const random = rngFor('observer');
  let steps = 0;
  while (session.phase !== 'completion') {
    steps++;
    if (reopenEvery > 0 && steps % reopenEvery === 0) {
      const before = session.currentTrial();
      store.close();
      store = await StudyStore.open(dbName);
      session = await StudySession.open(store, start);
      expect(session.currentTrial()).toEqual(before);
      onReopen?.(session);
    }
    if (session.phase === 'consent') await session.acceptConsent();
    else if (session.phase === 'training' || session.phase === 'trials') await session.answer(session.currentTrial()!, details(session, random));
    else await session.continue();
    expect(steps).toBeLessThan(1000);
  }
  const records = await session.trials();
  const thresholds = session.thresholds();
  const outbox = await store.outbox(session.record.sessionKey);
  store.close();
  return { records, thresholds, outbox, sessionId: session.record.sessionId };
}

const stable = (r: TrialRecord) => ({ ...r, presentedAt: '', respondedAt: '', sessionId: '' });

describe('study session', () => {
  it('runs the 2AFC flow through every phase and stores one record per trial', async () => {
    const protocol = load('test/2afc-fast.json');
    const { records, thresholds } = await runToEnd('straight', protocol, 0);
    expect(records[0].block).toBe('training');
    const test = records.filter((r) => r.block === 'test');
    expect(new Set(records.map((r) => r.trialId)).size).toBe(records.length);
    expect(records.map((r) => r.sequence)).toEqual(records.map((_, i) => i));
    // Alternation: run, walk, run, walk… while both tracks are open.
    expect(test.slice(0, 4).map((r) => r.track)).toEqual(['run', 'walk', 'run', 'walk']);
    for (const track of ['run', 'walk']) {
      const rows = test.filter((r) => r.track === track);
      expect(rows.at(-1)!.reversals).toBe(6);
      expect(thresholds[track]).toBe(rows.at(-1)!.thresholdAfter);
      // knob = 1 − level, as the protocol says.
      for (const r of rows) expect(r.knobValue).toBeCloseTo(1 - r.level, 9);
    }
    expect(records.every((r) => r.correct === (r.response === r.referenceSide))).toBe(true);
    expect(records[0].recruitment).toBe('{"PROLIFIC_PID":"abc"}');
  });

  it('queues the start, every trial in the same transaction as its record, and the end for upload', async () => {
    const { records, outbox, sessionId } = await runToEnd('queued', load('test/2afc-fast.json'), 4);
    expect(outbox.map((e) => e.recordId)).toEqual([`${sessionId}/started`, ...records.map((r) => r.trialId), `${sessionId}/finished`]);
    for (const [i, r] of records.entries()) expect(outbox[i + 1].record).toEqual({ recordId: r.trialId, kind: 'trial', trial: r });
    expect(records.every((r) => r.sessionId === sessionId)).toBe(true);
  });

  it('reopened after every few steps it resumes at the same trial and ends with identical records', async () => {
    const protocol = load('test/2afc-fast.json');
    const straight = await runToEnd('a', protocol, 0);
    let reopened = 0;
    const interrupted = await runToEnd('b', protocol, 3, () => reopened++);
    expect(reopened).toBeGreaterThan(10);
    expect(interrupted.records.map(stable)).toEqual(straight.records.map(stable));
    expect(interrupted.thresholds).toEqual(straight.thresholds);
  });

  /** A fresh 2AFC session on its first trial. */
  async function atFirstTrial(dbName: string) {
    const protocol = load('test/2afc-fast.json');
    const store = await StudyStore.open(dbName);
    const session = await StudySession.open(store, { protocol, protocolHash: 'h', participant: 'p', recruitment: {}, uploads: false });
    await session.acceptConsent();
    await session.continue();
    return { store, session, trial: session.currentTrial()! };
  }

  it('ignores an answer to a trial that is no longer on screen', async () => {
    const { store, session, trial } = await atFirstTrial('double');
    const answer = details(session, rngFor('x'));
    expect(await session.answer(trial, answer)).not.toBeNull();
    expect(await session.answer(trial, answer)).toBeNull();
    expect(await session.trials()).toHaveLength(1);
    store.close();
  });

  it('refuses an answer of another trial kind and stores nothing', async () => {
    const { store, session, trial } = await atFirstTrial('wrong-kind');
    await expect(session.answer(trial, { ...details(session, rngFor('x')), response: { kind: 'rating', score: 3 } })).rejects.toThrow(/is 2afc, the answer is rating/);
    expect(await session.trials()).toHaveLength(0);
    expect(session.currentTrial()).toEqual(trial);
    store.close();
  });

  it('the reference side is seeded per participant and balanced', async () => {
    const protocol = load('dscqs-spiht.json');
    const { records } = await runToEnd('dscqs', protocol, 0);
    const test = records.filter((r) => r.block === 'test');
    expect(test).toHaveLength(18);
    expect(new Set(test.map((r) => r.caseId)).size).toBe(18);
    const a = test.filter((r) => r.referenceSide === 'A').length;
    expect(a).toBeGreaterThan(3);
    expect(a).toBeLessThan(15);
    for (const r of test) expect(r.difference).toBe(r.referenceSide === 'A' ? 2 : -2);
  });

  it('the rating protocols run every case, repeats and runs', async () => {
    const rating = await runToEnd('rating', load('rating-wavelet.json'), 0);
    expect(rating.records.filter((r) => r.block === 'test')).toHaveLength(84);
    const crowd = await runToEnd('crowd', load('crowd-distance.json'), 0);
    const test = crowd.records.filter((r) => r.block === 'test');
    expect(test).toHaveLength(36);
    expect(test.filter((r) => r.run === 'back')).toHaveLength(18);
  });
});

describe('time cap and catch trials', () => {
  it('the rating time cap ends the trials once it has passed', async () => {
    const protocol = load('rating-wavelet.json');
    let clock = 0;
    const store = await StudyStore.open('cap');
    const session = await StudySession.open(store, { protocol, protocolHash: 'h', participant: 'p', recruitment: {}, uploads: false, now: () => clock });
    await session.acceptConsent();
    await session.continue();
    const random = rngFor('cap');
    let tests = 0;
    while (session.phase === 'training' || session.phase === 'trials') {
      const block = session.currentTrial()!.block;
      await session.answer(session.currentTrial()!, details(session, random));
      if (block === 'test') {
        tests++;
        clock += 60_000; // one minute per trial
      }
      if ((session.phase as string) === 'break') await session.continue();
    }
    // The cap is 40 minutes: the trial answered at minute 40 is the last.
    expect(tests).toBe(41);
    expect(session.phase).toBe('debrief');
    store.close();
  });

  it('the thesis protocol puts a catch trial at the catch level after every 15 staircase trials', async () => {
    const protocol = load('2afc-staircase-et.json');
    const store = await StudyStore.open('catch');
    const session = await StudySession.open(store, { protocol, protocolHash: 'h', participant: 'p', recruitment: {}, uploads: false });
    await session.acceptConsent();
    await session.continue();
    const random = rngFor('catch');
    while (session.phase !== 'completion' && session.phase !== 'debrief') {
      if (session.phase === 'break') await session.continue();
      else await session.answer(session.currentTrial()!, details(session, random));
    }
    const records = (await session.trials()).filter((r) => r.block !== 'training');
    const catches = records.filter((r) => r.block === 'catch');
    expect(catches.length).toBeGreaterThan(3);
    for (const r of catches) {
      expect((r.index + 1) % 16).toBe(0);
      expect(r.level).toBe(0.06);
      expect(r.track).toBeNull();
    }
    // Five tracks alternate: the first five staircase trials are one per motion.
    expect(records.slice(0, 5).map((r) => r.track)).toEqual(['salsa', 'indian-dance', 'walk', 'window-washing', 'front-kick']);
    store.close();
  });
});

describe('QUEST+ as the procedure of a protocol', () => {
  it('validates, interleaves its tracks and estimates near the observer', async () => {
    const raw = JSON.parse(readFileSync(path.resolve(__dirname, '../../study-protocols/test/2afc-fast.json'), 'utf8'));
    raw.procedure.type = 'quest-plus';
    raw.procedure.params = {
      shape: 'logistic',
      levels: { min: 0.85, max: 0.995, count: 30 },
      thresholds: { min: 0.85, max: 0.995, count: 30 },
      slopes: [60, 120, 240],
      stopTrials: 40,
    };
    const result = validateProtocol(raw);
    if (!result.ok) throw new Error(result.errors.join());
    const { records, thresholds } = await runToEnd('quest', result.protocol, 7);
    const test = records.filter((r) => r.block === 'test');
    expect(test).toHaveLength(80);
    expect(test.slice(0, 2).map((r) => r.track)).toEqual(['run', 'walk']);
    for (const track of ['run', 'walk']) expect(Math.abs(thresholds[track]! - observer.threshold)).toBeLessThan(0.02);
  });
});

/**
 * Between-subject conditions (web/src/study/conditions.ts): overrides and their validation,
 * the hash stand-in, and balanced assignment by the real self-hosted receiver (Fastify + a
 * SQLite file on 127.0.0.1), driven by simulated participants through the real session,
 * outbox, sender and HTTP client, with a clock the test moves past the abandon timeout.
 */
import 'fake-indexeddb/auto';
import { readFileSync } from 'node:fs';
import path from 'node:path';
import { afterAll, beforeAll, describe, expect, it } from 'vitest';
import { hashAssignment, mergeOverrides } from '../../web/src/study/conditions.ts';
import { httpAssign, httpTransport } from '../../web/src/study/http-transport.ts';
import { protocolForCondition, validateProtocol, type Protocol } from '../../web/src/study/protocol.ts';
import { StudySession } from '../../web/src/study/study-session.ts';
import { StudyStore } from '../../web/src/study/study-store.ts';
import { UploadSender } from '../../web/src/study/upload-sender.ts';
import { FIXTURE_PREFIX, startReceiverFixture, type ReceiverFixture } from './receiver-fixture.ts';

const repoRoot = path.resolve(import.meta.dirname, '..', '..');
const ABANDON_MINUTES = 30;

/** test/2afc-fast with three groups that differ in start level and trial count. */
function conditionsProtocol(assignment: 'balanced' | 'random' = 'balanced'): Record<string, unknown> {
  const base = JSON.parse(readFileSync(path.join(repoRoot, 'study-protocols/test/2afc-fast.json'), 'utf8')) as Record<string, unknown>;
  const group = (id: string, startVal: number) => ({
    id,
    overrides: { procedure: { params: { startVal, stopReversals: 0, stopTrials: 2, maxTrials: 2 }, tracks: [{ id: 'walk', clip: 'walk' }] }, training: { trials: [] } },
  });
  return {
    ...base,
    id: 'conditions-fast',
    conditions: { assignment, abandonAfterMinutes: ABANDON_MINUTES, groups: [group('low', 0.8), group('mid', 0.9), group('high', 0.95)] },
  };
}

function valid(raw: unknown): Protocol {
  const result = validateProtocol(raw);
  if (!result.ok) throw new Error(result.errors.join('\n'));
  return result.protocol;
}

describe('condition overrides', () => {
  it('merge objects field by field and replace arrays whole', () => {
    expect(mergeOverrides({ a: { x: 1, y: [1, 2] }, b: 2 }, { a: { y: [3] }, c: 4 })).toEqual({ a: { x: 1, y: [3] }, b: 2, c: 4 });
  });

  it('each group runs its own protocol: its params, its tracks, the shared clips', () => {
    const protocol = valid(conditionsProtocol());
    const high = protocolForCondition(protocol, 'high');
    expect(high.procedure.params).toMatchObject({ startVal: 0.95, stopTrials: 2, nDown: 2 });
    expect(high.procedure.tracks).toEqual([{ id: 'walk', clip: 'walk' }]);
    expect(high.stimuli.clips).toEqual(protocol.stimuli.clips);
    expect(high.conditions).toBeUndefined();
  });

  it('a group that breaks the protocol is refused, naming the group and the field', () => {
    const raw = conditionsProtocol();
    const groups = (raw.conditions as { groups: unknown[] }).groups;
    groups.push({ id: 'broken', overrides: { procedure: { tracks: [{ id: 'x', clip: 'no-such-clip' }], params: { nDown: 'two' } } } });
    groups.push({ id: 'low', overrides: {} });
    const result = validateProtocol(raw);
    expect(result.ok).toBe(false);
    if (result.ok) return;
    expect(result.errors).toEqual([
      'conditions.groups.4.id: duplicate id "low"',
      'conditions.groups.3 (broken) → procedure.params.nDown: must be integer',
    ]);
    expect(validateProtocol({ ...raw, conditions: { groups: [{ id: 'x', overrides: { stimuli: { codec: 'spiht' } } }, { id: 'y', overrides: {} }] } })).toEqual({
      ok: false, errors: ['conditions.groups.0.overrides.stimuli: unknown field "codec"'],
    });
  });

  it('the hash stand-in is the same for a participant every time, and spreads participants over the groups', () => {
    const protocol = valid(conditionsProtocol());
    expect(hashAssignment(protocol, 'p-7')).toEqual(hashAssignment(protocol, 'p-7'));
    const counts = new Map<string, number>();
    for (let i = 0; i < 300; i++) {
      const { condition, method } = hashAssignment(protocol, `p-${i}`);
      expect(method).toBe('hash');
      counts.set(condition, (counts.get(condition) ?? 0) + 1);
    }
    expect([...counts.keys()].sort()).toEqual(['high', 'low', 'mid']);
    for (const n of counts.values()) expect(n).toBeGreaterThan(70);
  });
});

describe('balanced assignment by the self-hosted receiver', () => {
  let receiver: ReceiverFixture;
  let origin: string;
  let protocol: Protocol;
  let hash: string;
  const PREFIX = FIXTURE_PREFIX;

  beforeAll(async () => {
    const raw = conditionsProtocol();
    protocol = valid(raw);
    receiver = await startReceiverFixture([raw as { id: string }]);
    origin = receiver.origin;
    hash = receiver.hashes.get('conditions-fast')!;
  });
  afterAll(() => receiver.close());

  const timing = { refreshHz: 60, frames: 10, droppedFrames: 0, longestFrameMs: 17, presentationMs: 160 };
  const display = { viewportWidth: 1280, viewportHeight: 720, canvasWidthPx: 1232, canvasHeightPx: 446, fullscreen: true, figureHeightPx: null, pxPerCm: null };
  const attention = { fullscreenExits: 0, blurs: 0, hiddenCount: 0, awayMs: 0, pausedMs: 0 };

  /** A participant who consents (and is assigned), then either abandons or answers every trial; their records reach the receiver. */
  async function participant(id: string, finish: boolean): Promise<{ condition: string; method: string }> {
    const store = await StudyStore.open(`conditions-${id}`);
    const session = await StudySession.open(store, {
      protocol, protocolHash: hash, participant: id, recruitment: {}, uploads: true,
      assign: (s) => httpAssign(`${origin}${PREFIX}api/assign`, s),
    });
    const sender = new UploadSender(store, () => session.record, httpTransport(`${origin}${PREFIX}api/records`, session.record.writeKey), async () => undefined);
    await session.acceptConsent();
    if (finish) {
      while (session.phase !== 'completion') {
        const trial = session.currentTrial();
        if (trial === null) await session.continue();
        else await session.answer(trial, { response: { kind: '2afc', choice: 'left' }, rtMs: 400, timing, presentedAt: new Date().toISOString(), cr: null, databaseSha256: null, display, attention });
      }
    }
    expect(await sender.drain(10_000)).toBe(true);
    const { condition, assignment } = session.record;
    if (finish) {
      const records = await session.trials();
      expect(records.length).toBeGreaterThan(0);
      for (const r of records) expect([r.assignedCondition, r.assignment]).toEqual([condition, 'balanced']);
    }
    return { condition: condition!, method: assignment! };
  }

  const sessions = () => receiver.sessions();

  const tally = (rows: { condition: string | null }[]) => {
    const counts: Record<string, number> = { low: 0, mid: 0, high: 0 };
    for (const r of rows) counts[r.condition!]++;
    return counts;
  };

  it('60 participants over 3 groups: counts differ by at most 1, concurrent consents included; abandoned sessions free their slot after the timeout', async () => {
    // Three rounds: one participant who consents and leaves (into "low", the first of the tied groups), two who finish.
    for (let round = 0; round < 3; round++) {
      expect(await participant(`gone-${round}`, false)).toEqual({ condition: 'low', method: 'balanced' });
      expect((await Promise.all([participant(`early-${round}-a`, true), participant(`early-${round}-b`, true)])).map((r) => r.condition).sort()).toEqual(['high', 'mid']);
    }
    // Past the timeout the three silent sessions no longer hold places in "low": 51 more (ten consenting at once) refill it first.
    receiver.advance((ABANDON_MINUTES + 1) * 60_000);
    const later: { condition: string; method: string }[] = [];
    for (let wave = 0; wave < 51; wave += 10) {
      later.push(...(await Promise.all(Array.from({ length: Math.min(10, 51 - wave) }, (_, i) => participant(`late-${wave + i}`, true)))));
    }
    expect(later.every((r) => r.method === 'balanced')).toBe(true);
    expect(later.slice(0, 3).map((r) => r.condition)).toEqual(['low', 'low', 'low']);
    const all = await sessions();
    expect(all).toHaveLength(60);
    const live = all.filter((s) => !s.participant.startsWith('gone-'));
    const counts = tally(live);
    expect(Math.max(...Object.values(counts)) - Math.min(...Object.values(counts))).toBeLessThanOrEqual(1);
    expect(counts).toEqual({ low: 19, mid: 19, high: 19 });
    expect(live.every((s) => s.finished)).toBe(true);

    // Asking again (a reload before the answer arrived) gets the same group, and another key gets nothing.
    const store = await StudyStore.open('conditions-late-0');
    const again = await StudySession.open(store, { protocol, protocolHash: hash, participant: 'late-0', recruitment: {}, uploads: true });
    expect(await httpAssign(`${origin}${PREFIX}api/assign`, again.record)).toEqual({ condition: again.record.condition, method: 'balanced' });
    await expect(httpAssign(`${origin}${PREFIX}api/assign`, { ...again.record, writeKey: 'f'.repeat(64) })).rejects.toThrow(/HTTP 403 \(session .* another write key\)/);
  });

  it('without a receiver (or when it cannot answer) the session takes the hash rule and says so', async () => {
    const store = await StudyStore.open('conditions-offline');
    const session = await StudySession.open(store, { protocol, protocolHash: hash, participant: 'offline-1', recruitment: {}, uploads: false });
    await session.acceptConsent();
    expect({ condition: session.record.condition, method: session.record.assignment }).toEqual(hashAssignment(protocol, 'offline-1'));
    expect(session.protocol.procedure.params).toMatchObject({ stopTrials: 2 });
    // A reload resumes in the same group with its protocol.
    const reopened = await StudySession.open(await StudyStore.open('conditions-offline'), { protocol, protocolHash: hash, participant: 'offline-1', recruitment: {}, uploads: false });
    expect(reopened.protocol.procedure.params).toEqual(session.protocol.procedure.params);
  });
});

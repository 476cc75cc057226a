/**
 * Within-subject parts in a counterbalanced order (web/src/study/conditions.ts `parts`): the
 * orders (all, or a Williams Latin square), validation, the session running every part under
 * one consent and one completion, resuming across the part boundary, and the self-hosted
 * receiver balancing the orders of the shipped thesis + limb-scaling study.
 */
import 'fake-indexeddb/auto';
import { readFileSync } from 'node:fs';
import path from 'node:path';
import { afterAll, beforeAll, describe, expect, it } from 'vitest';
import { partOrders, type Parts } from '../../web/src/study/conditions.ts';
import { httpAssign } from '../../web/src/study/http-transport.ts';
import { validateProtocol, type Protocol } from '../../web/src/study/protocol.ts';
import { StudySession, type AnswerDetails } from '../../web/src/study/study-session.ts';
import { StudyStore } from '../../web/src/study/study-store.ts';
import { FIXTURE_PREFIX, startReceiverFixture, type ReceiverFixture } from './receiver-fixture.ts';

const repoRoot = path.resolve(import.meta.dirname, '..', '..');
const CHAINED = 'study-protocols/2afc-staircase-et-vs-limb-scaling.json';
const readJson = (file: string) => JSON.parse(readFileSync(path.join(repoRoot, file), 'utf8')) as Record<string, unknown>;

function valid(raw: unknown): Protocol {
  const result = validateProtocol(raw);
  if (!result.ok) throw new Error(result.errors.join('\n'));
  return result.protocol;
}

const parts = (ids: string[], order: 'all-orders' | 'latin-square'): Parts => ({
  assignment: 'balanced', abandonAfterMinutes: 120, order, items: ids.map((id) => ({ id, overrides: {} })),
});

describe('part orders', () => {
  it('all orders: every permutation once', () => {
    const orders = partOrders(parts(['a', 'b', 'c'], 'all-orders')).map((o) => o.join(''));
    expect(orders.sort()).toEqual(['abc', 'acb', 'bac', 'bca', 'cab', 'cba']);
  });

  it.each([[4, 4], [3, 6], [5, 10], [2, 2]])('a Williams square of %i parts: %i rows, each part once per position and after each other part equally often', (n, rows) => {
    const ids = 'abcdefgh'.slice(0, n).split('');
    const orders = partOrders(parts(ids, 'latin-square'));
    expect(orders).toHaveLength(rows);
    for (const order of orders) expect([...order].sort()).toEqual(ids);
    for (let position = 0; position < n; position++) {
      const counts = new Map<string, number>();
      for (const order of orders) counts.set(order[position], (counts.get(order[position]) ?? 0) + 1);
      expect([...counts.values()]).toEqual(ids.map(() => rows / n));
    }
    const pairs = new Map<string, number>();
    for (const order of orders) for (let k = 1; k < n; k++) pairs.set(`${order[k - 1]}${order[k]}`, (pairs.get(`${order[k - 1]}${order[k]}`) ?? 0) + 1);
    expect(pairs.size).toBe(n * (n - 1));
    expect(new Set(pairs.values()).size).toBe(1);
  });
});

describe('validation of parts', () => {
  const base = readJson('study-protocols/test/2afc-fast.json');
  const errors = (over: Record<string, unknown>) => {
    const result = validateProtocol({ ...base, ...over });
    return result.ok ? [] : result.errors;
  };
  const item = (id: string, overrides: Record<string, unknown> = {}) => ({ id, overrides });

  it('names a broken part, refuses too many parts for all orders, and parts beside conditions', () => {
    expect(errors({ parts: { items: [item('a'), item('b', { procedure: { params: { nDown: 2.5 } } })] } })).toEqual(['parts.items.1 (b) → procedure.params.nDown: must be integer']);
    expect(errors({ parts: { items: ['a', 'b', 'c', 'd', 'e'].map((id) => item(id)) } })).toEqual(['parts.order: all-orders takes at most 4 parts (5 have 120 orders); use latin-square']);
    expect(errors({ parts: { order: 'latin-square', items: ['a', 'b', 'c', 'd', 'e'].map((id) => item(id)) } })).toEqual([]);
    expect(errors({ parts: { items: [item('a'), item('b')] }, conditions: { groups: [item('x'), item('y')] } })).toEqual(['parts: a protocol has conditions or parts, not both']);
  });
});

const timing = { refreshHz: 60, frames: 10, droppedFrames: 0, longestFrameMs: 17, presentationMs: 160 };
const display = { viewportWidth: 1280, viewportHeight: 720, canvasWidthPx: 1232, canvasHeightPx: 446, fullscreen: true, figureHeightPx: null, pxPerCm: null };
const attention = { fullscreenExits: 0, blurs: 0, hiddenCount: 0, awayMs: 0, pausedMs: 0 };
const answerOf = (choice: 'left' | 'right'): AnswerDetails => ({
  response: { kind: '2afc', choice }, rtMs: 400, timing, presentedAt: new Date().toISOString(), cr: null, databaseSha256: null, display, attention,
});

describe('a session with parts', () => {
  const protocol = valid(readJson(CHAINED));

  it('runs both parts of the thesis + limb-scaling study under one consent and one completion; a reload at the boundary resumes', async () => {
    const start = { protocol, protocolHash: 'h', participant: 'p-parts', recruitment: {}, uploads: true };
    let store = await StudyStore.open('parts-session');
    let session = await StudySession.open(store, start);
    await session.acceptConsent();
    const order = session.record.condition!.split('>');
    expect([...order].sort()).toEqual(['limbs', 'thesis']);
    expect(session.record.assignment).toBe('hash');
    const phases: string[] = [];
    let steps = 0;
    while (session.phase !== 'completion') {
      if (++steps > 2000) throw new Error('the session does not end');
      if (phases.at(-1) !== session.phase) phases.push(session.phase);
      const trial = session.currentTrial();
      if (trial === null) {
        if (session.phase === 'next-part') {
          // A reload on the page between the parts.
          store = await StudyStore.open('parts-session');
          session = await StudySession.open(store, start);
          expect(session.phase).toBe('next-part');
        }
        await session.continue();
      } else {
        await session.answer(trial, answerOf(steps % 3 === 0 ? 'left' : 'right'));
      }
    }
    expect(phases.filter((p) => p === 'next-part')).toHaveLength(1);
    const records = await session.trials();
    const byPart = new Map<string, typeof records>();
    for (const r of records) byPart.set(r.part!, [...(byPart.get(r.part!) ?? []), r]);
    expect([...byPart.keys()]).toEqual(order);
    for (const [i, part] of order.entries()) {
      const rows = byPart.get(part)!;
      expect(rows.every((r) => r.partIndex === i && r.trialId.startsWith(`${protocol.id}/p-parts/${part}/`))).toBe(true);
      expect(rows.every((r) => JSON.parse(r.params).limb_scaling === (part === 'limbs' ? 6 : 1))).toBe(true);
      // The training runs before the first part only.
      expect(rows.some((r) => r.block === 'training')).toBe(i === 0);
      expect(rows.filter((r) => r.block === 'test').length).toBeGreaterThan(20);
    }
    expect(new Set(records.map((r) => r.trialId)).size).toBe(records.length);
    expect(records.every((r) => r.assignedCondition === session.record.condition)).toBe(true);
  });
});

describe('the orders balanced by the self-hosted receiver', () => {
  let receiver: ReceiverFixture;
  beforeAll(async () => {
    receiver = await startReceiverFixture([readJson(CHAINED) as { id: string }]);
  });
  afterAll(() => receiver.close());

  it('20 participants consenting (ten at once): each order 10 times', async () => {
    const protocol = valid(readJson(CHAINED));
    const hash = receiver.hashes.get(protocol.id)!;
    const consent = async (participant: string) => {
      const session = await StudySession.open(await StudyStore.open(`parts-balanced-${participant}`), {
        protocol, protocolHash: hash, participant, recruitment: {}, uploads: false,
        assign: (s) => httpAssign(`${receiver.origin}${FIXTURE_PREFIX}api/assign`, s),
      });
      await session.acceptConsent();
      expect(session.record.assignment).toBe('balanced');
      return session.record.condition!;
    };
    const orders = [
      ...(await Promise.all(Array.from({ length: 10 }, (_, i) => consent(`b-${i}`)))),
      ...(await Promise.all(Array.from({ length: 10 }, (_, i) => consent(`b-${10 + i}`)))),
    ];
    const counts = new Map<string, number>();
    for (const o of orders) counts.set(o, (counts.get(o) ?? 0) + 1);
    expect(Object.fromEntries(counts)).toEqual({ 'thesis>limbs': 10, 'limbs>thesis': 10 });
    expect((await receiver.sessions()).map((s) => s.condition).filter((c) => c === 'limbs>thesis')).toHaveLength(10);
  });
});

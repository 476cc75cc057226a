/**
 * The results analysis on protocols with parts and conditions: the simulator's records of the
 * shipped thesis + limb-scaling study are the session's own, thresholds and fits stay per part
 * (never merged across parts of one participant), the paired part difference finds a known
 * effect and the order-effect check a known fatigue, and the assignment summary warns when a
 * balanced protocol's sessions fell back to the hash stand-in.
 */
import 'fake-indexeddb/auto';
import { readFileSync } from 'node:fs';
import path from 'node:path';
import { describe, expect, it } from 'vitest';
import {
  assignmentSummary, assignmentWarnings, groupThresholds, MEANS_ROW, orderEffects, participantFits, participantThresholds, partDifferences, pooledFits, type Design,
} from '../../web/src/analysis/results-analysis.ts';
import { pairedTTest } from '../../web/src/analysis/statistics.ts';
import type { Assignment } from '../../web/src/study/conditions.ts';
import { validateProtocol, type Protocol } from '../../web/src/study/protocol.ts';
import { levelAt, type PsychometricFunction } from '../../web/src/study/psychometric.ts';
import { simulateStudyRecords, type SimulatedParticipant } from '../../web/src/study/simulator.ts';
import { StudySession } from '../../web/src/study/study-session.ts';
import { StudyStore } from '../../web/src/study/study-store.ts';

const repoRoot = path.resolve(import.meta.dirname, '..', '..');
function shipped(file: string): Protocol {
  const result = validateProtocol(JSON.parse(readFileSync(path.join(repoRoot, 'study-protocols', file), 'utf8')));
  if (!result.ok) throw new Error(result.errors.join('\n'));
  return result.protocol;
}

const protocol = shipped('2afc-staircase-et-vs-limb-scaling.json');
const designs = new Map<string, Design>([[protocol.id, { assignment: 'balanced', parts: ['thesis', 'limbs'] }]]);
const observer = (threshold: number): PsychometricFunction => ({ shape: 'weibull', threshold, slope: 3, guess: 0.5, lapse: 0.02 });
const ORDERS = ['thesis>limbs', 'limbs>thesis'];
const balanced = (i: number): Assignment => ({ condition: ORDERS[i % 2], method: 'balanced' });

/** 16 participants in balanced orders; `thresholds(i, order)` gives their observer per part. */
function study(thresholds: (i: number, order: string[]) => Record<string, number>) {
  return Array.from({ length: 16 }, (_, i): SimulatedParticipant => {
    const assignment = balanced(i);
    const inPart = thresholds(i, assignment.condition.split('>'));
    return { id: `s${String(i).padStart(2, '0')}`, assignment, observerIn: Object.fromEntries(Object.entries(inPart).map(([part, t]) => [part, observer(t)])) };
  });
}
const recordsOf = (participants: SimulatedParticipant[]) => participants.flatMap((p) => simulateStudyRecords(protocol, 'h', p));
const base = (i: number) => 0.011 + (i % 4) * 0.001;

describe('simulated participants of a protocol with parts', () => {
  it('record what the session records: the same trials, parts, positions, levels and estimates', async () => {
    // An observer who always sees the distortion answers the same in both, whatever the random draws.
    const perfect: PsychometricFunction = { shape: 'weibull', threshold: 1e-9, slope: 3, guess: 0.5, lapse: 0 };
    const simulated = simulateStudyRecords(protocol, 'h', { id: 'p-same', observer: perfect });
    const session = await StudySession.open(await StudyStore.open('results-parts-same'), { protocol, protocolHash: 'h', participant: 'p-same', recruitment: {}, uploads: false });
    await session.acceptConsent();
    for (let steps = 0; session.phase !== 'completion'; steps++) {
      if (steps > 3000) throw new Error('the session does not end');
      const trial = session.currentTrial();
      if (trial === null) await session.continue();
      else await session.answer(trial, {
        response: { kind: '2afc', choice: trial.referenceSide as 'left' | 'right' }, rtMs: 400, presentedAt: new Date().toISOString(), cr: null, databaseSha256: null,
        timing: { refreshHz: 60, frames: 10, droppedFrames: 0, longestFrameMs: 17, presentationMs: 160 },
        display: { viewportWidth: 1280, viewportHeight: 720, canvasWidthPx: 1232, canvasHeightPx: 446, fullscreen: true, figureHeightPx: null, pxPerCm: null },
        attention: { fullscreenExits: 0, blurs: 0, hiddenCount: 0, awayMs: 0, pausedMs: 0 },
      });
    }
    const columns = ['trialId', 'sequence', 'block', 'track', 'level', 'correct', 'thresholdAfter', 'params', 'assignedCondition', 'assignment', 'part', 'partIndex'] as const;
    const pick = (rows: typeof simulated) => rows.map((r) => Object.fromEntries(columns.map((c) => [c, r[c]])));
    const recorded = await session.trials();
    expect(new Set(recorded.map((r) => r.part))).toEqual(new Set(['thesis', 'limbs']));
    expect(pick(simulated)).toEqual(pick(recorded));
  });
});

describe('results of a protocol with parts', () => {
  // Limb scaling hides more of the distortion: every observer's threshold is 0.008 higher there.
  const effect = study((i) => ({ thesis: base(i), limbs: base(i) + 0.008 }));
  const records = recordsOf(effect);
  const rows = participantThresholds(records);

  it('thresholds, fits and the pooled fit per part: a participant\'s two parts are never merged', () => {
    expect(rows).toHaveLength(32);
    for (const p of effect) {
      const mine = rows.filter((r) => r.participant === p.id);
      expect(mine.map((r) => `${r.partIndex}:${r.arm}`)).toEqual(p.assignment!.condition.split('>').map((part, i) => `${i}:${part}`));
      // Each part has its five tracks' own estimates (the staircases restart in every part).
      for (const r of mine) expect(Object.values(r.tracks).filter((v) => v !== null)).toHaveLength(5);
    }
    const means = groupThresholds(rows).filter((g) => g.track === MEANS_ROW);
    expect(means.map((g) => [g.arm, g.summary.n])).toEqual([['limbs', 16], ['thesis', 16]]);
    const [limbs, thesis] = means.map((g) => g.summary.mean);
    expect(limbs - thesis).toBeGreaterThan(0.005);

    const fits = participantFits(records, 5);
    expect(fits).toHaveLength(32);
    const pooled = pooledFits(records, 20);
    expect(pooled.map((f) => [f.arm, f.participants])).toEqual([['limbs', 16], ['thesis', 16]]);
    expect(pooled[0].trials + pooled[1].trials).toBe(records.filter((r) => r.block === 'test' && r.track !== null).length);
    expect(pooled[0].fit.fit.threshold).toBeGreaterThan(pooled[1].fit.fit.threshold + 0.004);
  });

  it('the paired difference limbs − thesis finds the effect; balanced orders show no order effect', () => {
    const [difference] = partDifferences(rows, designs);
    expect([difference.a, difference.b, difference.participants.length]).toEqual(['thesis', 'limbs', 16]);
    const of = (part: string) => difference.participants.map((p) => rows.find((r) => r.sessionKey === p.sessionKey && r.arm === part)!.mean!);
    expect(difference.test).toEqual(pairedTTest(of('limbs'), of('thesis')));
    expect(difference.pTwoTailed!).toBeLessThan(0.001);
    // The staircase's estimand: the level at its 70.7 % target, 0.008 · levelAt/α apart.
    const truth = levelAt(observer(0.019), 0.7071) - levelAt(observer(0.011), 0.7071);
    expect(difference.test!.meanDifference).toBeGreaterThan(truth * 0.6);
    expect(difference.test!.meanDifference).toBeLessThan(truth * 1.4);
    // Without the declared order, the first part met is `a`: the same test, signs flipped.
    const [undeclared] = partDifferences(rows);
    expect(Math.abs(undeclared.test!.t)).toBeCloseTo(Math.abs(difference.test!.t), 12);
    const [order] = orderEffects(rows);
    expect(order.participants).toHaveLength(16);
    expect(order.pTwoTailed!).toBeGreaterThan(0.05);
  });

  it('fatigue (the second part harder, whichever it is) is an order effect, not a part difference', () => {
    const fatigue = participantThresholds(recordsOf(study((i, order) => ({ [order[0]]: base(i), [order[1]]: base(i) + 0.008 }))));
    const [order] = orderEffects(fatigue);
    expect([order.a, order.b]).toEqual(['first', 'second']);
    expect(order.pTwoTailed!).toBeLessThan(0.001);
    expect(order.test!.meanDifference).toBeGreaterThan(0.004);
    const [difference] = partDifferences(fatigue, designs);
    expect(difference.pTwoTailed!).toBeGreaterThan(0.05);
    expect(Math.abs(difference.test!.meanDifference)).toBeLessThan(order.test!.meanDifference / 2);
  });
});

describe('assignment summary', () => {
  const participants = study((i) => ({ thesis: base(i), limbs: base(i) }));
  // Two sessions found no receiver: the hash stand-in put them in its order.
  for (const p of participants.slice(0, 2)) p.assignment = { ...p.assignment!, method: 'hash' };
  const records = recordsOf(participants);

  it('participants per order by method; a balanced protocol with hash fallbacks is warned about', () => {
    const rows = assignmentSummary(records);
    expect(rows.map((r) => [r.group, r.participants, r.byMethod])).toEqual([
      ['limbs>thesis', 8, { balanced: 7, hash: 1 }],
      ['thesis>limbs', 8, { balanced: 7, hash: 1 }],
    ]);
    expect(assignmentWarnings(rows, designs)).toEqual([`${protocol.id}: the protocol balances its groups, but 2 of 16 sessions were assigned by the hash stand-in (no receiver or JATOS batch session answered), so the groups may be uneven.`]);
    // Without the protocol file, the mix of methods is the evidence; a random protocol is not warned about.
    expect(assignmentWarnings(rows, new Map())).toHaveLength(1);
    expect(assignmentWarnings(rows, new Map([[protocol.id, { assignment: 'random', parts: [] }]]))).toEqual([]);
    const allBalanced = assignmentSummary(recordsOf(study((i) => ({ thesis: base(i), limbs: base(i) }))));
    expect(assignmentWarnings(allBalanced, designs)).toEqual([]);
  });

  it('a protocol with conditions: thresholds per condition group, no part comparison', () => {
    const conditions = shipped('test/2afc-conditions-fast.json');
    const groups = conditions.conditions!.groups.map((g) => g.id);
    const records = Array.from({ length: 6 }, (_, i) => simulateStudyRecords(conditions, 'c', { id: `c${i}`, observer: observer(0.012), assignment: { condition: groups[i % 2], method: 'random' } })).flat();
    const rows = participantThresholds(records);
    expect(rows.map((r) => [r.participant, r.arm, r.partIndex])).toEqual(Array.from({ length: 6 }, (_, i) => [`c${i}`, groups[i % 2], null]));
    expect(pooledFits(records, 5).map((f) => [f.arm, f.participants])).toEqual([...groups].sort().map((g) => [g, 3]));
    expect(partDifferences(rows)).toEqual([]);
    expect(assignmentSummary(records).map((r) => [r.group, r.byMethod])).toEqual([...groups].sort().map((g) => [g, { random: 3 }]));
  });
});

/**
 * From exported trial rows to the tables of the results page: per-participant thresholds,
 * group statistics and psychometric fits per participant and pooled (2AFC), each per part or
 * condition group; for parts the paired within-subject difference and the order effect; who
 * was assigned to which group or order, and by which method; BT.500 screening
 * and DMOS per condition (DSCQS), mean scores per condition and one-tailed t-tests between
 * methods on per-participant means (side-by-side rating). Each takes the records to analyse;
 * the page calls them once with every participant and once without the excluded ones.
 */
import type { TrialRecord } from '../study/study-records.ts';
import { differenceScores, dmosByCondition, groupBy, screenObservers, type DmosRow, type ScreeningResult } from './dscqs-analysis.ts';
import { fitWithConfidence, type PsychometricFit } from './psychometric-fit.ts';
import { mean, pairedTTest, summarise, welchTTest, type Summary, type TTest } from './statistics.ts';

/**
 * What the threshold analysis keeps apart: the part of a protocol with parts (each participant
 * has one per part), else the condition group (one per participant), else '' for neither.
 * Parts and groups differ in codec or procedure settings, so pooling them would mix stimuli.
 */
export const armOf = (r: TrialRecord): string => r.part ?? r.assignedCondition ?? '';

export interface ParticipantThreshold {
  sessionKey: string;
  participant: string;
  protocolId: string;
  /** The part or condition group (armOf); '' without either. */
  arm: string;
  /** The part's position in this participant's order; null outside a protocol with parts. */
  partIndex: number | null;
  /** Final estimate per track. */
  tracks: Record<string, number | null>;
  /** Mean over the tracks that have an estimate. */
  mean: number | null;
  catchCorrect: number;
  catchTotal: number;
}

const testTrials = (records: readonly TrialRecord[]) => records.filter((r) => r.block === 'test');
const byParticipantArm = (r: TrialRecord) => `${r.sessionKey}\u0000${armOf(r)}`;

/** One row per participant and part (or group): each track's last estimate there. */
export function participantThresholds(records: readonly TrialRecord[]): ParticipantThreshold[] {
  const adaptive = records.filter((r) => r.procedure === 'staircase' || r.procedure === 'quest-plus');
  return [...groupBy(adaptive, byParticipantArm).values()].map((list) => {
    const tracks: Record<string, number | null> = {};
    for (const r of testTrials(list).sort((a, b) => a.sequence - b.sequence)) if (r.track !== null) tracks[r.track] = r.thresholdAfter;
    const values = Object.values(tracks).filter((v): v is number => v !== null);
    const catches = list.filter((r) => r.block === 'catch');
    return {
      sessionKey: list[0].sessionKey,
      participant: list[0].participant,
      protocolId: list[0].protocolId,
      arm: armOf(list[0]),
      partIndex: list[0].partIndex ?? null,
      tracks,
      mean: values.length > 0 ? mean(values) : null,
      catchCorrect: catches.filter((r) => r.correct === true).length,
      catchTotal: catches.length,
    };
  });
}

/** The results page's fit: Weibull with the 2AFC guess rate and a small fixed lapse rate. */
export const FIT_OPTIONS = { shape: 'weibull', guess: 0.5, lapse: 0.02, targetProbability: 0.7071 } as const;

const adaptiveTestTrials = (records: readonly TrialRecord[]) => testTrials(records).filter((r) => r.track !== null && r.correct !== null);

/** ML fit with a bootstrap CI over every adaptive test trial given (all tracks pooled); null without any. */
export function pooledFit(records: readonly TrialRecord[], bootstrap = 200): PsychometricFit | null {
  const trials = adaptiveTestTrials(records);
  if (trials.length === 0) return null;
  return fitWithConfidence(trials.map((r) => ({ level: r.level, correct: r.correct === true })), { ...FIT_OPTIONS, bootstrap, seed: 'results' });
}

export interface ArmFit {
  arm: string;
  participants: number;
  trials: number;
  fit: PsychometricFit;
}

/** The pooled fit of each part or condition group on its own (one row, arm '', without either). */
export function pooledFits(records: readonly TrialRecord[], bootstrap = 200): ArmFit[] {
  return [...groupBy(adaptiveTestTrials(records), armOf)].sort(([a], [b]) => a.localeCompare(b)).map(([arm, list]) => ({
    arm,
    participants: new Set(list.map((r) => r.sessionKey)).size,
    trials: list.length,
    fit: pooledFit(list, bootstrap)!,
  }));
}

export interface ParticipantFit {
  sessionKey: string;
  participant: string;
  arm: string;
  trials: number;
  fit: PsychometricFit;
}

/** One fit per participant (session) and part or group, their tracks pooled: how much observers differ, beside the pooled fit. */
export function participantFits(records: readonly TrialRecord[], bootstrap = 100): ParticipantFit[] {
  return [...groupBy(adaptiveTestTrials(records), byParticipantArm).values()].map((list) => ({
    sessionKey: list[0].sessionKey,
    participant: list[0].participant,
    arm: armOf(list[0]),
    trials: list.length,
    fit: pooledFit(list, bootstrap)!,
  }));
}

export const MEANS_ROW = 'all (participant means)';

/** Group statistics of the thresholds per part or group: per track, then over the participants' means. */
export function groupThresholds(rows: readonly ParticipantThreshold[]): { arm: string; track: string; summary: Summary }[] {
  const of = (values: (number | null)[]) => summarise(values.filter((v): v is number => v !== null));
  return [...groupBy(rows, (r) => r.arm)].sort(([a], [b]) => a.localeCompare(b)).flatMap(([arm, list]) => {
    const tracks = [...new Set(list.flatMap((r) => Object.keys(r.tracks)))].sort();
    return [...tracks.map((track) => ({ arm, track, summary: of(list.map((r) => r.tracks[track] ?? null)) })), { arm, track: MEANS_ROW, summary: of(list.map((r) => r.mean)) }];
  });
}

export interface PairedDifference {
  protocolId: string;
  /** Compared as `b − a`: per participant, their mean threshold in part b minus in part a. */
  a: string;
  b: string;
  participants: { sessionKey: string; participant: string; order: string; a: number; b: number; difference: number }[];
  /** Paired t-test of b against a over those participants (null below two); one-tailed pGreater: b > a. */
  test: TTest | null;
  /** Two-tailed p of the same test. */
  pTwoTailed: number | null;
}

const twoTailed = (test: TTest) => 2 * Math.min(test.pGreater, 1 - test.pGreater);

/** Per participant their mean thresholds in the rows `key` calls a and b, and the paired test of b against a. */
function paired(rows: readonly ParticipantThreshold[], protocolId: string, a: string, b: string, key: (r: ParticipantThreshold) => string, order: (list: ParticipantThreshold[]) => string): PairedDifference {
  const participants = [...groupBy(rows.filter((r) => r.protocolId === protocolId && r.partIndex !== null && r.mean !== null), (r) => r.sessionKey).values()].flatMap((list) => {
    const [x, y] = [list.find((r) => key(r) === a), list.find((r) => key(r) === b)];
    return x === undefined || y === undefined ? [] : [{ sessionKey: x.sessionKey, participant: x.participant, order: order(list), a: x.mean!, b: y.mean!, difference: y.mean! - x.mean! }];
  });
  const test = participants.length >= 2 ? pairedTTest(participants.map((p) => p.b), participants.map((p) => p.a)) : null;
  return { protocolId, a, b, participants, test, pTwoTailed: test === null ? null : twoTailed(test) };
}

/** What a protocol file declares about its groups, where the page has it. */
export interface Design {
  assignment: 'balanced' | 'random';
  /** The parts' ids in the order declared ([] for conditions). */
  parts: string[];
}

const orderOf = (list: ParticipantThreshold[]) => [...list].sort((x, y) => x.partIndex! - y.partIndex!).map((r) => r.arm).join('>');

/**
 * The within-subject comparison a protocol with parts exists for: per participant the
 * difference of their mean thresholds between two parts, and a paired t-test over the
 * participants: every pair of parts, later minus earlier in the protocol's declared order
 * (where its file is known; else the order the parts first appear).
 */
export function partDifferences(rows: readonly ParticipantThreshold[], designs: ReadonlyMap<string, Design> = new Map()): PairedDifference[] {
  const withParts = rows.filter((r) => r.partIndex !== null);
  return [...groupBy(withParts, (r) => r.protocolId)].flatMap(([protocolId, list]) => {
    const seen = new Set(list.map((r) => r.arm));
    const parts = [...new Set([...(designs.get(protocolId)?.parts ?? []).filter((p) => seen.has(p)), ...seen])];
    return parts.flatMap((a, i) => parts.slice(i + 1).map((b) => paired(list, protocolId, a, b, (r) => r.arm, orderOf)));
  });
}

/**
 * The order-effect check: per participant the mean threshold in the part run second minus the
 * one run first (practice or fatigue), whichever parts those were. With balanced orders it does
 * not bias the part difference, but a large one inflates its variance.
 */
export function orderEffects(rows: readonly ParticipantThreshold[]): PairedDifference[] {
  return [...new Set(rows.filter((r) => r.partIndex !== null).map((r) => r.protocolId))].map((protocolId) =>
    paired(rows, protocolId, 'first', 'second', (r) => (r.partIndex === 0 ? 'first' : r.partIndex === 1 ? 'second' : ''), orderOf));
}

export interface AssignmentRow {
  protocolId: string;
  /** The condition group, or the order of the parts. */
  group: string;
  participants: number;
  /** Sessions per method that decided (balanced: the receiver or JATOS; hash: the stand-in; random). */
  byMethod: Record<string, number>;
}

/** Participants per condition group or part order and by which method each was put there. */
export function assignmentSummary(records: readonly TrialRecord[]): AssignmentRow[] {
  const sessions = [...groupBy(records.filter((r) => r.assignedCondition !== null), (r) => r.sessionKey).values()].map((list) => list[0]);
  return [...groupBy(sessions, (r) => `${r.protocolId}\u0000${r.assignedCondition}`).values()].map((list) => {
    const byMethod: Record<string, number> = {};
    for (const r of list) byMethod[r.assignment ?? 'unknown'] = (byMethod[r.assignment ?? 'unknown'] ?? 0) + 1;
    return { protocolId: list[0].protocolId, group: list[0].assignedCondition!, participants: list.length, byMethod };
  }).sort((a, b) => a.protocolId.localeCompare(b.protocolId) || a.group.localeCompare(b.group));
}

/**
 * A protocol meant to balance its groups, but some sessions fell back to the hash stand-in (no
 * receiver or JATOS batch session answered): the groups may be uneven. `intended` is the
 * protocol's declared assignment where its file is known; otherwise a mix of balanced and hash
 * sessions is the evidence.
 */
export function assignmentWarnings(rows: readonly AssignmentRow[], designs: ReadonlyMap<string, Design>): string[] {
  return [...groupBy(rows, (r) => r.protocolId)].flatMap(([protocolId, list]) => {
    const count = (method: string) => list.reduce((n, r) => n + (r.byMethod[method] ?? 0), 0);
    const [hash, balanced, total] = [count('hash'), count('balanced'), list.reduce((n, r) => n + r.participants, 0)];
    const meant = designs.get(protocolId)?.assignment ?? (balanced > 0 ? 'balanced' : undefined);
    if (meant !== 'balanced' || hash === 0) return [];
    return [`${protocolId}: the protocol balances its groups, but ${hash} of ${total} sessions were assigned by the hash stand-in (no receiver or JATOS batch session answered), so the groups may be uneven.`];
  });
}

export interface DscqsTables {
  screening: ScreeningResult[];
  dmos: DmosRow[];
}

/** BT.500 screening of every observer, for the record; DMOS over the records given. */
export function dscqsTables(records: readonly TrialRecord[]): DscqsTables {
  const scores = differenceScores(records);
  return { screening: screenObservers(scores), dmos: dmosByCondition(scores) };
}

export interface RatingRow extends Summary {
  condition: string;
  method: string | null;
  cr: number | null;
}

export function ratingTable(records: readonly TrialRecord[]): RatingRow[] {
  const rated = testTrials(records).filter((r) => r.procedure === 'rating' && r.score !== null);
  return [...groupBy(rated, (r) => `${r.run ?? ''}|${r.condition ?? r.caseId}`)].map(([, list]) => {
    const crs = list.map((r) => r.cr).filter((c): c is number => c !== null);
    return {
      condition: (list[0].run !== null ? `${list[0].run}: ` : '') + (list[0].condition ?? list[0].caseId ?? ''),
      method: list[0].method,
      cr: crs.length > 0 ? crs.reduce((a, b) => a + b, 0) / crs.length : null,
      ...summarise(list.map((r) => r.score!)),
    };
  });
}

export interface MethodComparison {
  method: string;
  baseline: string;
  /** Rows are compared within a CR band (the thesis compares at equal compression ratio). */
  crBand: string;
  /** `paired` when at least two participants rated both methods in the band, else Welch over the participants' means. */
  kind: 'paired' | 'welch';
  test: TTest;
  /** Participants in the method and baseline samples. */
  n: [number, number];
}

/** Mean score per participant (session) for one method's rows. */
function participantMeans(rows: readonly TrialRecord[]): Map<string, number> {
  return new Map([...groupBy(rows, (r) => r.sessionKey)].map(([key, list]) => [key, mean(list.map((r) => r.score!))]));
}

/**
 * One-tailed t-tests "method scores higher than baseline" per CR band (bands of `bandWidth`,
 * e.g. 20–30:1), as in Tables 3.2–3.3, on each participant's mean score: one participant's
 * trials are not independent observations, so the participant is the unit of analysis.
 */
export function compareMethods(records: readonly TrialRecord[], baseline: string, bandWidth = 10): MethodComparison[] {
  const rated = testTrials(records).filter((r) => r.procedure === 'rating' && r.score !== null && r.method !== null && r.cr !== null);
  const band = (cr: number) => Math.floor(cr / bandWidth) * bandWidth;
  const out: MethodComparison[] = [];
  for (const [key, list] of groupBy(rated, (r) => String(band(r.cr!)))) {
    const base = participantMeans(list.filter((r) => r.method === baseline));
    for (const [method, rows] of groupBy(list.filter((r) => r.method !== baseline), (r) => r.method!)) {
      const scores = participantMeans(rows);
      const both = [...scores.keys()].filter((k) => base.has(k));
      const crBand = `${key}–${Number(key) + bandWidth}:1`;
      if (both.length >= 2) {
        out.push({ method, baseline, crBand, kind: 'paired', test: pairedTTest(both.map((k) => scores.get(k)!), both.map((k) => base.get(k)!)), n: [both.length, both.length] });
      } else if (scores.size >= 2 && base.size >= 2) {
        out.push({ method, baseline, crBand, kind: 'welch', test: welchTTest([...scores.values()], [...base.values()]), n: [scores.size, base.size] });
      }
    }
  }
  return out.sort((a, b) => a.crBand.localeCompare(b.crBand, undefined, { numeric: true }) || a.method.localeCompare(b.method));
}

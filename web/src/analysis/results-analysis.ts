/**
 * From exported trial rows to the tables of the results page: per-participant thresholds,
 * group statistics and psychometric fits per participant and pooled (2AFC), BT.500 screening
 * and DMOS per condition (DSCQS), mean scores per condition and one-tailed t-tests between
 * methods on per-participant means (side-by-side rating). Each takes the records to analyse;
 * the page calls them once with every participant and once without the excluded ones.
 */
import type { TrialRecord } from '../study/study-records.ts';
import { differenceScores, dmosByCondition, groupBy, screenObservers, type DmosRow, type ScreeningResult } from './dscqs-analysis.ts';
import { fitWithConfidence, type PsychometricFit } from './psychometric-fit.ts';
import { mean, pairedTTest, summarise, welchTTest, type Summary, type TTest } from './statistics.ts';

export interface ParticipantThreshold {
  sessionKey: string;
  participant: string;
  protocolId: string;
  /** Final estimate per track. */
  tracks: Record<string, number | null>;
  /** Mean over the tracks that have an estimate. */
  mean: number | null;
  catchCorrect: number;
  catchTotal: number;
}

const testTrials = (records: readonly TrialRecord[]) => records.filter((r) => r.block === 'test');

export function participantThresholds(records: readonly TrialRecord[]): ParticipantThreshold[] {
  const adaptive = records.filter((r) => r.procedure === 'staircase' || r.procedure === 'quest-plus');
  return [...groupBy(adaptive, (r) => r.sessionKey).values()].map((list) => {
    const tracks: Record<string, number | null> = {};
    for (const r of testTrials(list).sort((a, b) => a.sequence - b.sequence)) if (r.track !== null) tracks[r.track] = r.thresholdAfter;
    const values = Object.values(tracks).filter((v): v is number => v !== null);
    const catches = list.filter((r) => r.block === 'catch');
    return {
      sessionKey: list[0].sessionKey,
      participant: list[0].participant,
      protocolId: list[0].protocolId,
      tracks,
      mean: values.length > 0 ? values.reduce((a, b) => a + b, 0) / values.length : null,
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

export interface ParticipantFit {
  sessionKey: string;
  participant: string;
  trials: number;
  fit: PsychometricFit;
}

/** One fit per participant (session), their tracks pooled: how much observers differ, beside the pooled fit. */
export function participantFits(records: readonly TrialRecord[], bootstrap = 100): ParticipantFit[] {
  return [...groupBy(adaptiveTestTrials(records), (r) => r.sessionKey)].map(([sessionKey, list]) => ({
    sessionKey,
    participant: list[0].participant,
    trials: list.length,
    fit: pooledFit(list, bootstrap)!,
  }));
}

/** Group statistics of the thresholds, per track and over the participants' means. */
export function groupThresholds(rows: readonly ParticipantThreshold[]): { track: string; summary: Summary }[] {
  const tracks = [...new Set(rows.flatMap((r) => Object.keys(r.tracks)))].sort();
  const of = (values: (number | null)[]) => summarise(values.filter((v): v is number => v !== null));
  return [...tracks.map((track) => ({ track, summary: of(rows.map((r) => r.tracks[track] ?? null)) })), { track: 'all (participant means)', summary: of(rows.map((r) => r.mean)) }];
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

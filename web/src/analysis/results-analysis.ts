/**
 * From exported trial rows to the tables of the results page: per-participant thresholds and
 * group statistics (2AFC), DMOS per condition after screening (DSCQS), mean scores per
 * condition and one-tailed t-tests between methods (side-by-side rating).
 */
import type { TrialRecord } from '../study/study-records.ts';
import { dmosByCondition, groupBy, screenObservers, type DmosRow, type DifferenceScore, type ScreeningResult } from './dscqs-analysis.ts';
import { summarise, welchTTest, type Summary, type TTest } from './statistics.ts';

export interface ParticipantThreshold {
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
      participant: list[0].participant,
      protocolId: list[0].protocolId,
      tracks,
      mean: values.length > 0 ? values.reduce((a, b) => a + b, 0) / values.length : null,
      catchCorrect: catches.filter((r) => r.correct === true).length,
      catchTotal: catches.length,
    };
  });
}

/** Group statistics of the thresholds, per track and over the participants' means. */
export function groupThresholds(rows: readonly ParticipantThreshold[]): { track: string; summary: Summary }[] {
  const tracks = [...new Set(rows.flatMap((r) => Object.keys(r.tracks)))].sort();
  const of = (values: (number | null)[]) => summarise(values.filter((v): v is number => v !== null));
  return [...tracks.map((track) => ({ track, summary: of(rows.map((r) => r.tracks[track] ?? null)) })), { track: 'all (participant means)', summary: of(rows.map((r) => r.mean)) }];
}

export function differenceScores(records: readonly TrialRecord[]): DifferenceScore[] {
  return testTrials(records)
    .filter((r) => r.procedure === 'dscqs' && r.difference !== null)
    .map((r) => ({ participant: r.sessionKey, condition: r.condition ?? r.caseId ?? r.trial, difference: r.difference!, cr: r.cr }));
}

export interface DscqsTables {
  screening: ScreeningResult[];
  dmos: DmosRow[];
}

export function dscqsTables(records: readonly TrialRecord[]): DscqsTables {
  const scores = differenceScores(records);
  const screening = screenObservers(scores);
  const excluded = new Set(screening.filter((s) => s.rejected).map((s) => s.participant));
  return { screening, dmos: dmosByCondition(scores, excluded) };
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
  test: TTest;
  n: [number, number];
}

/**
 * One-tailed Welch t-tests "method scores higher than baseline" per CR band (bands of
 * `bandWidth`, e.g. 20–30:1), as in Tables 3.2–3.3.
 */
export function compareMethods(records: readonly TrialRecord[], baseline: string, bandWidth = 10): MethodComparison[] {
  const rated = testTrials(records).filter((r) => r.procedure === 'rating' && r.score !== null && r.method !== null && r.cr !== null);
  const band = (cr: number) => Math.floor(cr / bandWidth) * bandWidth;
  const out: MethodComparison[] = [];
  for (const [key, list] of groupBy(rated, (r) => String(band(r.cr!)))) {
    const base = list.filter((r) => r.method === baseline).map((r) => r.score!);
    for (const [method, rows] of groupBy(list.filter((r) => r.method !== baseline), (r) => r.method!)) {
      const scores = rows.map((r) => r.score!);
      if (scores.length < 2 || base.length < 2) continue;
      out.push({ method, baseline, crBand: `${key}–${Number(key) + bandWidth}:1`, test: welchTTest(scores, base), n: [scores.length, base.length] });
    }
  }
  return out.sort((a, b) => a.crBand.localeCompare(b.crBand, undefined, { numeric: true }) || a.method.localeCompare(b.method));
}

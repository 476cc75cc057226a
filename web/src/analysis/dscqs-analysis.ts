/**
 * DSCQS analysis per ITU-R BT.500: difference scores (reference − test) per trial, observer
 * screening (BT.500-14 Annex 1 §2.3.1, the β2 kurtosis test), then DMOS per condition with a
 * 95 % confidence interval. BT.500 writes the interval with 1.96·S/√N; with the 15–25
 * observers a lab study has, the Student-t quantile is the honest choice, so it is used here.
 */
import type { TrialRecord } from '../study/study-records.ts';
import { summarise, type Summary } from './statistics.ts';

export interface DifferenceScore {
  participant: string;
  condition: string;
  /** Score of the reference minus score of the test clip. */
  difference: number;
  cr: number | null;
}

/** The DSCQS test trials' difference scores, keyed by session (one participant of one protocol). */
export function differenceScores(records: readonly TrialRecord[]): DifferenceScore[] {
  return records
    .filter((r) => r.block === 'test' && r.procedure === 'dscqs' && r.difference !== null)
    .map((r) => ({ participant: r.sessionKey, condition: r.condition ?? r.caseId ?? r.trial, difference: r.difference!, cr: r.cr }));
}

export interface ScreeningResult {
  participant: string;
  /** Scores clearly above (P) / below (Q) the condition mean, out of `scores`. */
  above: number;
  below: number;
  scores: number;
  rejected: boolean;
}

export interface ScreeningOptions {
  /** BT.500: reject when (P + Q) / scores > 0.05 … */
  outlierFraction: number;
  /** … and |P − Q| / (P + Q) < 0.3. */
  asymmetry: number;
}

export const BT500_SCREENING: ScreeningOptions = { outlierFraction: 0.05, asymmetry: 0.3 };

/**
 * BT.500 observer screening: per condition, a score is an outlier if it is more than 2·SD
 * (normal, 2 ≤ β2 ≤ 4) or √20·SD (otherwise) from the condition mean. An observer is rejected
 * if more than 5 % of their scores are outliers and these are not mostly on one side
 * (|P − Q| / (P + Q) < 0.3).
 */
export function screenObservers(scores: readonly DifferenceScore[], options: ScreeningOptions = BT500_SCREENING): ScreeningResult[] {
  const byCondition = groupBy(scores, (s) => s.condition);
  const limits = new Map<string, { mean: number; limit: number }>();
  for (const [condition, list] of byCondition) {
    const values = list.map((s) => s.difference);
    const m = values.reduce((a, b) => a + b, 0) / values.length;
    const m2 = values.reduce((a, b) => a + (b - m) ** 2, 0) / values.length;
    const m4 = values.reduce((a, b) => a + (b - m) ** 4, 0) / values.length;
    const beta2 = m2 > 0 ? m4 / (m2 * m2) : 3;
    const sd = Math.sqrt(values.reduce((a, b) => a + (b - m) ** 2, 0) / Math.max(1, values.length - 1));
    limits.set(condition, { mean: m, limit: (beta2 >= 2 && beta2 <= 4 ? 2 : Math.sqrt(20)) * sd });
  }
  return [...groupBy(scores, (s) => s.participant)].map(([participant, list]) => {
    let above = 0;
    let below = 0;
    for (const s of list) {
      const { mean, limit } = limits.get(s.condition)!;
      if (s.difference >= mean + limit && limit > 0) above++;
      if (s.difference <= mean - limit && limit > 0) below++;
    }
    const outliers = above + below;
    const rejected = outliers / list.length > options.outlierFraction && Math.abs(above - below) / outliers < options.asymmetry;
    return { participant, above, below, scores: list.length, rejected };
  });
}

export interface DmosRow extends Summary {
  condition: string;
  /** Mean compression ratio of the condition's stimuli (for DMOS vs CR plots). */
  cr: number | null;
}

/** DMOS (mean difference score) per condition, from the observers that pass screening. */
export function dmosByCondition(scores: readonly DifferenceScore[], excluded: ReadonlySet<string> = new Set()): DmosRow[] {
  const kept = scores.filter((s) => !excluded.has(s.participant));
  return [...groupBy(kept, (s) => s.condition)].map(([condition, list]) => {
    const crs = list.map((s) => s.cr).filter((c): c is number => c !== null);
    return { condition, cr: crs.length > 0 ? crs.reduce((a, b) => a + b, 0) / crs.length : null, ...summarise(list.map((s) => s.difference)) };
  });
}

export function groupBy<T>(items: readonly T[], key: (item: T) => string): Map<string, T[]> {
  const out = new Map<string, T[]>();
  for (const item of items) {
    const k = key(item);
    const list = out.get(k);
    if (list === undefined) out.set(k, [item]);
    else list.push(item);
  }
  return out;
}

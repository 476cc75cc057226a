/**
 * The results page's tables and plots, drawn from the computations in this folder. Tables
 * are built with textContent; each can be downloaded as CSV.
 */
import uPlot from 'uplot';
import 'uplot/dist/uPlot.min.css';
import { probabilityCorrect } from '../study/psychometric.ts';
import { el } from '../study/dom.ts';
import { download } from '../site/download.ts';
import type { TrialRecord } from '../study/study-records.ts';
import { fitWithConfidence } from './psychometric-fit.ts';
import { compareMethods, dscqsTables, groupThresholds, participantThresholds, ratingTable } from './results-analysis.ts';

type Cell = string | number | null;

const fmt = (v: Cell, digits = 4): string => (v === null || (typeof v === 'number' && !Number.isFinite(v)) ? '' : typeof v === 'number' ? String(Number(v.toFixed(digits))) : v);

function csvOf(header: string[], rows: Cell[][]): string {
  const q = (c: string) => (/[",\n]/.test(c) ? `"${c.replace(/"/g, '""')}"` : c);
  return [header, ...rows.map((r) => r.map((c) => fmt(c, 6)))].map((r) => r.map(q).join(',')).join('\n') + '\n';
}

function table(document: Document, title: string, testId: string, header: string[], rows: Cell[][]): HTMLElement {
  const head = el(document, 'tr', {}, header.map((h) => el(document, 'th', { text: h })));
  const body = rows.map((r) => el(document, 'tr', {}, r.map((c) => el(document, 'td', { text: fmt(c) }))));
  const save = el(document, 'button', { text: 'CSV', testId: `${testId}-csv`, attrs: { type: 'button' } });
  save.addEventListener('click', () => download(document, `${testId}.csv`, csvOf(header, rows), 'text/csv'));
  return el(document, 'section', {}, [
    el(document, 'h2', { text: title }, [save]),
    el(document, 'table', { testId }, [el(document, 'thead', {}, [head]), el(document, 'tbody', {}, body)]),
  ]);
}

function plot(container: HTMLElement, title: string, series: { label: string; x: number[]; y: number[]; points?: boolean }[], xLabel: string, yLabel: string): void {
  // uPlot wants one shared x array: merge the x values and leave gaps where a series has none.
  const xs = [...new Set(series.flatMap((s) => s.x))].sort((a, b) => a - b);
  const data: (number | null)[][] = [xs];
  for (const s of series) {
    const byX = new Map(s.x.map((x, i) => [x, s.y[i]]));
    data.push(xs.map((x) => byX.get(x) ?? null));
  }
  const palette = ['#5b8def', '#f08a3c', '#5bd18b', '#d15bd1', '#e8d25b', '#5bd1d1', '#ff6b6b'];
  new uPlot(
    {
      title,
      width: 640,
      height: 300,
      scales: { x: { time: false } },
      axes: [{ label: xLabel, stroke: '#c9ced8' }, { label: yLabel, stroke: '#c9ced8' }],
      series: [{}, ...series.map((s, i) => ({ label: s.label, stroke: palette[i % palette.length], spanGaps: true, points: { show: s.points ?? true }, width: s.points ? 0 : 1.5 }))],
    },
    data as uPlot.AlignedData,
    container,
  );
}

export function renderAnalysis(document: Document, output: HTMLElement, records: readonly TrialRecord[]): void {
  output.replaceChildren();
  const thresholds = participantThresholds(records);
  if (thresholds.length > 0) {
    const tracks = [...new Set(thresholds.flatMap((t) => Object.keys(t.tracks)))].sort();
    output.append(table(document, 'Thresholds per participant', 'table-thresholds', ['participant', 'protocol', ...tracks, 'mean', 'catch correct'],
      thresholds.map((t) => [t.participant, t.protocolId, ...tracks.map((k) => t.tracks[k] ?? null), t.mean, t.catchTotal > 0 ? `${t.catchCorrect}/${t.catchTotal}` : ''])));
    output.append(table(document, 'Group thresholds', 'table-group-thresholds', ['track', 'n', 'mean', 'SD', '95 % CI ±'],
      groupThresholds(thresholds).map((g) => [g.track, g.summary.n, g.summary.mean, g.summary.sd, g.summary.ci95])));

    const adaptive = records.filter((r) => r.block === 'test' && r.track !== null);
    const fitted = fitWithConfidence(adaptive.map((r) => ({ level: r.level, correct: r.correct === true })), {
      shape: 'weibull', guess: 0.5, lapse: 0.02, targetProbability: 0.7071, bootstrap: 200, seed: 'results',
    });
    output.append(table(document, 'Psychometric fit (pooled, Weibull, γ 0.5, λ 0.02)', 'table-psychometric', ['threshold', 'threshold 95 % CI', 'slope', 'level at 70.7 %', '95 % CI'],
      [[fitted.fit.threshold, `${fmt(fitted.thresholdCi[0])}–${fmt(fitted.thresholdCi[1])}`, fitted.fit.slope, fitted.targetLevel, `${fmt(fitted.targetLevelCi[0])}–${fmt(fitted.targetLevelCi[1])}`]]));
    const levels = [...new Set(adaptive.map((r) => r.level))].sort((a, b) => a - b);
    const curve = levels.length > 1 ? Array.from({ length: 60 }, (_, i) => levels[0] + ((levels.at(-1)! - levels[0]) * i) / 59) : levels;
    const plots = el(document, 'div');
    output.append(plots);
    plot(plots, 'Proportion correct vs level', [
      { label: 'observed', x: levels, y: levels.map((l) => { const at = adaptive.filter((r) => r.level === l); return at.filter((r) => r.correct).length / at.length; }) },
      { label: 'fit', x: curve, y: curve.map((l) => probabilityCorrect(fitted.fit, l)), points: false },
    ], 'level', 'P(correct)');
    const tracksPlot = el(document, 'div');
    output.append(tracksPlot);
    const series = [...new Set(adaptive.map((r) => `${r.participant}/${r.track}`))].slice(0, 12).map((key) => {
      const rows = adaptive.filter((r) => `${r.participant}/${r.track}` === key);
      return { label: key, x: rows.map((_, i) => i + 1), y: rows.map((r) => r.level) };
    });
    plot(tracksPlot, 'Staircase tracks', series, 'trial of the track', 'level');
  }

  const dscqs = dscqsTables(records);
  if (dscqs.dmos.length > 0) {
    output.append(table(document, 'DMOS per condition (after BT.500 screening)', 'table-dmos', ['condition', 'CR', 'n', 'DMOS', 'SD', '95 % CI ±'],
      dscqs.dmos.map((d) => [d.condition, d.cr, d.n, d.mean, d.sd, d.ci95])));
    output.append(table(document, 'Observer screening (BT.500)', 'table-screening', ['session', 'above', 'below', 'rejected'],
      dscqs.screening.map((s) => [s.participant, s.above, s.below, s.rejected ? 'yes' : 'no'])));
    const withCr = dscqs.dmos.filter((d) => d.cr !== null);
    if (withCr.length > 0) {
      const dmosPlot = el(document, 'div');
      output.append(dmosPlot);
      const clips = [...new Set(records.filter((r) => r.procedure === 'dscqs' && r.block === 'test').map((r) => r.clip))];
      plot(dmosPlot, 'DMOS vs compression ratio (cf. thesis Fig. 6.7)', clips.map((clip) => {
        const conditions = new Set(records.filter((r) => r.clip === clip).map((r) => r.condition));
        const rows = withCr.filter((d) => conditions.has(d.condition)).sort((a, b) => a.cr! - b.cr!);
        return { label: clip, x: rows.map((d) => d.cr!), y: rows.map((d) => d.mean) };
      }), 'CR', 'DMOS');
    }
  }

  const ratings = ratingTable(records);
  if (ratings.length > 0) {
    output.append(table(document, 'Mean score per condition', 'table-ratings', ['condition', 'method', 'CR', 'n', 'mean', 'SD', '95 % CI ±'],
      ratings.map((r) => [r.condition, r.method, r.cr, r.n, r.mean, r.sd, r.ci95])));
    const methods = [...new Set(ratings.map((r) => r.method).filter((m): m is string => m !== null))];
    const baseline = methods.includes('uniform') ? 'uniform' : methods[0];
    if (baseline !== undefined) {
      output.append(table(document, `One-tailed t-tests against "${baseline}" (cf. Tables 3.2–3.3)`, 'table-ttests', ['CR band', 'method', 'n', 'mean difference', 't', 'df', 'p (one-tailed)'],
        compareMethods(records, baseline).map((c) => [c.crBand, c.method, `${c.n[0]} vs ${c.n[1]}`, c.test.meanDifference, c.test.t, c.test.df, c.test.pGreater])));
    }
  }
  if (output.childElementCount === 0) output.append(el(document, 'p', { className: 'muted', text: 'No test trials in what was loaded.' }));
}

/**
 * The results page's building blocks: tables built with textContent (each downloadable as
 * CSV), uPlot line plots, and the side-by-side layout every analysis is shown in (all
 * participants | after the protocol's exclusion rules).
 */
import uPlot from 'uplot';
import 'uplot/dist/uPlot.min.css';
import { el } from '../study/dom.ts';
import { download } from '../site/download.ts';

export type Cell = string | number | null;

export const fmt = (v: Cell, digits = 4): string => (v === null || (typeof v === 'number' && !Number.isFinite(v)) ? '' : typeof v === 'number' ? String(Number(v.toFixed(digits))) : v);

export const range = (ci: readonly [number, number]): string => `${fmt(ci[0])}–${fmt(ci[1])}`;

function csvOf(header: string[], rows: Cell[][]): string {
  const q = (c: string) => (/[",\n]/.test(c) ? `"${c.replace(/"/g, '""')}"` : c);
  return [header, ...rows.map((r) => r.map((c) => fmt(c, 6)))].map((r) => r.map(q).join(',')).join('\n') + '\n';
}

export function table(document: Document, title: string, testId: string, header: string[], rows: Cell[][]): HTMLElement {
  const head = el(document, 'tr', {}, header.map((h) => el(document, 'th', { text: h })));
  const body = rows.map((r) => el(document, 'tr', {}, r.map((c) => el(document, 'td', { text: fmt(c) }))));
  const save = el(document, 'button', { text: 'CSV', testId: `${testId}-csv`, attrs: { type: 'button' } });
  save.addEventListener('click', () => download(document, `${testId}.csv`, csvOf(header, rows), 'text/csv'));
  return el(document, 'section', {}, [
    el(document, 'h2', { text: title }, [save]),
    el(document, 'table', { testId }, [el(document, 'thead', {}, [head]), el(document, 'tbody', {}, body)]),
  ]);
}

export const ALL = 'all';
export const KEPT = 'after exclusion';

/**
 * Rows of one analysis run twice, joined by key: the fixed cells, then the measured cells of
 * the analysis with every participant, then of the one without the excluded (blank where a
 * row has no counterpart, e.g. a condition only excluded participants saw).
 */
export function sideBySide<T>(
  all: readonly T[],
  kept: readonly T[],
  key: (row: T) => string,
  fixed: (row: T) => Cell[],
  measured: { header: string[]; cells: (row: T) => Cell[] },
): { header: (fixedHeader: string[]) => string[]; rows: Cell[][] } {
  const keptByKey = new Map(kept.map((r) => [key(r), r]));
  const allKeys = new Set(all.map(key));
  const blank = measured.header.map(() => null);
  const rows = [
    ...all.map((r) => {
      const k = keptByKey.get(key(r));
      return [...fixed(r), ...measured.cells(r), ...(k === undefined ? blank : measured.cells(k))];
    }),
    ...kept.filter((r) => !allKeys.has(key(r))).map((r) => [...fixed(r), ...blank, ...measured.cells(r)]),
  ];
  const header = (fixedHeader: string[]) => [...fixedHeader, ...measured.header.map((h) => `${h} (${ALL})`), ...measured.header.map((h) => `${h} (${KEPT})`)];
  return { header, rows };
}

export interface Series {
  label: string;
  x: number[];
  y: number[];
  points?: boolean;
}

export function plot(container: HTMLElement, title: string, series: Series[], xLabel: string, yLabel: string): void {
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

/**
 * The playground's charts (uPlot): CR against the knob for the current codec (thesis Fig. 5.2),
 * mean joint error against CR for every swept codec, and per-joint error bars of the current
 * decoded motion. Thin over data: each `show…` call replaces the chart.
 */
import uPlot from 'uplot';
import 'uplot/dist/uPlot.min.css';
import type { CodecSweep } from './rd-sweep.ts';

export const SERIES_COLORS = ['#f08a3c', '#5b8def', '#5fd38d', '#d46fe0', '#e6d15a', '#ff6b6b'];
export const AXIS_STYLE = { stroke: '#9aa3b2', grid: { stroke: '#2b2f38' }, ticks: { stroke: '#2b2f38' } };

export interface JointErrorBar {
  joint: string;
  meanCm: number;
  maxCm: number;
}

export class ChartSlot {
  private chart: uPlot | undefined;

  constructor(private readonly container: HTMLElement) {}

  replace(options: Omit<uPlot.Options, 'width' | 'height'>, data: uPlot.AlignedData): void {
    this.chart?.destroy();
    this.container.replaceChildren();
    const width = Math.max(this.container.clientWidth, 280);
    this.chart = new uPlot({ ...options, width, height: 220 }, data, this.container);
  }

  /** Removes the chart (its clip or codec is gone). */
  clear(): void {
    this.chart?.destroy();
    this.chart = undefined;
    this.container.replaceChildren();
  }

  resize(): void {
    if (this.chart) this.chart.setSize({ width: Math.max(this.container.clientWidth, 280), height: 220 });
  }
}

/** CR vs knob of one codec's sweep. */
export function showCrVsKnob(slot: ChartSlot, sweep: CodecSweep, logKnob: boolean): void {
  const points = [...sweep.points].sort((a, b) => a.knob - b.knob);
  slot.replace(
    {
      title: `${sweep.codec}: compression ratio vs ${sweep.knob}`,
      scales: { x: { time: false, distr: logKnob ? 3 : 1 }, y: { distr: 3 } },
      axes: [
        { ...AXIS_STYLE, label: sweep.knob },
        { ...AXIS_STYLE, label: 'CR (log)' },
      ],
      series: [{ label: sweep.knob }, { label: 'CR', stroke: SERIES_COLORS[0], width: 2, points: { show: true } }],
    },
    [points.map((p) => p.knob), points.map((p) => p.cr)],
  );
}

/** Errors below this are drawn at it on the log axis (lossless is exactly 0). */
const ERROR_FLOOR_CM = 0.001;

/** Mean joint error vs CR of every codec swept; x values are merged, gaps left open. */
export function showErrorVsCr(slot: ChartSlot, sweeps: readonly CodecSweep[]): void {
  const crs = [...new Set(sweeps.flatMap((s) => s.points.map((p) => p.cr)))].sort((a, b) => a - b);
  const columns = sweeps.map((s) => {
    const byCr = new Map(s.points.map((p) => [p.cr, Math.max(p.errMeanCm, ERROR_FLOOR_CM)]));
    return crs.map((cr) => byCr.get(cr) ?? null);
  });
  slot.replace(
    {
      title: `Mean joint error vs CR (0 drawn at ${ERROR_FLOOR_CM})`,
      scales: { x: { time: false, distr: 3 }, y: { distr: 3 } },
      axes: [
        { ...AXIS_STYLE, label: 'CR (log)' },
        { ...AXIS_STYLE, label: 'mean error, cm (log)' },
      ],
      series: [
        { label: 'CR' },
        ...sweeps.map((s, i) => ({
          label: s.codec,
          stroke: SERIES_COLORS[i % SERIES_COLORS.length],
          width: 2,
          spanGaps: true,
          points: { show: true },
        })),
      ],
    },
    [crs, ...columns],
  );
}

/** Bars drawn at x = 0, 1, 2, …, one per label. */
export const barPaths = (): uPlot.Series.PathBuilder | undefined => uPlot.paths.bars?.({ size: [0.7, 40] });

/** An x axis naming each bar (labels rotated to fit many joints). */
export function labelledBarAxis(labels: readonly string[]): uPlot.Axis {
  return {
    ...AXIS_STYLE,
    splits: () => labels.map((_, i) => i),
    values: (_u, ticks) => ticks.map((t) => labels[t] ?? ''),
    rotate: -90,
    size: 80,
    gap: 2,
    font: '10px system-ui',
  };
}

/** Mean and max position error of each joint. */
export function showJointErrors(slot: ChartSlot, bars: readonly JointErrorBar[]): void {
  const index = bars.map((_, i) => i);
  const paths = barPaths();
  slot.replace(
    {
      title: 'Per-joint position error',
      scales: { x: { time: false } },
      axes: [labelledBarAxis(bars.map((b) => b.joint)), { ...AXIS_STYLE, label: 'cm' }],
      series: [
        { label: 'joint', value: (_u, v) => bars[v]?.joint ?? '' },
        { label: 'max', fill: '#f08a3c55', stroke: '#f08a3c', paths },
        { label: 'mean', fill: '#5b8defcc', stroke: '#5b8def', paths },
      ],
    },
    [index, bars.map((b) => b.maxCm), bars.map((b) => b.meanCm)],
  );
}

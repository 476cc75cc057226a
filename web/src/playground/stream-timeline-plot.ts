/**
 * The streaming view's timeline (uPlot): one bar per segment at its time in the clip, grey for
 * the whole packet and coloured over it by what the link did with the bytes sent, with the
 * error of the segment's frames as played on a second axis.
 */
import uPlot from 'uplot';
import type { StreamSegment } from '../codec/codec-protocol.ts';
import type { PacketStatus } from './link-simulation.ts';
import type { ChartSlot } from './rd-plots.ts';

const AXIS_STYLE = { stroke: '#9aa3b2', grid: { stroke: '#2b2f38' }, ticks: { stroke: '#2b2f38' } };
const STATUS_COLORS: Record<PacketStatus, string> = {
  delivered: '#5fd38d',
  truncated: '#e6d15a',
  late: '#ff6b6b',
  lost: '#d46fe0',
};
const STATUS_LABELS: Record<PacketStatus, string> = {
  delivered: 'delivered',
  truncated: 'cut to fit',
  late: 'late (skipped: whole size)',
  lost: 'lost',
};

/** A line over the timeline at the clip time on screen, so a frozen pose can be matched to its packet. */
export interface TimelinePlayhead {
  show(timeS: number): void;
}

export function showStreamTimeline(slot: ChartSlot, segments: readonly StreamSegment[], fps: number): TimelinePlayhead {
  let chart: uPlot | undefined;
  const line = document.createElement('div');
  line.style.cssText = 'position:absolute;top:0;bottom:0;width:2px;background:#ffffffaa;pointer-events:none';
  const bars = uPlot.paths.bars!({ size: [0.8, 80] });
  const thin = uPlot.paths.bars!({ size: [0.5, 50] });
  const x = segments.map((s) => (s.firstFrame + s.frameCount / 2) / fps);
  const statuses = Object.keys(STATUS_COLORS) as PacketStatus[];
  const end = segments.reduce((t, s) => Math.max(t, (s.firstFrame + s.frameCount) / fps), 0);
  slot.replace(
    {
      title: 'Packets: bytes per segment and the error as played',
      plugins: [
        {
          hooks: {
            ready: (u: uPlot) => {
              chart = u;
              u.over.append(line);
            },
          },
        },
      ],
      scales: { x: { time: false, range: [0, Math.max(end, 0.1)] }, bytes: { range: (_u, _min, max) => [0, max * 1.05] }, cm: {} },
      axes: [
        { ...AXIS_STYLE, label: 'clip time, s' },
        { ...AXIS_STYLE, scale: 'bytes', label: 'bytes' },
        { ...AXIS_STYLE, scale: 'cm', side: 1, label: 'mean error, cm', grid: { show: false } },
      ],
      series: [
        { label: 's' },
        { label: 'whole packet', scale: 'bytes', paths: bars, fill: '#3a3f4b', stroke: '#3a3f4b', points: { show: false } },
        ...statuses.map((status) => ({
          label: STATUS_LABELS[status],
          scale: 'bytes',
          paths: thin,
          fill: STATUS_COLORS[status],
          stroke: STATUS_COLORS[status],
          points: { show: false },
        })),
        { label: 'error', scale: 'cm', stroke: '#5b8def', width: 2, points: { show: true } },
      ],
    },
    [
      x,
      segments.map((s) => s.fullBytes),
      ...statuses.map((status) =>
        segments.map((s) => (s.status !== status ? null : s.sentBytes > 0 ? s.sentBytes : s.fullBytes)),
      ),
      segments.map((s) => s.errMeanCm),
    ],
  );
  return {
    show: (timeS) => {
      if (chart !== undefined) line.style.left = `${chart.valToPos(timeS, 'x')}px`;
    },
  };
}

/**
 * SPIHT bit allocation (thesis ch. 6): the bits a `spiht` stream actually spends on each joint
 * or channel — read back from the stream by the codec (`spihtBitAllocation` decodes it and
 * counts which channel every bit describes), not the planned shares — as kbit/s of motion per
 * bar, coloured by body part. Redrawn for the stream of every knob position.
 */
import type { CodecClient } from '../codec/codec-client.ts';
import { StaleRequestError } from '../codec/codec-client.ts';
import type { BitAllocation } from '../codec/codec-protocol.ts';
import type { Panel } from './panel.ts';
import { AXIS_STYLE, ChartSlot, SERIES_COLORS, barPaths, labelledBarAxis } from './rd-plots.ts';

export type AllocationGrouping = 'joint' | 'channel';

/** Body parts in legend order, as the codec names them. */
export const BODY_PARTS = ['legs', 'arms', 'torso', 'head'] as const;

export interface AllocationBars {
  labels: string[];
  /** Body part of each bar. */
  parts: string[];
  kbps: number[];
}

/** The allocation per joint or per channel, in kbit/s of motion (bits over the clip's duration). */
export function allocationBars(allocation: BitAllocation, by: AllocationGrouping): AllocationBars {
  const seconds = allocation.frames / allocation.frame_rate;
  const kbps = (bits: number): number => (seconds > 0 ? bits / seconds / 1000 : 0);
  if (by === 'joint') {
    const { joints } = allocation;
    return { labels: joints.map((j) => j.name), parts: joints.map((j) => j.part), kbps: joints.map((j) => kbps(j.bits)) };
  }
  const partOf = new Map(allocation.joints.map((j) => [j.joint, j.part]));
  const { channels } = allocation;
  return {
    labels: channels.map((c) => c.name),
    parts: channels.map((c) => partOf.get(c.joint) ?? 'torso'),
    kbps: channels.map((c) => kbps(c.bits)),
  };
}

/** Where the rest of the stream went, in bytes, for the line under the chart. */
export function allocationSummary(allocation: BitAllocation): string {
  const channelBits = allocation.channels.reduce((sum, c) => sum + c.bits, 0);
  const bytes = (bits: number): string => `${Math.round(bits / 8).toLocaleString('en')} B`;
  const container = allocation.stream_bytes - allocation.payload_bytes;
  return (
    `${bytes(channelBits)} on channels · ${bytes(allocation.side_bits)} shared side information · ` +
    `${bytes(allocation.unused_bits)} unused · ${container.toLocaleString('en')} B container (header, skeleton, index) ` +
    `of ${allocation.stream_bytes.toLocaleString('en')} B, over ${allocation.segments} segments. Spent bits, read back from the stream.`
  );
}

export function showBitAllocation(slot: ChartSlot, bars: AllocationBars, title: string): void {
  const index = bars.labels.map((_, i) => i);
  const paths = barPaths();
  slot.replace(
    {
      title,
      scales: { x: { time: false } },
      axes: [labelledBarAxis(bars.labels), { ...AXIS_STYLE, label: 'kbit/s' }],
      series: [
        { label: 'joint', value: (_u, v) => bars.labels[v] ?? '' },
        ...BODY_PARTS.map((part, i) => ({
          label: part,
          fill: `${SERIES_COLORS[i]}cc`,
          stroke: SERIES_COLORS[i],
          paths,
          points: { show: false },
          value: (_u: unknown, v: number | null) => (v === null ? '–' : v.toFixed(3)),
        })),
      ],
    },
    [index, ...BODY_PARTS.map((part) => bars.kbps.map((v, i) => (bars.parts[i] === part ? v : null)))],
  );
}

export interface AllocationElements {
  grouping: HTMLSelectElement;
  plot: HTMLElement;
  note: HTMLElement;
}

/** The panel: asks the worker for the allocation of each new `spiht` stream and draws it. */
export class AllocationPanel implements Panel {
  private readonly slot: ChartSlot;
  private shown: { allocation: BitAllocation; label: string } | undefined;

  constructor(
    private readonly elements: AllocationElements,
    private readonly client: CodecClient,
  ) {
    this.slot = new ChartSlot(elements.plot);
    elements.grouping.addEventListener('change', () => this.draw());
  }

  /** The allocation of `stream` (a `spiht` stream), described as `label` (codec and knob). */
  async show(stream: Uint8Array, label: string): Promise<void> {
    let allocation: BitAllocation;
    try {
      allocation = await this.client.call({ kind: 'bitAllocation', stream: stream.slice() }, 'allocation');
    } catch (error) {
      if (error instanceof StaleRequestError) return;
      throw error;
    }
    this.shown = { allocation, label };
    this.draw();
  }

  /** No `spiht` stream to show: says why. */
  clear(message: string): void {
    this.shown = undefined;
    this.slot.clear();
    this.elements.note.textContent = message;
  }

  /** The allocation shown belongs to the previous clip; this clip's follows its encode. */
  setClip(): void {
    this.clear('The bit allocation follows the spiht encode of this clip.');
  }

  resize(): void {
    this.slot.resize();
  }

  dispose(): void {
    this.slot.clear();
  }

  private draw(): void {
    if (this.shown === undefined) return;
    const by = this.elements.grouping.value === 'channel' ? 'channel' : 'joint';
    const { allocation, label } = this.shown;
    showBitAllocation(this.slot, allocationBars(allocation, by), `${label}: bits spent per ${by}`);
    this.elements.note.textContent = allocationSummary(allocation);
  }
}

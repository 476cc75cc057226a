/**
 * Presentation timing from requestAnimationFrame: the refresh rate (median frame interval)
 * and frames that took clearly longer than one refresh (dropped). Logged with every trial so
 * an analysis can exclude trials that did not play smoothly.
 */
import type { FrameTiming } from './study-records.ts';

/** A frame counts as dropped when it took more than 1.5 refresh intervals. */
const DROP_FACTOR = 1.5;

export function summariseFrameTimes(timestampsMs: readonly number[]): FrameTiming {
  const intervals: number[] = [];
  for (let i = 1; i < timestampsMs.length; i++) intervals.push(timestampsMs[i] - timestampsMs[i - 1]);
  const presentationMs = timestampsMs.length > 1 ? timestampsMs[timestampsMs.length - 1] - timestampsMs[0] : 0;
  if (intervals.length === 0) return { refreshHz: null, frames: timestampsMs.length, droppedFrames: 0, longestFrameMs: null, presentationMs };
  const sorted = intervals.slice().sort((a, b) => a - b);
  const median = sorted[Math.floor(sorted.length / 2)];
  // Each over-long interval hides round(interval / median) − 1 refreshes that showed nothing new.
  const droppedFrames = intervals.filter((d) => d > DROP_FACTOR * median).reduce((n, d) => n + Math.round(d / median) - 1, 0);
  return {
    refreshHz: median > 0 ? Math.round((1000 / median) * 10) / 10 : null,
    frames: timestampsMs.length,
    droppedFrames,
    longestFrameMs: Math.round(sorted[sorted.length - 1] * 10) / 10,
    presentationMs,
  };
}

/** Records rAF timestamps from start() until stop(). */
export class FrameTimer {
  private stamps: number[] = [];
  private handle = 0;

  start(): void {
    this.stop();
    this.stamps = [];
    const tick = (t: number) => {
      this.stamps.push(t);
      this.handle = requestAnimationFrame(tick);
    };
    this.handle = requestAnimationFrame(tick);
  }

  stop(): FrameTiming {
    cancelAnimationFrame(this.handle);
    return summariseFrameTimes(this.stamps);
  }
}

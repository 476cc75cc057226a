/**
 * Slider-to-picture latency: from the input event that asked for a knob value to the end of
 * the first render showing the motion decoded at that value. Superseded requests never reach
 * the screen, so each sample belongs to the newest knob position.
 */
export interface LatencySummary {
  count: number;
  lastMs: number;
  medianMs: number;
  maxMs: number;
}

const KEPT_SAMPLES = 50;

export class LatencyMeter {
  private readonly samples: number[] = [];

  record(ms: number): void {
    this.samples.push(ms);
    if (this.samples.length > KEPT_SAMPLES) this.samples.shift();
  }

  reset(): void {
    this.samples.length = 0;
  }

  summary(): LatencySummary | undefined {
    if (this.samples.length === 0) return undefined;
    const sorted = [...this.samples].sort((a, b) => a - b);
    return {
      count: sorted.length,
      lastMs: this.samples[this.samples.length - 1],
      medianMs: sorted[Math.floor(sorted.length / 2)],
      maxMs: sorted[sorted.length - 1],
    };
  }
}

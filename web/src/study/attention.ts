/**
 * Where the participant's attention was during each trial: fullscreen exits, window blurs and
 * hidden-page spells, counted and timed from the trial's presentation to its answer, so an
 * exclusion rule (or the researcher) can tell which answers were given while looking
 * elsewhere. One monitor per page; it listens for the page's whole life.
 */
import type { TrialAttention } from './study-records.ts';

export class AttentionMonitor {
  private counts: TrialAttention = zero();
  /** Since when the window has been away (blurred or hidden), or null while it is in front. */
  private awaySince: number | null = null;
  private pausedSince: number | null = null;
  private readonly exitListeners = new Set<() => void>();
  private readonly returnListeners = new Set<() => void>();

  constructor(private readonly document: Document, private readonly now: () => number = () => performance.now()) {
    const win = document.defaultView!;
    win.addEventListener('blur', () => {
      this.counts.blurs++;
      this.goAway();
    });
    win.addEventListener('focus', () => this.comeBack());
    document.addEventListener('visibilitychange', () => {
      if (document.visibilityState === 'hidden') {
        this.counts.hiddenCount++;
        this.goAway();
      } else if (document.hasFocus()) {
        this.comeBack();
      }
    });
    document.addEventListener('fullscreenchange', () => {
      if (document.fullscreenElement === null) {
        this.counts.fullscreenExits++;
        for (const listener of this.exitListeners) listener();
      } else {
        for (const listener of this.returnListeners) listener();
      }
    });
  }

  get fullscreen(): boolean {
    return this.document.fullscreenElement !== null;
  }

  /** Starts counting afresh for the next trial. */
  reset(): void {
    this.counts = zero();
    this.awaySince = this.awaySince === null ? null : this.now();
    this.pausedSince = this.pausedSince === null ? null : this.now();
  }

  /** The counts since `reset`, with an away or paused spell still running counted up to now. */
  current(): TrialAttention {
    const now = this.now();
    return {
      ...this.counts,
      awayMs: Math.round(this.counts.awayMs + (this.awaySince === null ? 0 : now - this.awaySince)),
      pausedMs: Math.round(this.counts.pausedMs + (this.pausedSince === null ? 0 : now - this.pausedSince)),
    };
  }

  /** The study shows its pause screen from now (`true`) or goes on (`false`). */
  setPaused(paused: boolean): void {
    if (paused && this.pausedSince === null) this.pausedSince = this.now();
    if (!paused && this.pausedSince !== null) {
      this.counts.pausedMs += this.now() - this.pausedSince;
      this.pausedSince = null;
    }
  }

  onFullscreenExit(listener: () => void): () => void {
    this.exitListeners.add(listener);
    return () => this.exitListeners.delete(listener);
  }

  onFullscreenReturn(listener: () => void): () => void {
    this.returnListeners.add(listener);
    return () => this.returnListeners.delete(listener);
  }

  private goAway(): void {
    this.awaySince ??= this.now();
  }

  private comeBack(): void {
    if (this.awaySince === null) return;
    this.counts.awayMs += this.now() - this.awaySince;
    this.awaySince = null;
  }
}

function zero(): TrialAttention {
  return { fullscreenExits: 0, blurs: 0, hiddenCount: 0, awayMs: 0, pausedMs: 0 };
}

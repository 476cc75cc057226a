/** One clock for every character on screen, so original and decoded stay frame-locked. */
export class PlaybackClock {
  private playing = true;
  private startedAtMs = performance.now();
  private pausedAtSeconds = 0;

  get isPlaying(): boolean {
    return this.playing;
  }

  seconds(): number {
    return this.playing ? (performance.now() - this.startedAtMs) / 1000 : this.pausedAtSeconds;
  }

  /** Frame to show for a clip of `frameCount` frames at `fps`, looping. */
  frame(fps: number, frameCount: number): number {
    if (frameCount <= 0 || !(fps > 0)) return 0;
    return Math.floor(this.seconds() * fps) % frameCount;
  }

  toggle(): void {
    if (this.playing) {
      this.pausedAtSeconds = this.seconds();
    } else {
      this.startedAtMs = performance.now() - this.pausedAtSeconds * 1000;
    }
    this.playing = !this.playing;
  }

  restart(): void {
    this.startedAtMs = performance.now();
    this.pausedAtSeconds = 0;
  }
}

/**
 * One clock for every character on screen, so original and decoded stay frame-locked. Time is
 * "motion seconds": wall time scaled by `speed`, so changing speed never jumps the picture.
 */
export class PlaybackClock {
  private playing = true;
  private startedAtMs = performance.now();
  private pausedAtSeconds = 0;
  private rate = 1;
  /** Wrap to the first frame after the last; otherwise hold the last frame. */
  loop = true;

  get isPlaying(): boolean {
    return this.playing;
  }

  get speed(): number {
    return this.rate;
  }

  /** Playback rate (1 = real time); keeps the current position. */
  set speed(rate: number) {
    if (!(rate > 0) || !Number.isFinite(rate)) return;
    const now = this.seconds();
    this.rate = rate;
    this.seek(now);
  }

  seconds(): number {
    return this.playing ? ((performance.now() - this.startedAtMs) / 1000) * this.rate : this.pausedAtSeconds;
  }

  /** Frame to show for a clip of `frameCount` frames at `fps` (looping or held at the end). */
  frame(fps: number, frameCount: number): number {
    if (frameCount <= 0 || !(fps > 0)) return 0;
    const frame = Math.floor(this.seconds() * fps + 1e-6);
    if (this.loop) return ((frame % frameCount) + frameCount) % frameCount;
    return Math.min(Math.max(frame, 0), frameCount - 1);
  }

  /** Jump to a time; playing continues from there. */
  seek(seconds: number): void {
    if (this.playing) this.startedAtMs = performance.now() - (seconds / this.rate) * 1000;
    else this.pausedAtSeconds = seconds;
  }

  /** Jump to the start of a frame (exact: `frame()` returns it until the clock moves on). */
  seekFrame(frame: number, fps: number): void {
    this.seek(frame / fps);
  }

  toggle(): void {
    if (this.playing) this.pause();
    else this.play();
  }

  play(): void {
    if (this.playing) return;
    this.startedAtMs = performance.now() - (this.pausedAtSeconds / this.rate) * 1000;
    this.playing = true;
  }

  pause(): void {
    if (!this.playing) return;
    this.pausedAtSeconds = this.seconds();
    this.playing = false;
  }

  restart(): void {
    this.startedAtMs = performance.now();
    this.pausedAtSeconds = 0;
  }
}

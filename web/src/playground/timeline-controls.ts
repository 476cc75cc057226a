/**
 * Playback controls over the view's one clock: play/pause, frame stepping, a scrubber, speed
 * and loop, plus keyboard shortcuts. The clock stays the only owner of "which frame".
 */
import type { PlaybackClock } from '../viewer/playback-clock.ts';

export interface TimelineElements {
  playPause: HTMLButtonElement;
  stepBack: HTMLButtonElement;
  stepForward: HTMLButtonElement;
  scrubber: HTMLInputElement;
  readout: HTMLOutputElement;
  speed: HTMLSelectElement;
  loop: HTMLInputElement;
}

/** What the timeline needs to know about the clip on screen. */
export interface TimelineTarget {
  readonly clock: PlaybackClock;
  readonly frameCount: number;
  readonly fps: number;
  currentFrame(): number;
}

/** Extra single-key shortcuts the page adds (lower-case key → action). */
export type Shortcuts = Record<string, () => void>;

export class TimelineControls {
  private dragging = false;
  private shownFrame = -1;

  constructor(
    private readonly ui: TimelineElements,
    private readonly target: TimelineTarget,
    shortcuts: Shortcuts,
  ) {
    ui.playPause.addEventListener('click', () => this.togglePlay());
    ui.stepBack.addEventListener('click', () => this.step(-1));
    ui.stepForward.addEventListener('click', () => this.step(1));
    ui.scrubber.addEventListener('pointerdown', () => (this.dragging = true));
    ui.scrubber.addEventListener('pointerup', () => (this.dragging = false));
    ui.scrubber.addEventListener('input', () => this.seek(Number(ui.scrubber.value)));
    ui.speed.addEventListener('change', () => (target.clock.speed = Number(ui.speed.value)));
    ui.loop.addEventListener('change', () => (target.clock.loop = ui.loop.checked));
    document.addEventListener('keydown', (event) => {
      if (event.ctrlKey || event.metaKey || event.altKey || isTypingTarget(event.target, event.key)) return;
      const stride = event.shiftKey ? 10 : 1;
      const actions: Record<string, () => void> = {
        ' ': () => this.togglePlay(),
        ArrowLeft: () => this.step(-stride),
        ArrowRight: () => this.step(stride),
        Home: () => this.seek(0),
        End: () => this.seek(this.target.frameCount - 1),
        ...shortcuts,
      };
      const action = actions[event.key] ?? actions[event.key.toLowerCase()];
      if (action === undefined) return;
      event.preventDefault();
      action();
    });
  }

  /** A new clip is on screen. */
  reset(): void {
    const last = Math.max(this.target.frameCount - 1, 0);
    this.ui.scrubber.max = String(last);
    this.ui.scrubber.disabled = this.target.frameCount === 0;
    this.target.clock.speed = Number(this.ui.speed.value);
    this.target.clock.loop = this.ui.loop.checked;
    this.shownFrame = -1;
  }

  /** Called after every render; keeps scrubber and readout on the frame shown. */
  showFrame(frame: number): void {
    if (frame === this.shownFrame) return;
    this.shownFrame = frame;
    if (!this.dragging) this.ui.scrubber.value = String(frame);
    this.ui.readout.textContent = `${frame} / ${Math.max(this.target.frameCount - 1, 0)}`;
    this.ui.scrubber.setAttribute('aria-valuetext', `frame ${frame} of ${this.target.frameCount}`);
  }

  togglePlay(): void {
    this.target.clock.toggle();
    this.showPlaying();
  }

  /** Pause on a frame (clamped to the clip). */
  seek(frame: number): void {
    const last = Math.max(this.target.frameCount - 1, 0);
    this.target.clock.pause();
    this.target.clock.seekFrame(Math.min(Math.max(Math.round(frame), 0), last), this.target.fps);
    this.showPlaying();
  }

  step(frames: number): void {
    const count = this.target.frameCount;
    if (count === 0) return;
    const next = this.target.currentFrame() + frames;
    this.seek(this.target.clock.loop ? ((next % count) + count) % count : next);
  }

  private showPlaying(): void {
    const playing = this.target.clock.isPlaying;
    this.ui.playPause.textContent = playing ? 'Pause' : 'Play';
    this.ui.playPause.setAttribute('aria-pressed', String(playing));
  }
}

/** Keys typed into a field, or Space/Enter activating a focused button, are not shortcuts. */
function isTypingTarget(target: EventTarget | null, key: string): boolean {
  if (!(target instanceof HTMLElement)) return false;
  if (target instanceof HTMLButtonElement || (target instanceof HTMLInputElement && target.type === 'checkbox')) {
    return key === ' ' || key === 'Enter';
  }
  return target instanceof HTMLInputElement || target instanceof HTMLSelectElement || target instanceof HTMLTextAreaElement || target.isContentEditable;
}

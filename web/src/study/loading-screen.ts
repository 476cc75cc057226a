/**
 * What the participant sees while the study loads (before consent): one progress bar over the
 * bytes to come, and a line per step (codec, clips, database). Steps whose bytes the page
 * cannot hear arriving (the codec: the worker fetches its own module) count in full once done.
 * A failure names the step and what the participant can do; nothing they answered is at
 * stake yet.
 */
import { el } from './dom.ts';
import type { LoadProgress, LoadStep } from './stimulus-preparer.ts';
import { fill, type StringKey, type StudyStrings } from './strings.ts';

const STEP_LABELS: Record<LoadStep, StringKey> = { codec: 'loadingCodec', clips: 'loadingClips', database: 'loadingDatabase' };

/** A step of this study and its size as the site states it (null: unknown, e.g. the dev server's text clips). */
export interface LoadingStep {
  step: LoadStep;
  bytes: number | null;
}

export class LoadingScreen {
  private readonly bar: HTMLElement;
  private readonly summary: HTMLElement;
  private readonly lines = new Map<LoadStep, HTMLElement>();
  private readonly received = new Map<LoadStep, number>();
  private readonly finished = new Set<LoadStep>();
  private readonly sizes: Map<LoadStep, number | null>;
  /** All steps' bytes, when the site states every one. */
  private readonly total: number | null;

  constructor(document: Document, root: HTMLElement, steps: LoadingStep[], private readonly strings: StudyStrings) {
    this.sizes = new Map(steps.map((s) => [s.step, s.bytes]));
    this.total = steps.every((s) => s.bytes !== null) ? steps.reduce((sum, s) => sum + s.bytes!, 0) : null;
    this.bar = el(document, 'div', { attrs: { style: 'width:0%' } });
    this.summary = el(document, 'p', { className: 'muted', testId: 'loading-bytes', text: strings.loadingStarting });
    const list = el(document, 'ul', { className: 'loading-steps' }, steps.map(({ step }) => {
      const line = el(document, 'li', { testId: `loading-${step}`, text: `${strings[STEP_LABELS[step]]}: ${strings.loadingWaiting}` });
      this.lines.set(step, line);
      return line;
    }));
    root.replaceChildren(el(document, 'div', { className: 'card', testId: 'loading' }, [
      el(document, 'h1', { text: strings.loadingTitle }),
      el(document, 'div', { className: 'progress', testId: 'loading-progress', attrs: { role: 'progressbar', 'aria-valuemin': '0', 'aria-valuemax': '100' } }, [this.bar]),
      this.summary,
      list,
    ]));
  }

  update({ step, bytesDone, bytesTotal, done }: LoadProgress): void {
    const size = this.sizes.get(step) ?? bytesTotal;
    this.received.set(step, done && size !== null ? size : bytesDone);
    if (done) this.finished.add(step);
    const kib = (bytes: number) => `${Math.round(bytes / 1024)} KiB`;
    const t = this.strings;
    this.lines.get(step)!.textContent = `${t[STEP_LABELS[step]]}: ${
      done ? t.loadingReady : size !== null ? fill(t.loadingOf, { done: kib(bytesDone), total: kib(size) }) : bytesDone > 0 ? kib(bytesDone) : t.loadingWaiting
    }`;
    const received = [...this.received.values()].reduce((sum, b) => sum + b, 0);
    // Bytes drive the bar where the site says how many; otherwise the finished steps do.
    const fraction = this.total !== null && this.total > 0 ? Math.min(1, received / this.total) : this.finished.size / this.lines.size;
    this.bar.style.width = `${(100 * fraction).toFixed(1)}%`;
    this.bar.parentElement!.setAttribute('aria-valuenow', (100 * fraction).toFixed(0));
    this.summary.textContent = this.total !== null ? fill(t.loadingOf, { done: kib(received), total: kib(this.total) }) : fill(t.loadingLoaded, { done: kib(received) });
  }
}

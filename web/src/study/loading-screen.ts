/**
 * What the participant sees while the study loads (before consent): one progress bar over the
 * bytes still to come, and a line per step (codec, clips, database). A failure names the step
 * and what the participant can do; nothing they answered is at stake yet.
 */
import { el } from './dom.ts';
import type { LoadProgress, LoadStep } from './stimulus-preparer.ts';

const STEP_LABELS: Record<LoadStep, string> = { codec: 'Codec', clips: 'Motion clips', database: 'Primitive database' };

export class LoadingScreen {
  private readonly bar: HTMLElement;
  private readonly summary: HTMLElement;
  private readonly lines = new Map<LoadStep, HTMLElement>();
  private readonly progress = new Map<LoadStep, LoadProgress>();

  /** `steps`: the ones this study has; `knownBytes`: everything the site says it will download. */
  constructor(
    document: Document,
    root: HTMLElement,
    steps: LoadStep[],
    private readonly knownBytes: number | null,
  ) {
    this.bar = el(document, 'div', { attrs: { style: 'width:0%' } });
    this.summary = el(document, 'p', { className: 'muted', testId: 'loading-bytes', text: 'Starting…' });
    const list = el(document, 'ul', { className: 'loading-steps' }, steps.map((step) => {
      const line = el(document, 'li', { testId: `loading-${step}`, text: `${STEP_LABELS[step]}: waiting` });
      this.lines.set(step, line);
      return line;
    }));
    root.replaceChildren(el(document, 'div', { className: 'card', testId: 'loading' }, [
      el(document, 'h1', { text: 'Loading the study' }),
      el(document, 'div', { className: 'progress', testId: 'loading-progress', attrs: { role: 'progressbar', 'aria-valuemin': '0', 'aria-valuemax': '100' } }, [this.bar]),
      this.summary,
      list,
    ]));
  }

  update(progress: LoadProgress): void {
    this.progress.set(progress.step, progress);
    const { bytesDone, bytesTotal, done } = progress;
    const kib = (bytes: number) => `${Math.round(bytes / 1024)} KiB`;
    this.lines.get(progress.step)!.textContent = `${STEP_LABELS[progress.step]}: ${
      done ? 'ready' : bytesTotal !== null ? `${kib(bytesDone)} of ${kib(bytesTotal)}` : bytesDone > 0 ? kib(bytesDone) : 'loading…'
    }`;
    const received = [...this.progress.values()].reduce((sum, p) => sum + p.bytesDone, 0);
    const stepsDone = [...this.progress.values()].filter((p) => p.done).length / this.lines.size;
    // Bytes drive the bar where the site says how many; otherwise the steps do.
    const fraction = this.knownBytes !== null && this.knownBytes > 0 ? Math.min(1, received / this.knownBytes) : stepsDone;
    this.bar.style.width = `${(100 * fraction).toFixed(1)}%`;
    this.bar.parentElement!.setAttribute('aria-valuenow', (100 * fraction).toFixed(0));
    this.summary.textContent = this.knownBytes !== null ? `${kib(received)} of ${kib(this.knownBytes)}` : `${kib(received)} loaded`;
  }
}

/**
 * The streaming panel: the loaded clip's stream (the embedded codec at a rate, or the
 * error-bounded codec at a bound) sent segment by segment over a simulated link
 * (`link-simulation.ts`) and decoded in the worker as it arrives. The motion as
 * received plays beside the original (coloured by its error); a timeline shows each packet's
 * fate and each segment's error, and the figures say what rate arrived in time.
 */
import { StaleRequestError, type CodecClient } from '../codec/codec-client.ts';
import type { StreamAnswer, StreamSource } from '../codec/codec-protocol.ts';
import { ComparisonView } from '../viewer/comparison-view.ts';
import { formatCm, formatKbps } from './figures.ts';
import { countByStatus, type LinkSettings, type SenderMode } from './link-simulation.ts';
import type { PlaygroundElements } from './page-elements.ts';
import { asRigged, ScenePanel, showInputsOfChoice } from './panel.ts';
import { ChartSlot } from './rd-plots.ts';
import { showStreamTimeline } from './stream-timeline-plot.ts';

/** Heat scale of the received motion: concealment errors run to tens of cm. */
const HEAT_MAX_CM = 10;
/** A cut packet smaller than this is not sent: too few bytes for the segment's header. */
const MIN_CUT_BYTES = 48;

export class StreamingPanel extends ScenePanel {
  private view: ComparisonView | undefined;
  private readonly chart: ChartSlot;

  constructor(
    private readonly ui: PlaygroundElements['streaming'],
    private readonly client: CodecClient,
    private readonly showError: (error: unknown) => void,
  ) {
    super(ui.section, ui.start);
    this.chart = new ChartSlot(ui.plot);
    showInputsOfChoice(ui.source, 'source');
    const settings = [ui.source, ui.sourceKbps, ui.bound, ui.window, ui.mode, ui.linkKbps, ui.loss, ui.latency, ui.jitter, ui.startup, ui.seed];
    for (const input of settings) input.addEventListener('change', () => this.request());
    // The link rate streams again while it is dragged; the worker drops superseded requests.
    ui.linkKbps.addEventListener('input', () => this.request());
  }

  resize(): void {
    this.chart.resize();
  }

  protected start(): void {
    if (this.clip === undefined) return;
    this.view ??= new ComparisonView(this.ui.canvas);
    this.view.setMotions(this.clip.motion, this.clip.motion, this.clip.fps);
    this.view.setHeat(HEAT_MAX_CM);
    this.request();
  }

  protected stop(): void {
    this.view?.dispose();
    this.view = undefined;
    this.ui.summary.replaceChildren();
  }

  private link(): LinkSettings {
    const number = (input: HTMLInputElement, fallback: number) => {
      const value = Number(input.value);
      return Number.isFinite(value) && value >= 0 ? value : fallback;
    };
    return {
      kbps: Math.max(number(this.ui.linkKbps, 12), 0.1),
      lossPercent: Math.min(number(this.ui.loss, 0), 100),
      latencyMs: number(this.ui.latency, 50),
      jitterMs: number(this.ui.jitter, 0),
      startupMs: number(this.ui.startup, 500),
      seed: Math.round(number(this.ui.seed, 1)),
      mode: this.ui.mode.value as SenderMode,
      minCutBytes: MIN_CUT_BYTES,
    };
  }

  /** Superseded requests are dropped by the worker (lane `stream`). */
  private request(): void {
    this.ui.linkReadout.textContent = this.ui.linkKbps.value;
    const { view, clip } = this;
    if (view === undefined || clip === undefined) return;
    const source: StreamSource =
      this.ui.source.value === 'error'
        ? { by: 'error', boundCm: Math.max(Number(this.ui.bound.value) || 1, 0.05) }
        : { by: 'rate', kbps: Math.max(Number(this.ui.sourceKbps.value) || 16, 0.5) };
    const window = Number(this.ui.window.value) || 64;
    this.ui.summary.setAttribute('aria-busy', 'true');
    this.client
      .call({ kind: 'stream', clipKey: clip.key, source, window, link: this.link() }, 'stream')
      .then((answer) => {
        if (view !== this.view || clip !== this.clip) return;
        void view.replaceDecoded(asRigged(answer.played));
        this.showSummary(answer);
        const playhead = showStreamTimeline(this.chart, answer.segments, clip.fps);
        view.onRender = (frame) => playhead.show((frame + 0.5) / clip.fps);
        this.ui.summary.removeAttribute('aria-busy');
      })
      .catch((error: unknown) => {
        if (error instanceof StaleRequestError) return; // a newer answer is on its way
        this.ui.summary.removeAttribute('aria-busy');
        this.showError(error);
      });
  }

  private showSummary(answer: StreamAnswer): void {
    const counts = countByStatus(answer.segments);
    const figure = (id: string, text: string) => {
      const span = document.createElement('span');
      span.textContent = text;
      span.dataset.testid = id;
      return span;
    };
    const part = (text: string) => document.createTextNode(text);
    this.ui.summary.replaceChildren(
      part(`${answer.segments.length} segments: `),
      figure('stream-delivered', String(counts.delivered)),
      part(' delivered, '),
      figure('stream-truncated', String(counts.truncated)),
      part(' cut to fit, '),
      figure('stream-late', String(counts.late)),
      part(' late, '),
      figure('stream-lost', String(counts.lost)),
      part(' lost. In time: '),
      figure('stream-usable-kbps', formatKbps(answer.usableKbps)),
      part(` of a ${formatKbps(answer.sourceKbps)} `),
      figure('stream-codec', answer.codec),
      part(' stream. Error as played: mean '),
      figure('stream-err-mean', formatCm(answer.errMeanCm)),
      part(', max '),
      figure('stream-err-max', formatCm(answer.errMaxCm)),
      part(`. Receiving took ${answer.decodeMs.toFixed(1)} ms in the worker.`),
    );
  }
}

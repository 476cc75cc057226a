/**
 * The results of the knob on screen: CR, kbit/s, mean and max error, slider → picture latency;
 * the R–D plots of every measured point (knob results and sweeps) and the per-joint error of
 * the last result; the R–D sweep over every codec.
 */
import type { CodecClient } from '../codec/codec-client.ts';
import type { CodecDescription, EvaluationReport } from '../codec/wasm-codec.ts';
import { formatCm, formatKbps, formatRatio } from './figures.ts';
import type { KnobResult } from './knob-session.ts';
import type { LatencySummary } from './latency-meter.ts';
import { MeasuredPoints } from './measured-points.ts';
import type { PlaygroundElements } from './page-elements.ts';
import type { Panel, PlaygroundClip } from './panel.ts';
import { ChartSlot, showCrVsKnob, showErrorVsCr, showJointErrors } from './rd-plots.ts';
import { runSweep, type CodecSweep } from './rd-sweep.ts';

type Elements = Pick<PlaygroundElements, 'figures' | 'plots' | 'sweep'>;

export class ResultsPanel implements Panel {
  private readonly measured = new MeasuredPoints();
  private readonly charts: { crKnob: ChartSlot; errCr: ChartSlot; jointError: ChartSlot };
  /** The figures of a whole-clip encode (a window preview has its own, in the status line). */
  private readonly wholeClipFigures: HTMLElement[];
  private clip: PlaygroundClip | undefined;
  private codec: CodecDescription | undefined;
  private sweepAbort: AbortController | undefined;

  constructor(
    private readonly ui: Elements,
    private readonly client: CodecClient,
    private readonly codecs: () => readonly CodecDescription[],
    showError: (error: unknown) => void,
  ) {
    this.charts = {
      crKnob: new ChartSlot(ui.plots.crKnob),
      errCr: new ChartSlot(ui.plots.errCr),
      jointError: new ChartSlot(ui.plots.jointError),
    };
    this.wholeClipFigures = [ui.figures.cr, ui.figures.kbps, ui.figures.errMean, ui.figures.errMax];
    ui.sweep.start.addEventListener('click', () => void this.sweep().catch(showError));
    ui.sweep.cancel.addEventListener('click', () => this.sweepAbort?.abort());
  }

  /** A new clip: its figures and points are still to come (a sweep belongs to the clip it started on). */
  setClip(clip: PlaygroundClip | undefined): void {
    this.clip = clip;
    this.sweepAbort?.abort();
    this.measured.clear();
    this.clearFigures();
    this.showPlots();
    this.ui.sweep.start.disabled = clip === undefined || this.codecs().length === 0;
  }

  /** The figures belong to the previous codec until the new one answers. */
  setCodec(codec: CodecDescription): void {
    this.codec = codec;
    this.clearFigures();
    this.showPlots();
  }

  showFigures(report: EvaluationReport): void {
    this.markStale(false);
    const { figures } = this.ui;
    figures.cr.textContent = formatRatio(report.cr);
    // Which encode these are (tests wait on it; the picture and its figures arrive apart).
    figures.cr.dataset.report = `${report.codec} ${JSON.stringify(report.params)}`;
    figures.kbps.textContent = formatKbps(report.kbps);
    figures.errMean.textContent = formatCm(report.pos_err_mean_cm);
    figures.errMax.textContent = formatCm(report.pos_err_max_cm);
  }

  /** While a window preview is on screen the whole-clip figures are the previous encode's. */
  markStale(stale = true): void {
    for (const figure of this.wholeClipFigures) {
      if (stale) figure.dataset.stale = 'true';
      else delete figure.dataset.stale;
      figure.title = stale ? 'Of the previous full encode: the full encode of this knob position follows when the knob rests' : '';
      figure.style.opacity = stale ? '0.5' : '';
    }
  }

  showLatency(summary: LatencySummary | undefined): void {
    this.ui.figures.latency.textContent =
      summary === undefined ? '–' : `${Math.round(summary.lastMs)} ms (median ${Math.round(summary.medianMs)} ms of ${summary.count})`;
  }

  /** A knob position's final result joins the plots; its per-joint errors are drawn. */
  addResult({ codec, knobValue, report }: KnobResult): void {
    this.measured.addReport(codec.name, codec.knob, Number(knobValue), report);
    this.showPlots();
    showJointErrors(
      this.charts.jointError,
      report.per_joint.map((j) => ({ joint: String(j.joint), meanCm: Number(j.pos_err_mean_cm), maxCm: Number(j.pos_err_max_cm) })),
    );
  }

  resize(): void {
    for (const chart of Object.values(this.charts)) chart.resize();
  }

  dispose(): void {
    this.sweepAbort?.abort();
    for (const chart of Object.values(this.charts)) chart.clear();
  }

  private clearFigures(): void {
    this.markStale(false);
    for (const figure of Object.values(this.ui.figures)) figure.textContent = '–';
    delete this.ui.figures.cr.dataset.report;
  }

  private showPlots(): void {
    const sweep = this.codec && this.measured.sweep(this.codec.name);
    if (this.codec && sweep) showCrVsKnob(this.charts.crKnob, sweep, this.codec.knobScale === 'log');
    showErrorVsCr(this.charts.errCr, this.measured.all());
  }

  private async sweep(): Promise<void> {
    const clip = this.clip;
    if (clip === undefined) return;
    this.sweepAbort?.abort();
    const abort = (this.sweepAbort = new AbortController());
    const { sweep: ui } = this.ui;
    ui.start.disabled = true;
    ui.cancel.hidden = false;
    ui.progress.value = 0;
    ui.status.textContent = 'Sweeping…';
    try {
      const onProgress = (done: number, total: number, partial: CodecSweep[]) => {
        ui.progress.value = done / total;
        ui.status.textContent = `${done} / ${total} encodings`;
        if (clip === this.clip) {
          this.measured.addSweeps(partial);
          this.showPlots();
        }
      };
      const sweeps = await runSweep(this.client, clip.key, this.codecs(), onProgress, abort.signal);
      const problems = sweeps.filter((s) => s.problem).map((s) => `${s.codec}: ${s.problem}`);
      ui.status.textContent = abort.signal.aborted
        ? `Cancelled after ${ui.status.textContent}.`
        : `Done: ${sweeps.reduce((n, s) => n + s.points.length, 0)} encodings.${problems.length ? ` Skipped ${problems.join('; ')}` : ''}`;
    } finally {
      ui.start.disabled = false;
      ui.cancel.hidden = true;
    }
  }
}

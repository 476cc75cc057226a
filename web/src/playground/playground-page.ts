/**
 * The codec playground: pick or drop a clip, pick any registered codec and drag its knob; the
 * decoded motion, CR, kbit/s and error update while dragging (codec work in the worker, stale
 * requests dropped). Original and decoded play side by side or overlaid on one clock, with
 * per-joint error heat, R–D plots, exports and a shareable link.
 */
import { CodecClient, StaleRequestError } from '../codec/codec-client.ts';
import type { SkeletonMotion } from '../codec/codec-protocol.ts';
import type { CodecDescription, CodecParams, EvaluationReport } from '../codec/wasm-codec.ts';
import { droppedClips, fetchClipMetadata, fetchLibraryIndex, libraryClips, type LibraryClip } from '../library/clip-library.ts';
import { offerSampleFetch } from '../library/sample-fetch.ts';
import type { ClipMetadataFile } from '../library/clip-metadata.ts';
import type { LibraryIndex } from '../library/library-index.ts';
import { ComparisonView, type ViewMode } from '../viewer/comparison-view.ts';
import { characterToGlb } from '../viewer/gltf-export.ts';
import { DEFAULT_HEAT_MAX_CM, heatLegendGradient } from '../viewer/heat-colors.ts';
import type { RiggedMotion } from '../viewer/motion-animation.ts';
import { EMBEDDED_CODEC } from '../codec/embedded-cuts.ts';
import { AllocationPanel } from './allocation-plot.ts';
import { BlendPanel, markTransition, type JoinedClip } from './blend-panel.ts';
import { BusyIndicator } from './busy-indicator.ts';
import { CodecControls } from './codec-controls.ts';
import { CrowdPanel } from './crowd-panel.ts';
import { downloadFile, exportBaseName } from './downloads.ts';
import { watchDropZone } from './drop-zone.ts';
import { formatCm, formatKbps, formatRatio } from './figures.ts';
import { LatencyMeter } from './latency-meter.ts';
import { MeasuredPoints } from './measured-points.ts';
import { playgroundElements } from './page-elements.ts';
import { PrimitiveDbPanel } from './primitive-db-panel.ts';
import { ChartSlot, showCrVsKnob, showErrorVsCr, showJointErrors } from './rd-plots.ts';
import { runSweep } from './rd-sweep.ts';
import { readShareState, shareUrl } from './share-url.ts';
import { StreamingPanel } from './streaming-panel.ts';
import { exposeTestHook } from './test-hook.ts';
import { TimelineControls } from './timeline-controls.ts';

const DEFAULT_CODEC = 'wavelet';
/**
 * A knob position shown as an approximation (a `spiht` cut of one encode, or a window preview
 * of a slow codec) is encoded directly once the knob rests this long.
 */
const REST_BEFORE_DIRECT_ENCODE_MS = 200;

interface LastResult {
  stream: Uint8Array;
  codec: string;
  knob: string;
  knobValue: number | string;
}

export function startPlayground(root: Document): void {
  const ui = playgroundElements(root);
  const client = new CodecClient();
  const view = new ComparisonView(ui.canvas);
  const busy = new BusyIndicator(ui.busy, ui.busyText);
  const latency = new LatencyMeter();
  /** Request → decoded motion back from the worker: the codec's share of `latency`. */
  const roundTrip = new LatencyMeter();
  /** Slider → the direct encode's picture, where `latency` ended at an approximation (cut or window). */
  const exactLatency = new LatencyMeter();
  /** Bumped per knob position: a slower direct encode never replaces a newer picture. */
  let pictureGeneration = 0;
  /** Pending direct encode of the knob position last shown as an approximation. */
  let refineTimer: ReturnType<typeof setTimeout> | undefined;
  const measured = new MeasuredPoints();
  /** The figures of a whole-clip encode (a window preview has its own, in the status line). */
  const wholeClipFigures = [ui.figures.cr, ui.figures.kbps, ui.figures.errMean, ui.figures.errMax];
  const charts = {
    crKnob: new ChartSlot(ui.plots.crKnob),
    errCr: new ChartSlot(ui.plots.errCr),
    jointError: new ChartSlot(ui.plots.jointError),
  };
  const clipsByKey = new Map<string, LibraryClip>();
  let codecs: CodecDescription[] = [];
  let codec: CodecDescription | undefined;
  let controls: CodecControls | undefined;
  /** The clip on screen; `joined` when it is a join of clips (blend-panel.ts), not a pick. */
  let loaded: { key: string; name: string; skeleton?: string; joined?: JoinedClip } | undefined;
  let last: LastResult | undefined;
  let sweepAbort: AbortController | undefined;
  /** Bumped on every pick, so a slow read of an earlier pick cannot overtake a later one. */
  let pickCount = 0;
  let metadata: ClipMetadataFile = { clips: {} };
  let libraryIndex: LibraryIndex | undefined;

  const timeline = new TimelineControls(ui.timeline, view, {
    o: () => setMode(view.viewMode === 'overlay' ? 'side-by-side' : 'overlay'),
    h: () => {
      ui.view.heat.checked = !ui.view.heat.checked;
      applyHeat();
    },
    l: () => {
      ui.timeline.loop.checked = !ui.timeline.loop.checked;
      view.clock.loop = ui.timeline.loop.checked;
    },
  });
  view.onRender = (frame) => timeline.showFrame(frame);

  const setStatus = (text: string): void => {
    ui.status.textContent = text;
  };
  /** Problems with the files of the last drop stay up until the next pick; action errors until the next success. */
  const messages = { fileProblems: [] as string[], actionError: '' };
  const renderMessages = (): void => {
    const text = [...messages.fileProblems, messages.actionError].filter((m) => m !== '').join('\n');
    ui.error.textContent = text;
    ui.error.hidden = text === '';
  };
  const showError = (error: unknown): void => {
    if (error instanceof StaleRequestError) return;
    messages.actionError = error instanceof Error ? error.message : String(error);
    renderMessages();
  };
  const clearError = (): void => {
    messages.actionError = '';
    renderMessages();
  };
  const showFileProblems = (problems: string[]): void => {
    messages.fileProblems = problems;
    renderMessages();
  };

  const crowd = new CrowdPanel(ui.crowd, client, asRigged, showError);
  const allocation = new AllocationPanel(ui.allocation, client);
  const streaming = new StreamingPanel(ui.streaming, client, asRigged, showError);
  const blend = new BlendPanel(ui.blend, client, busy, () => pickCount, showJoined, showError);
  const primitiveDb = new PrimitiveDbPanel(ui.codecNotice, client, () => libraryIndex, () => {
    if (controls) void evaluate(controls.current(), performance.now()).catch(showError);
  });

  function addClipOptions(clips: LibraryClip[], groupLabel: string): void {
    if (clips.length === 0) return;
    const group = root.createElement('optgroup');
    group.label = groupLabel;
    for (const clip of clips) {
      clipsByKey.set(clip.key, clip);
      group.append(new Option(clip.label, clip.key));
    }
    ui.clipSelect.append(group);
    ui.clipSelect.disabled = false;
    blend.setCandidates([...clipsByKey.values()]);
  }

  async function openClip(key: string): Promise<void> {
    const clip = clipsByKey.get(key);
    if (clip === undefined) return;
    const pick = ++pickCount;
    clearError();
    setStatus(`Reading ${clip.label}…`);
    let motion: SkeletonMotion;
    try {
      const source = await busy.track(`Reading ${clip.label}…`, clip.load());
      if (pick !== pickCount) return;
      motion = await busy.track(
        `Parsing ${clip.label}…`,
        client.call({ kind: 'loadClip', clipKey: key, source, rig: true }, 'load'),
      );
      if (pick !== pickCount) {
        // A later pick or join is on screen (or coming): this one is no longer wanted.
        if (key !== loaded?.key) void client.call({ kind: 'releaseClip', clipKey: key });
        return;
      }
    } catch (error) {
      if (error instanceof StaleRequestError || pick !== pickCount) return;
      // The previous clip stays on screen and selected; the message says what was wrong.
      ui.clipSelect.value = loaded?.key ?? '';
      setStatus(loaded ? `Could not open ${clip.label}; still showing ${loaded.name}.` : `Could not open ${clip.label}. No clip open.`);
      throw new Error(`Could not open ${clip.label}: ${error instanceof Error ? error.message : String(error)}`);
    }
    await showClip({ key, name: motion.info.clip, skeleton: clip.skeleton }, motion, clip.fps ?? motion.frameRate);
  }

  /** A joined clip (blend-panel.ts) becomes the clip on screen, listed as such until the next pick. */
  async function showJoined(joined: JoinedClip): Promise<void> {
    if (joined.pick !== pickCount) {
      // A clip was picked after Join was pressed: the pick wins.
      void client.call({ kind: 'releaseClip', clipKey: joined.key });
      return;
    }
    pickCount++; // and a pick made before Join, still being read, gives way to it
    clearError();
    removeJoinedOption();
    const group = root.createElement('optgroup');
    group.label = 'Joined';
    group.dataset.joined = 'true';
    group.append(new Option(joined.name, joined.key));
    ui.clipSelect.append(group);
    ui.clipSelect.value = joined.key;
    await showClip({ key: joined.key, name: joined.name, skeleton: joined.skeleton, joined }, joined.motion, joined.fps);
  }

  function removeJoinedOption(): void {
    ui.clipSelect.querySelector('optgroup[data-joined]')?.remove();
  }

  /** Puts a clip loaded in the worker on screen (releasing the previous one) and codes it. */
  async function showClip(next: NonNullable<typeof loaded>, motion: SkeletonMotion, fps: number): Promise<void> {
    const { key } = next;
    if (next.joined === undefined) removeJoinedOption();
    ui.clipSelect.value = key;
    sweepAbort?.abort(); // a sweep belongs to the clip it started on
    if (loaded !== undefined && loaded.key !== key) void client.call({ kind: 'releaseClip', clipKey: loaded.key });
    loaded = next;
    last = undefined;
    measured.clear();
    latency.reset();
    roundTrip.reset();
    exactLatency.reset();
    const rigged = asRigged(motion);
    view.setMotions(rigged, rigged, fps);
    crowd.setClip({ key, motion: rigged, fps });
    streaming.setClip({ key, motion: rigged, fps });
    timeline.reset();
    markTransition(ui.blend.mark, next.joined?.transition, motion.frameCount);
    blend.setClip({ key, name: next.name, skeleton: next.skeleton, fps });
    setStatus(describeLoaded(motion, fps));
    ui.sweep.start.disabled = codecs.length === 0;
    if (controls !== undefined) await evaluate(controls.current());
  }

  /**
   * Two requests per knob position: `decode` (encode + decode, the picture) first, then
   * `measure` (the figures). The picture does not wait for the error report, and while the
   * knob is dragged the worker drops both kinds of superseded request. The worker may answer
   * with an approximation: a `spiht` cut (whole-clip figures follow) or, for a codec too slow
   * to encode the whole clip per position, a window of frames at the playhead (window-preview.ts;
   * its own figures come with it and the whole-clip ones stay, marked stale). Either way the
   * direct encode follows once the knob rests.
   */
  async function evaluate(params: CodecParams, inputAt?: number): Promise<void> {
    if (loaded === undefined || codec === undefined || controls === undefined) return;
    const { key } = loaded;
    const current = codec;
    if (current.capabilities.needsDatabase && !primitiveDb.loaded) {
      setStatus('Build or load a primitive database (next to the codec) to encode with primitives.');
      return;
    }
    const knobValue = params[current.knob];
    const generation = ++pictureGeneration;
    clearTimeout(refineTimer);
    const started = performance.now();
    const previewFrame = view.currentFrame();
    const { decoded, stream, cut, window } = await busy.track(
      `Encoding with ${current.name}…`,
      client.call({ kind: 'decode', clipKey: key, codec: current.name, params, rig: true, embeddedCut: true, previewFrame }, 'preview'),
    );
    if (key !== loaded?.key || current !== codec) return;
    // The figures of the picture on screen: the worker measures the stream it just decoded.
    // A window preview has only the window's (in its answer); the whole clip's wait for the direct encode.
    const figures =
      window === undefined ? client.call({ kind: 'measure', clipKey: key, codec: current.name, params, ofPicture: true }, 'report') : undefined;
    figures?.catch(() => undefined); // awaited below unless the picture is already stale
    const codecMs = performance.now() - started;
    if (inputAt !== undefined) roundTrip.record(codecMs);
    const shownAt = await view.replaceDecoded(asRigged(decoded));
    if (inputAt !== undefined) latency.record(shownAt - inputAt);
    showLatency();
    const describe = `${describeLoaded(decoded, view.fps)} · ${current.name} ${current.knob}=${knobValue}`;
    const approximation = cut ? 'cut of one encode' : window ? `preview of frames ${window.firstFrame}–${window.firstFrame + window.frameCount - 1}` : undefined;
    if (approximation !== undefined) {
      // An approximation while the knob moves; the direct encode once it rests.
      const windowFigures = window
        ? ` (window only: ${formatRatio(window.cr)}, mean error ${formatCm(window.errMeanCm)}, max ${formatCm(window.errMaxCm)}; ` +
          `the figures below are the previous full encode's)`
        : '';
      setStatus(
        `${describe}: ${approximation}${windowFigures} shown after ${Math.round(codecMs)} ms; the full encode follows when the knob rests`,
      );
      if (window) markFiguresStale();
      refineTimer = setTimeout(() => {
        const refined = { key, codec: current, params, knobValue, generation, inputAt, shownMs: codecMs, shownAs: approximation, describe };
        void encodeDirectly(refined).catch(showError);
      }, REST_BEFORE_DIRECT_ENCODE_MS);
    } else {
      setStatus(`${describe} decoded in ${Math.round(codecMs)} ms`);
    }
    if (figures === undefined) return;
    const report = await figures;
    if (key !== loaded?.key || current !== codec) return;
    showFigures(report);
    if (approximation === undefined) keepResult(current, knobValue, stream, report);
  }

  /** The direct encode of a knob position first shown as an approximation: picture, figures, exports. */
  async function encodeDirectly(at: {
    key: string;
    codec: CodecDescription;
    params: CodecParams;
    knobValue: number | string;
    generation: number;
    inputAt: number | undefined;
    /** When the approximation was on screen, and what it was. */
    shownMs: number;
    shownAs: string;
    describe: string;
  }): Promise<void> {
    const current = at.codec;
    const result = await busy.track(
      `Encoding with ${current.name}…`,
      client.call({ kind: 'evaluate', clipKey: at.key, codec: current.name, params: at.params, rig: true }, 'report'),
    );
    if (at.key !== loaded?.key || current !== codec || at.generation !== pictureGeneration) return;
    const shownAt = await view.replaceDecoded(asRigged(result.decoded));
    if (at.inputAt !== undefined) exactLatency.record(shownAt - at.inputAt);
    setStatus(`${at.describe} encoded directly (its ${at.shownAs} was on screen after ${Math.round(at.shownMs)} ms)`);
    showFigures(result.report);
    keepResult(current, at.knobValue, result.stream, result.report);
  }

  /** A knob position's final result: exports, share link, plots, bit allocation. */
  function keepResult(current: CodecDescription, knobValue: number | string, stream: Uint8Array, report: EvaluationReport): void {
    last = { stream, codec: current.name, knob: current.knob, knobValue };
    clearError();
    for (const button of [ui.exports.bvh, ui.exports.gltf, ui.exports.stream]) button.disabled = false;
    updateShareLink();
    measured.addReport(current.name, current.knob, Number(knobValue), report);
    showPlots();
    showJointErrors(
      charts.jointError,
      report.per_joint.map((j) => ({
        joint: String(j.joint),
        meanCm: Number(j.pos_err_mean_cm),
        maxCm: Number(j.pos_err_max_cm),
      })),
    );
    if (current.name === EMBEDDED_CODEC) void allocation.show(stream, `${current.name} ${current.knob}=${knobValue}`).catch(showError);
    else allocation.clear(`The bit allocation is read from spiht streams; ${current.name} is not one.`);
  }

  /** While a window preview is on screen the whole-clip figures are the previous encode's. */
  function markFiguresStale(): void {
    for (const figure of wholeClipFigures) {
      figure.dataset.stale = 'true';
      figure.title = 'Of the previous full encode: the full encode of this knob position follows when the knob rests';
      figure.style.opacity = '0.5';
    }
  }

  function showFigures(report: EvaluationReport): void {
    for (const figure of wholeClipFigures) {
      delete figure.dataset.stale;
      figure.title = '';
      figure.style.opacity = '';
    }
    ui.figures.cr.textContent = formatRatio(report.cr);
    // Which encode these are (tests wait on it; the picture and its figures arrive apart).
    ui.figures.cr.dataset.report = `${report.codec} ${JSON.stringify(report.params)}`;
    ui.figures.kbps.textContent = formatKbps(report.kbps);
    ui.figures.errMean.textContent = formatCm(report.pos_err_mean_cm);
    ui.figures.errMax.textContent = formatCm(report.pos_err_max_cm);
    showLatency();
  }

  function showLatency(): void {
    const summary = latency.summary();
    ui.figures.latency.textContent =
      summary === undefined
        ? '–'
        : `${Math.round(summary.lastMs)} ms (median ${Math.round(summary.medianMs)} ms of ${summary.count})`;
  }

  function showPlots(): void {
    if (codec !== undefined) {
      const sweep = measured.sweep(codec.name);
      if (sweep) showCrVsKnob(charts.crKnob, sweep, codec.knobScale === 'log');
    }
    showErrorVsCr(charts.errCr, measured.all());
  }

  /** The clip on screen in the status line; a joined clip says where its transition is. */
  function describeLoaded(motion: SkeletonMotion, fps: number): string {
    const joined = loaded?.joined;
    return `${describeMotion(motion, fps, loaded?.name)}${joined ? ` (joined: ${joined.summary})` : ''}`;
  }

  function selectCodec(name: string, knobValue?: number): void {
    const next = codecs.find((c) => c.name === name) ?? codecs[0];
    if (next === undefined) return;
    codec = next;
    latency.reset();
    roundTrip.reset();
    exactLatency.reset();
    ui.codecSelect.value = next.name;
    ui.codecDescription.textContent = next.description;
    controls?.dispose();
    controls = new CodecControls(next, ui.knob, (params) => void evaluate(params, performance.now()).catch(showError));
    if (knobValue !== undefined) controls.setKnob(knobValue);
    describeCodecNeeds(next);
    showPlots();
  }

  /** A codec that needs resources (the primitive database) offers them instead of failing. */
  function describeCodecNeeds(next: CodecDescription): void {
    primitiveDb.show(next.capabilities.needsDatabase);
  }

  function setMode(mode: ViewMode): void {
    view.setMode(mode);
    ui.view.mode.value = mode;
    ui.captions.classList.toggle('overlay', mode === 'overlay');
  }

  function applyHeat(): void {
    const maxCm = Number(ui.view.heatMax.value) || DEFAULT_HEAT_MAX_CM;
    view.setHeat(ui.view.heat.checked ? maxCm : undefined);
    ui.view.legend.hidden = !ui.view.heat.checked;
    ui.view.legendTop.textContent = `${maxCm} cm`;
  }

  function currentShareState() {
    return { clip: loaded?.key, codec: codec?.name, knob: controls?.knobValue };
  }

  function updateShareLink(): void {
    const url = shareUrl(location.href, currentShareState());
    history.replaceState(history.state, '', url);
    ui.exports.shareLink.href = url;
    ui.exports.copyLink.disabled = false;
  }

  async function runRdSweep(): Promise<void> {
    if (loaded === undefined) return;
    sweepAbort?.abort();
    const abort = (sweepAbort = new AbortController());
    ui.sweep.start.disabled = true;
    ui.sweep.cancel.hidden = false;
    ui.sweep.progress.value = 0;
    ui.sweep.status.textContent = 'Sweeping…';
    const key = loaded.key;
    try {
      const sweeps = await runSweep(
        client,
        key,
        codecs,
        (done, total, partial) => {
          ui.sweep.progress.value = done / total;
          ui.sweep.status.textContent = `${done} / ${total} encodings`;
          if (key === loaded?.key) {
            measured.addSweeps(partial);
            showPlots();
          }
        },
        abort.signal,
      );
      const problems = sweeps.filter((s) => s.problem).map((s) => `${s.codec}: ${s.problem}`);
      ui.sweep.status.textContent = abort.signal.aborted
        ? `Cancelled after ${ui.sweep.status.textContent}.`
        : `Done: ${sweeps.reduce((n, s) => n + s.points.length, 0)} encodings.${problems.length ? ` Skipped ${problems.join('; ')}` : ''}`;
    } finally {
      ui.sweep.start.disabled = false;
      ui.sweep.cancel.hidden = true;
    }
  }

  async function exportBvh(): Promise<void> {
    if (loaded === undefined || last === undefined) return;
    const text = await busy.track('Writing BVH…', client.call({ kind: 'exportDecodedBvh', clipKey: loaded.key }));
    downloadFile(`${exportBaseName(loaded.name, last.codec, last.knob, last.knobValue)}.bvh`, text, 'text/plain');
  }

  async function exportGltf(): Promise<void> {
    if (loaded === undefined || last === undefined || view.decoded === undefined) return;
    const name = exportBaseName(loaded.name, last.codec, last.knob, last.knobValue);
    const glb = await busy.track('Writing glTF…', characterToGlb(view.decoded, name));
    downloadFile(`${name}.glb`, glb, 'model/gltf-binary');
  }

  function downloadStream(): void {
    if (loaded === undefined || last === undefined) return;
    const bytes = last.stream.slice();
    downloadFile(`${exportBaseName(loaded.name, last.codec, last.knob, last.knobValue)}.mcs`, bytes, 'application/octet-stream');
  }

  ui.clipSelect.addEventListener('change', () => {
    showFileProblems([]);
    void openClip(ui.clipSelect.value).catch(showError);
  });
  ui.codecSelect.addEventListener('change', () => {
    selectCodec(ui.codecSelect.value);
    // The figures belong to the previous codec until the new one answers.
    for (const figure of Object.values(ui.figures)) figure.textContent = '–';
    if (controls) void evaluate(controls.current(), performance.now()).catch(showError);
  });
  ui.view.mode.addEventListener('change', () => setMode(ui.view.mode.value as ViewMode));
  ui.view.heat.addEventListener('change', applyHeat);
  ui.view.heatMax.addEventListener('change', applyHeat);
  ui.view.legendBar.style.background = heatLegendGradient();
  ui.exports.bvh.addEventListener('click', () => void exportBvh().catch(showError));
  ui.exports.gltf.addEventListener('click', () => void exportGltf().catch(showError));
  ui.exports.stream.addEventListener('click', downloadStream);
  ui.exports.copyLink.addEventListener('click', () => {
    navigator.clipboard.writeText(ui.exports.shareLink.href).then(
      () => setStatus('Link copied.'),
      () => setStatus(`Copy this link: ${ui.exports.shareLink.href}`),
    );
  });
  ui.sweep.start.addEventListener('click', () => void runRdSweep().catch(showError));
  ui.sweep.cancel.addEventListener('click', () => sweepAbort?.abort());
  window.addEventListener('resize', () => {
    Object.values(charts).forEach((c) => c.resize());
    allocation.resize();
  });
  watchDropZone(ui.dropZone, ui.fileInput, (files) => {
    const { clips, problems } = droppedClips(files, metadata);
    showFileProblems(problems);
    addClipOptions(clips, 'Dropped files');
    if (clips.length > 0) {
      ui.clipSelect.value = clips[0].key;
      void openClip(clips[0].key).catch(showError);
    }
  });

  async function showLibrary(): Promise<void> {
    const index = await fetchLibraryIndex();
    libraryIndex = index;
    ui.clipSelect.replaceChildren(new Option(index.clips.length > 0 ? 'Choose a clip…' : 'No clips listed', ''));
    ui.clipSelect.disabled = index.clips.length === 0;
    addClipOptions(libraryClips(index), index.dataDir ?? 'Data folder');
    if (index.problems !== undefined) showFileProblems(index.problems);
    setStatus(
      index.clips.length > 0
        ? `${index.clips.length} clips in ${index.dataDir}. Choose one, or drop your own files.`
        : (index.message ?? 'No clips found.'),
    );
    if (index.clips.length === 0) void offerSampleFetch(ui.status, () => void showLibrary().catch(showError)).catch(showError);
  }

  async function setUpCodecs(): Promise<void> {
    codecs = await client.call({ kind: 'listCodecs' });
    if (codecs.length === 0) throw new Error('the codec module registers no codecs');
    ui.codecSelect.replaceChildren(...codecs.map((c) => new Option(c.name, c.name)));
    ui.codecSelect.disabled = false;
    blend.setDefaultFrames(codecs);
  }

  /** Restores a shared link once both the clip list and the codecs are known. */
  async function restoreSharedState(): Promise<void> {
    const shared = readShareState(location.search);
    selectCodec(shared.codec ?? DEFAULT_CODEC, shared.knob);
    if (shared.clip !== undefined && clipsByKey.has(shared.clip)) {
      ui.clipSelect.value = shared.clip;
      await openClip(shared.clip);
    } else if (loaded !== undefined) {
      // A clip picked while the codec was still loading gets its first evaluation now.
      await evaluate(controls!.current());
    }
  }

  // Independent on purpose: the listing (and its no-data advice) shows even if the codec fails.
  // Metadata only refines dropped CMU files; without it they are read with default fps/unit.
  fetchClipMetadata().then(
    (meta) => (metadata = meta),
    () => undefined,
  );
  const library = showLibrary().catch((error: unknown) => {
    setStatus('Could not read the clip list.');
    showError(error);
  });
  const codecsReady = setUpCodecs().catch((error: unknown) => {
    showError(new Error(`Codec unavailable: ${error instanceof Error ? error.message : String(error)}`));
    throw error;
  });
  Promise.all([library, codecsReady])
    .then(restoreSharedState)
    .catch(showError);

  exposeTestHook(view, latency, roundTrip, exactLatency);
}

function asRigged(motion: SkeletonMotion): RiggedMotion {
  if (motion.rig === undefined) throw new Error('the codec worker sent a motion without bone data');
  return { ...motion, rig: motion.rig };
}

function describeMotion(motion: SkeletonMotion, fps: number, name = motion.info.clip): string {
  return `${name}: ${motion.frameCount} frames, ${motion.jointCount} joints, ${fps} fps`;
}

/**
 * The codec playground page: wires the knob session (knob-session.ts: clip, codec, parameters,
 * which work is current) to the viewer, the controls and the panels. It opens on the first
 * clip of the library (or a shared link's), framed whole by the viewer; pick or drop another,
 * pick any registered codec and drag its knob; the picture and figures follow.
 */
import { CodecClient } from '../codec/codec-client.ts';
import { EMBEDDED_CODEC } from '../codec/embedded-cuts.ts';
import type { CodecDescription } from '../codec/wasm-codec.ts';
import { droppedClips, fetchClipMetadata, fetchLibraryIndex, libraryClips, type LibraryClip } from '../library/clip-library.ts';
import type { ClipMetadataFile } from '../library/clip-metadata.ts';
import type { LibraryIndex } from '../library/library-index.ts';
import { offerSampleFetch } from '../library/sample-fetch.ts';
import { ComparisonView, type ViewMode } from '../viewer/comparison-view.ts';
import { DEFAULT_HEAT_MAX_CM, heatLegendGradient } from '../viewer/heat-colors.ts';
import { AllocationPanel } from './allocation-plot.ts';
import { BlendPanel } from './blend-panel.ts';
import { BusyIndicator } from './busy-indicator.ts';
import { CodecControls } from './codec-controls.ts';
import { CrowdPanel } from './crowd-panel.ts';
import { watchDropZone } from './drop-zone.ts';
import { ExportPanel } from './export-panel.ts';
import { KnobSession } from './knob-session.ts';
import { playgroundElements } from './page-elements.ts';
import type { Panel, PlaygroundClip } from './panel.ts';
import { PrimitiveDbPanel } from './primitive-db-panel.ts';
import { ResultsPanel } from './results-panel.ts';
import { readShareState } from './share-url.ts';
import { StatusLine } from './status-line.ts';
import { StreamingPanel } from './streaming-panel.ts';
import { exposeTestHook } from './test-hook.ts';
import { TimelineControls } from './timeline-controls.ts';

const DEFAULT_CODEC = 'wavelet';

export function startPlayground(root: Document): void {
  const ui = playgroundElements(root);
  const client = new CodecClient();
  const view = new ComparisonView(ui.canvas);
  const busy = new BusyIndicator(ui.busy, ui.busyText);
  const status = new StatusLine(ui.status, ui.error);
  const { showError } = status;
  const clipsByKey = new Map<string, LibraryClip>();
  let codecs: CodecDescription[] = [];
  let controls: CodecControls | undefined;
  let metadata: ClipMetadataFile = { clips: {} };
  let libraryIndex: LibraryIndex | undefined;

  const session = new KnobSession(client, {
    track: (label, work) => busy.track(label, work),
    status: (text) => status.set(text),
    clip: showClip,
    picture: (decoded) => view.replaceDecoded(decoded),
    playhead: () => view.currentFrame(),
    figures: (report) => results.showFigures(report),
    figuresStale: () => results.markStale(),
    latency: (summary) => results.showLatency(summary),
    result: (result) => {
      status.clearError();
      exports.keep(result);
      results.addResult(result);
      const { codec, knobValue, stream } = result;
      if (codec.name === EMBEDDED_CODEC) void allocation.show(stream, `${codec.name} ${codec.knob}=${knobValue}`).catch(showError);
      else allocation.clear(`The bit allocation is read from spiht streams; ${codec.name} is not one.`);
    },
    hasDatabase: () => primitiveDb.loaded,
    error: showError,
  });

  const results = new ResultsPanel(ui, client, () => codecs, showError);
  const exports = new ExportPanel(ui.exports, client, view, busy, (text) => status.set(text), showError);
  const allocation = new AllocationPanel(ui.allocation, client);
  const blend = new BlendPanel(ui.blend, client, busy, session, showError);
  const panels: Panel[] = [
    results,
    exports,
    allocation,
    blend,
    new CrowdPanel(ui.crowd, client, showError),
    new StreamingPanel(ui.streaming, client, showError),
  ];
  const primitiveDb = new PrimitiveDbPanel(ui.codecNotice, client, () => libraryIndex, () => void session.refresh().catch(showError));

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

  /** A clip on screen: the viewer frames its whole motion, every panel takes it; a join is listed until the next pick. */
  function showClip(clip: PlaygroundClip): void {
    ui.clipSelect.querySelector('optgroup[data-joined]')?.remove();
    if (clip.join !== undefined) {
      const group = root.createElement('optgroup');
      group.label = 'Joined';
      group.dataset.joined = 'true';
      group.append(new Option(clip.name, clip.key));
      ui.clipSelect.append(group);
    }
    ui.clipSelect.value = clip.key;
    status.clearError();
    status.showClipWarning(clip.motion.info.unit_warning);
    view.setMotions(clip.motion, clip.motion, clip.fps);
    timeline.reset();
    for (const panel of panels) panel.setClip(clip);
  }

  function openClip(key: string): void {
    const clip = clipsByKey.get(key);
    if (clip === undefined) return;
    ui.clipSelect.value = key;
    status.clearError();
    void session.open(clip).catch((error: unknown) => {
      ui.clipSelect.value = session.clip?.key ?? '';
      showError(error);
    });
  }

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

  function selectCodec(name: string, knobValue?: number, inputAt?: number): void {
    const next = codecs.find((c) => c.name === name) ?? codecs[0];
    if (next === undefined) return;
    ui.codecSelect.value = next.name;
    ui.codecDescription.textContent = next.description;
    controls?.dispose();
    controls = new CodecControls(next, ui.knob, (params) => void session.setParams(params, performance.now()).catch(showError));
    if (knobValue !== undefined) controls.setKnob(knobValue);
    // A codec that needs resources (the primitive database) offers them instead of failing.
    primitiveDb.show(next.capabilities.needsDatabase);
    results.setCodec(next);
    void session.setCodec(next, controls.current(), inputAt).catch(showError);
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

  ui.clipSelect.addEventListener('change', () => {
    status.showFileProblems([]);
    openClip(ui.clipSelect.value);
  });
  ui.codecSelect.addEventListener('change', () => selectCodec(ui.codecSelect.value, undefined, performance.now()));
  ui.view.mode.addEventListener('change', () => setMode(ui.view.mode.value as ViewMode));
  ui.view.heat.addEventListener('change', applyHeat);
  ui.view.heatMax.addEventListener('change', applyHeat);
  ui.view.legendBar.style.background = heatLegendGradient();
  window.addEventListener('resize', () => {
    for (const panel of panels) panel.resize();
  });
  watchDropZone(ui.dropZone, ui.fileInput, (files) => {
    const { clips, problems } = droppedClips(files, metadata);
    status.showFileProblems(problems);
    addClipOptions(clips, 'Dropped files');
    if (clips.length > 0) openClip(clips[0].key);
  });

  async function showLibrary(): Promise<void> {
    const index = await fetchLibraryIndex();
    libraryIndex = index;
    ui.clipSelect.replaceChildren(new Option(index.clips.length > 0 ? 'Choose a clip…' : 'No clips listed', ''));
    ui.clipSelect.disabled = index.clips.length === 0;
    addClipOptions(libraryClips(index), index.folder ?? 'Data folder');
    if (index.problems !== undefined) status.showFileProblems(index.problems);
    status.set(
      index.clips.length > 0
        ? `${index.clips.length} clips in the data folder “${index.folder}”. Choose one, or drop your own files.`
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

  /**
   * Once both the clip list and the codecs are known: the shared link's codec and knob, and its
   * clip — else the library's first, unless a clip was picked or dropped meanwhile (the codec
   * then codes that one).
   */
  function restoreSharedState(): void {
    const shared = readShareState(location.search);
    const pickedMeanwhile = session.clipMoved;
    selectCodec(shared.codec ?? DEFAULT_CODEC, shared.knob);
    const first = libraryIndex && libraryClips(libraryIndex)[0]?.key;
    if (shared.clip !== undefined && clipsByKey.has(shared.clip)) openClip(shared.clip);
    else if (!pickedMeanwhile && first !== undefined) openClip(first);
  }

  // Independent on purpose: the listing (and its no-data advice) shows even if the codec fails.
  // Metadata only refines dropped CMU files; without it they are read with default fps/unit.
  fetchClipMetadata().then(
    (meta) => (metadata = meta),
    () => undefined,
  );
  const library = showLibrary().catch((error: unknown) => {
    status.set('Could not read the clip list.');
    showError(error);
  });
  const codecsReady = setUpCodecs().catch((error: unknown) => {
    showError(new Error(`Codec unavailable: ${error instanceof Error ? error.message : String(error)}`));
    throw error;
  });
  Promise.all([library, codecsReady])
    .then(restoreSharedState)
    .catch(showError);

  exposeTestHook(view, session);
}

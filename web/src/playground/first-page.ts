/**
 * The first page: pick or drop a clip, encode it with the wavelet codec at the chosen alpha,
 * and watch original (left) and decoded (right) side by side with the resulting figures.
 */
import { CodecClient, StaleRequestError } from '../codec/codec-client.ts';
import type { SkeletonMotion } from '../codec/codec-protocol.ts';
import type { CodecParams, EvaluationReport } from '../codec/wasm-codec.ts';
import { droppedClips, fetchClipMetadata, fetchLibraryIndex, libraryClips, type LibraryClip } from '../library/clip-library.ts';
import type { ClipMetadataFile } from '../library/clip-metadata.ts';
import { SkeletonView } from '../viewer/skeleton-view.ts';
import { CodecControls } from './codec-controls.ts';
import { watchDropZone } from './drop-zone.ts';
import { formatCm, formatKbps, formatRatio } from './figures.ts';

const FIRST_PAGE_CODEC = 'wavelet';
const ORIGINAL_COLOR = '#5b8def';
const DECODED_COLOR = '#f08a3c';

function byTestId<T extends HTMLElement>(root: Document, id: string): T {
  const element = root.querySelector<T>(`[data-testid="${id}"]`);
  if (element === null) throw new Error(`page is missing [data-testid=${id}]`);
  return element;
}

function byId<T extends HTMLElement>(root: Document, id: string): T {
  const element = root.getElementById(id) as T | null;
  if (element === null) throw new Error(`page is missing #${id}`);
  return element;
}

export function startFirstPage(root: Document): void {
  const ui = {
    status: byTestId<HTMLElement>(root, 'status'),
    error: byTestId<HTMLElement>(root, 'error-message'),
    clipSelect: byTestId<HTMLSelectElement>(root, 'clip-select'),
    dropZone: byTestId<HTMLElement>(root, 'drop-zone'),
    fileInput: byId<HTMLInputElement>(root, 'file-input'),
    canvas: byTestId<HTMLCanvasElement>(root, 'viewer-canvas'),
    playPause: byId<HTMLButtonElement>(root, 'play-pause'),
    figures: {
      cr: byTestId<HTMLElement>(root, 'figure-cr'),
      kbps: byTestId<HTMLElement>(root, 'figure-kbps'),
      errMean: byTestId<HTMLElement>(root, 'figure-err-mean'),
      errMax: byTestId<HTMLElement>(root, 'figure-err-max'),
    },
    knob: {
      slider: byTestId<HTMLInputElement>(root, 'alpha-slider'),
      label: byId<HTMLElement>(root, 'knob-label'),
      value: byId<HTMLOutputElement>(root, 'knob-value'),
      help: byId<HTMLElement>(root, 'knob-help'),
      morePanel: byId<HTMLElement>(root, 'more-params'),
    },
  };

  const client = new CodecClient();
  const view = new SkeletonView(ui.canvas);
  const clipsByKey = new Map<string, LibraryClip>();
  let controls: CodecControls | undefined;
  let loadedKey: string | undefined;
  /** Bumped on every pick, so a slow read of an earlier pick cannot overtake a later one. */
  let pickCount = 0;
  let metadata: ClipMetadataFile = { clips: {} };

  const setStatus = (text: string): void => {
    ui.status.textContent = text;
  };
  const showError = (error: unknown): void => {
    if (error instanceof StaleRequestError) return;
    ui.error.textContent = error instanceof Error ? error.message : String(error);
    ui.error.hidden = false;
  };
  const clearError = (): void => {
    ui.error.textContent = '';
    ui.error.hidden = true;
  };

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
  }

  async function openClip(key: string): Promise<void> {
    const clip = clipsByKey.get(key);
    if (clip === undefined) return;
    const pick = ++pickCount;
    clearError();
    setStatus(`Reading ${clip.label}…`);
    const source = await clip.load();
    if (pick !== pickCount) return;
    const motion = await client.call({ kind: 'loadClip', clipKey: key, source }, 'load');
    if (loadedKey !== undefined && loadedKey !== key) void client.call({ kind: 'releaseClip', clipKey: loadedKey });
    loadedKey = key;
    const fps = clip.fps ?? motion.frameRate;
    // The decoded character starts as a copy of the original until its first evaluation lands.
    view.show(
      [
        { motion, color: ORIGINAL_COLOR },
        { motion, color: DECODED_COLOR },
      ],
      fps,
    );
    setStatus(describeMotion(motion, fps));
    if (controls !== undefined) await evaluate(controls.current());
  }

  async function evaluate(params: CodecParams): Promise<void> {
    if (loadedKey === undefined) return;
    const key = loadedKey;
    const started = performance.now();
    const { report, decoded } = await client.call(
      { kind: 'evaluate', clipKey: key, codec: FIRST_PAGE_CODEC, params },
      'evaluate',
    );
    if (key !== loadedKey) return;
    view.replaceMotion(1, decoded);
    showFigures(report);
    clearError();
    setStatus(`${describeMotion(decoded, decoded.frameRate)} · ${FIRST_PAGE_CODEC} in ${Math.round(performance.now() - started)} ms`);
  }

  function showFigures(report: EvaluationReport): void {
    ui.figures.cr.textContent = formatRatio(report.cr);
    ui.figures.kbps.textContent = formatKbps(report.kbps);
    ui.figures.errMean.textContent = formatCm(report.pos_err_mean_cm);
    ui.figures.errMax.textContent = formatCm(report.pos_err_max_cm);
  }

  ui.clipSelect.addEventListener('change', () => void openClip(ui.clipSelect.value).catch(showError));
  ui.playPause.addEventListener('click', () => {
    view.clock.toggle();
    ui.playPause.textContent = view.clock.isPlaying ? 'Pause' : 'Play';
    ui.playPause.setAttribute('aria-pressed', String(view.clock.isPlaying));
  });
  watchDropZone(ui.dropZone, ui.fileInput, (files) => {
    const { clips, problems } = droppedClips(files, metadata);
    if (problems.length > 0) showError(new Error(problems.join('\n')));
    addClipOptions(clips, 'Dropped files');
    if (clips.length > 0) {
      ui.clipSelect.value = clips[0].key;
      void openClip(clips[0].key).catch(showError);
    }
  });

  async function showLibrary(): Promise<void> {
    const index = await fetchLibraryIndex();
    ui.clipSelect.replaceChildren(new Option(index.clips.length > 0 ? 'Choose a clip…' : 'No clips listed', ''));
    ui.clipSelect.disabled = index.clips.length === 0;
    addClipOptions(libraryClips(index), index.dataDir ?? 'Data folder');
    if (index.problems !== undefined) showError(new Error(index.problems.join('\n')));
    setStatus(
      index.clips.length > 0
        ? `${index.clips.length} clips in ${index.dataDir}. Choose one, or drop your own files.`
        : (index.message ?? 'No clips found.'),
    );
  }

  async function setUpCodec(): Promise<void> {
    const codecs = await client.call({ kind: 'listCodecs' });
    const codec = codecs.find((c) => c.name === FIRST_PAGE_CODEC);
    if (codec === undefined) throw new Error(`the codec module has no "${FIRST_PAGE_CODEC}" codec`);
    controls = new CodecControls(codec, ui.knob, (params) => void evaluate(params).catch(showError));
    // A clip picked while the codec was still loading gets its first evaluation now.
    if (loadedKey !== undefined) await evaluate(controls.current());
  }

  // Independent on purpose: the listing (and its no-data advice) shows even if the codec fails.
  // Metadata only refines dropped CMU files; without it they are read with default fps/unit.
  fetchClipMetadata().then(
    (meta) => (metadata = meta),
    () => undefined,
  );
  showLibrary().catch((error: unknown) => {
    setStatus('Could not read the clip list.');
    showError(error);
  });
  setUpCodec().catch((error: unknown) => showError(new Error(`Codec unavailable: ${error instanceof Error ? error.message : String(error)}`)));
}

function describeMotion(motion: SkeletonMotion, fps: number): string {
  return `${motion.info.name}: ${motion.frameCount} frames, ${motion.jointCount} joints, ${fps} fps`;
}

/** Finds the playground's elements once, failing loudly when the markup lacks one. */

export function byTestId<T extends HTMLElement>(root: Document, id: string): T {
  const element = root.querySelector<T>(`[data-testid="${id}"]`);
  if (element === null) throw new Error(`page is missing [data-testid=${id}]`);
  return element;
}

export function byId<T extends HTMLElement>(root: Document, id: string): T {
  const element = root.getElementById(id) as T | null;
  if (element === null) throw new Error(`page is missing #${id}`);
  return element;
}

export function playgroundElements(root: Document) {
  return {
    status: byTestId<HTMLElement>(root, 'status'),
    busy: byTestId<HTMLElement>(root, 'busy'),
    busyText: byId<HTMLElement>(root, 'busy-text'),
    error: byTestId<HTMLElement>(root, 'error-message'),
    clipSelect: byTestId<HTMLSelectElement>(root, 'clip-select'),
    dropZone: byTestId<HTMLElement>(root, 'drop-zone'),
    fileInput: byId<HTMLInputElement>(root, 'file-input'),
    canvas: byTestId<HTMLCanvasElement>(root, 'viewer-canvas'),
    captions: byId<HTMLElement>(root, 'captions'),
    codecSelect: byTestId<HTMLSelectElement>(root, 'codec-select'),
    codecDescription: byTestId<HTMLElement>(root, 'codec-description'),
    codecNotice: byTestId<HTMLElement>(root, 'codec-notice'),
    figures: {
      cr: byTestId<HTMLElement>(root, 'figure-cr'),
      kbps: byTestId<HTMLElement>(root, 'figure-kbps'),
      errMean: byTestId<HTMLElement>(root, 'figure-err-mean'),
      errMax: byTestId<HTMLElement>(root, 'figure-err-max'),
      latency: byTestId<HTMLElement>(root, 'figure-latency'),
    },
    knob: {
      slider: byTestId<HTMLInputElement>(root, 'alpha-slider'),
      label: byId<HTMLElement>(root, 'knob-label'),
      value: byId<HTMLOutputElement>(root, 'knob-value'),
      help: byId<HTMLElement>(root, 'knob-help'),
      morePanel: byId<HTMLElement>(root, 'more-params'),
    },
    view: {
      mode: byTestId<HTMLSelectElement>(root, 'view-mode'),
      heat: byTestId<HTMLInputElement>(root, 'heat-toggle'),
      heatMax: byTestId<HTMLInputElement>(root, 'heat-max'),
      legend: byId<HTMLElement>(root, 'heat-legend'),
      legendBar: byId<HTMLElement>(root, 'heat-bar'),
      legendTop: byId<HTMLElement>(root, 'heat-top'),
    },
    exports: {
      bvh: byTestId<HTMLButtonElement>(root, 'export-bvh'),
      gltf: byTestId<HTMLButtonElement>(root, 'export-gltf'),
      stream: byTestId<HTMLButtonElement>(root, 'download-stream'),
      copyLink: byTestId<HTMLButtonElement>(root, 'copy-link'),
      shareLink: byTestId<HTMLAnchorElement>(root, 'share-link'),
    },
    timeline: {
      playPause: byTestId<HTMLButtonElement>(root, 'play-pause'),
      stepBack: byTestId<HTMLButtonElement>(root, 'step-back'),
      stepForward: byTestId<HTMLButtonElement>(root, 'step-forward'),
      scrubber: byTestId<HTMLInputElement>(root, 'frame-scrubber'),
      readout: byTestId<HTMLOutputElement>(root, 'frame-readout'),
      speed: byTestId<HTMLSelectElement>(root, 'speed-select'),
      loop: byTestId<HTMLInputElement>(root, 'loop-toggle'),
    },
    sweep: {
      start: byTestId<HTMLButtonElement>(root, 'sweep-start'),
      cancel: byTestId<HTMLButtonElement>(root, 'sweep-cancel'),
      progress: byTestId<HTMLProgressElement>(root, 'sweep-progress'),
      status: byTestId<HTMLElement>(root, 'sweep-status'),
    },
    plots: {
      crKnob: byTestId<HTMLElement>(root, 'plot-cr-knob'),
      errCr: byTestId<HTMLElement>(root, 'plot-err-cr'),
      jointError: byTestId<HTMLElement>(root, 'plot-joint-error'),
    },
    allocation: {
      grouping: byTestId<HTMLSelectElement>(root, 'allocation-grouping'),
      plot: byTestId<HTMLElement>(root, 'plot-allocation'),
      note: byTestId<HTMLElement>(root, 'allocation-note'),
    },
    blend: {
      then: byTestId<HTMLSelectElement>(root, 'blend-then'),
      frames: byTestId<HTMLInputElement>(root, 'blend-frames'),
      boneWeighted: byTestId<HTMLInputElement>(root, 'blend-bone-weighted'),
      join: byTestId<HTMLButtonElement>(root, 'blend-join'),
      summary: byTestId<HTMLElement>(root, 'blend-summary'),
      /** Over the frame scrubber: the transition frames of a joined clip. */
      mark: byTestId<HTMLElement>(root, 'transition-mark'),
    },
    streamingAvailability: byTestId<HTMLElement>(root, 'streaming-availability'),
    crowd: {
      section: byTestId<HTMLDetailsElement>(root, 'crowd-section'),
      count: byTestId<HTMLInputElement>(root, 'crowd-count'),
      share: byTestId<HTMLSelectElement>(root, 'crowd-share'),
      kbps: byTestId<HTMLInputElement>(root, 'crowd-kbps'),
      bound: byTestId<HTMLInputElement>(root, 'crowd-bound'),
      start: byTestId<HTMLButtonElement>(root, 'crowd-start'),
      canvas: byTestId<HTMLCanvasElement>(root, 'crowd-canvas'),
      realTime: byTestId<HTMLElement>(root, 'crowd-realtime'),
      rows: root.querySelector<HTMLTableSectionElement>('[data-testid="crowd-table"] tbody')!,
    },
    streaming: {
      section: byTestId<HTMLDetailsElement>(root, 'streaming-section'),
      source: byTestId<HTMLSelectElement>(root, 'stream-source'),
      sourceKbps: byTestId<HTMLInputElement>(root, 'stream-source-kbps'),
      bound: byTestId<HTMLInputElement>(root, 'stream-bound'),
      window: byTestId<HTMLSelectElement>(root, 'stream-window'),
      mode: byTestId<HTMLSelectElement>(root, 'stream-mode'),
      linkKbps: byTestId<HTMLInputElement>(root, 'stream-link-kbps'),
      linkReadout: byTestId<HTMLOutputElement>(root, 'stream-link-readout'),
      loss: byTestId<HTMLInputElement>(root, 'stream-loss'),
      latency: byTestId<HTMLInputElement>(root, 'stream-latency'),
      jitter: byTestId<HTMLInputElement>(root, 'stream-jitter'),
      startup: byTestId<HTMLInputElement>(root, 'stream-startup'),
      seed: byTestId<HTMLInputElement>(root, 'stream-seed'),
      start: byTestId<HTMLButtonElement>(root, 'stream-start'),
      availability: byTestId<HTMLElement>(root, 'stream-availability'),
      canvas: byTestId<HTMLCanvasElement>(root, 'stream-canvas'),
      summary: byTestId<HTMLElement>(root, 'stream-summary'),
      plot: byTestId<HTMLElement>(root, 'stream-plot'),
    },
  };
}

export type PlaygroundElements = ReturnType<typeof playgroundElements>;

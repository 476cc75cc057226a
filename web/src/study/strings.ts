/**
 * Every participant-facing string the study app itself shows (buttons, progress, loading,
 * pre-flight, pause and error messages), in English. A protocol's `strings` block overrides
 * any of them by key, so a study can run in another language; protocol texts (consent,
 * instructions, questions) are the protocol's own already. `{name}` placeholders are filled
 * per use; an override must keep them (the schema below lists each key's placeholders).
 */
export const DEFAULT_STRINGS = {
  next: 'Next',
  start: 'Start',
  continue: 'Continue',
  breakTitle: 'Break',
  breakMessage: 'Take a short break.',
  partDoneTitle: 'Part {n} of {total} done',
  partDoneMessage: 'Take a short break if you like. The next part works the same way.',
  practiceProgress: 'Practice {n} of {total}',
  trialProgress: 'Trial {n} of {total}',
  trialProgressOpen: 'Trial {n}',
  preparing: 'Preparing…',
  feedbackCorrect: 'Correct: that was the original.',
  feedbackWrong: 'Not quite: the other one was the original.',
  left: 'Left',
  right: 'Right',
  rateBoth: 'Rate A and B',
  loadingTitle: 'Loading the study',
  loadingStarting: 'Starting…',
  loadingCodec: 'Codec',
  loadingClips: 'Motion clips',
  loadingDatabase: 'Primitive database',
  loadingWaiting: 'loading…',
  loadingReady: 'ready',
  loadingOf: '{done} of {total}',
  loadingLoaded: '{done} loaded',
  cannotStartTitle: 'This study cannot start',
  loadFailedAdvice: 'Check your internet connection and reload this page. If it keeps failing, contact the researcher.',
  stoppedTitle: 'The study stopped',
  stoppedAdvice: 'Your answers so far are saved. Reload the page to try again.',
  doneTitle: 'Done',
  storedHere: 'Your answers are stored on this device.',
  sending: 'Sending your answers…',
  sent: 'Your answers are stored and sent.',
  sendStopped: 'Your answers could not be sent ({error}). They are stored on this device: please download them and send the file to the researcher.',
  sendPending: '{pending} of your answers are not sent yet ({error}). Keep this page open and they will be sent; or download them and send the file to the researcher.',
  stillTrying: 'still trying',
  downloadCsv: 'Download CSV',
  downloadJson: 'Download JSON',
  preflightTitle: 'Checking your browser',
  preflightMeasuring: 'Measuring your display. Please keep this tab in front for a moment…',
  preflightPassed: 'Your browser and display are suitable for this study.',
  preflightFullscreen: 'The study runs in fullscreen: Continue switches to it. Stay in fullscreen until the end.',
  preflightFullscreenRequest: 'Continue switches to fullscreen. Please stay in fullscreen until the end.',
  preflightRefusedTitle: 'This study cannot run on this device',
  preflightReturn: 'You can return the study here: {url}',
  'check.webgl2': 'WebGL 2 graphics',
  'check.renderer': 'Graphics run on the graphics card',
  'check.window': 'Window at least {width} × {height}',
  'check.refresh': 'Display refresh rate {min}–{max} Hz',
  'check.desktop': 'Desktop or laptop computer',
  'check.fullscreen': 'Fullscreen available',
  'refused.no-webgl2': 'Your browser does not offer WebGL 2, which draws the motion. Use a current Chrome, Edge, Firefox or Safari with hardware acceleration switched on.',
  'refused.software-renderer': 'Your browser draws graphics without the graphics card ({renderer}), so the motion would not play smoothly. Switch on hardware acceleration in the browser settings, or use another computer.',
  'refused.window-too-small': 'The browser window is {actualWidth} × {actualHeight}; this study needs at least {width} × {height}. Enlarge or maximise the window, then reload this page.',
  'refused.refresh-rate': 'Your display refreshes at about {actual} Hz; this study needs {min}–{max} Hz. Close other programs and tabs and reload, or use another display.',
  'refused.mobile-device': 'This study runs on a desktop or laptop computer only. Please open the link there.',
  'refused.fullscreen-unavailable': 'This study needs fullscreen, which this browser does not allow here. Use a desktop browser outside any embedding page.',
  'refused.fullscreen-declined': 'This study runs in fullscreen only, and the browser did not switch to it. Click Continue again and allow fullscreen.',
  'warned.software-renderer': 'Your browser draws graphics without the graphics card ({renderer}); the motion may stutter. Switching on hardware acceleration helps.',
  calibrationTitle: 'Screen size',
  calibrationText: 'Hold a bank card, ID card or any card of that size flat against the screen, over the grey card. Move the slider until the grey card is exactly as wide as yours, then press Continue.',
  calibrationSlider: 'Card size',
  pausedTitle: 'Paused',
  pausedFullscreen: 'The study is paused because the window left fullscreen. Return to fullscreen to go on.',
  returnToFullscreen: 'Return to fullscreen',
} as const;

export type StringKey = keyof typeof DEFAULT_STRINGS;
export type StudyStrings = Readonly<Record<StringKey, string>>;

/** The placeholders a string uses; an override must use the same ones (checked by validateProtocol). */
export function placeholders(text: string): string[] {
  return [...text.matchAll(/\{([A-Za-z]+)\}/g)].map((m) => m[1]).sort();
}

export const STRINGS_SCHEMA = {
  type: 'object',
  additionalProperties: false,
  description: 'Overrides of the app\'s own participant-facing strings, by key (README "Strings"); {placeholders} must be kept.',
  properties: Object.fromEntries(
    Object.entries(DEFAULT_STRINGS).map(([key, text]) => {
      const names = placeholders(text);
      return [key, { type: 'string', maxLength: 4000, description: names.length === 0 ? text : `${text} (placeholders: ${names.map((n) => `{${n}}`).join(' ')})` }];
    }),
  ),
};

/** The defaults with the protocol's overrides applied. */
export function studyStrings(overrides: Partial<Record<StringKey, string>> | undefined): StudyStrings {
  return { ...DEFAULT_STRINGS, ...overrides };
}

/** Fills `{name}` placeholders; unknown names stay as written. */
export function fill(text: string, values: Record<string, string | number> = {}): string {
  return text.replace(/\{([A-Za-z]+)\}/g, (whole, name: string) => (name in values ? String(values[name]) : whole));
}

/** Overrides whose placeholders differ from the default's (a translation that dropped `{n}`). */
export function placeholderMismatches(overrides: Partial<Record<StringKey, string>>): string[] {
  return Object.entries(overrides).flatMap(([key, text]) => {
    const expected = placeholders(DEFAULT_STRINGS[key as StringKey] ?? '');
    const got = placeholders(text ?? '');
    return expected.join() === got.join() ? [] : [`strings.${key}: uses ${fmt(got)}, the default uses ${fmt(expected)}`];
  });
}

const fmt = (names: string[]) => (names.length === 0 ? 'no placeholders' : names.map((n) => `{${n}}`).join(' '));

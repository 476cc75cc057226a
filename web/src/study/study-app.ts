/**
 * The participant view: `/?study=<protocol id>&participant=<id>`. Renders the phase the
 * StudySession is in; every button goes through the session, which saves before the screen
 * changes. Stimuli come from the codec worker; the next trial's are prepared while the
 * current one plays.
 */
import { CodecClient } from '../codec/codec-client.ts';
import { AttentionMonitor } from './attention.ts';
import { fetchLibraryIndex } from '../library/clip-library.ts';
import { SkeletonView, type SizedFraming } from '../viewer/skeleton-view.ts';
import { button, el, paragraphs } from './dom.ts';
import { FrameTimer } from './frame-timing.ts';
import type { Page, Protocol } from './protocol.ts';
import { siteManifest, siteUrl, type SiteManifest } from '../site/site-manifest.ts';
import { hashAssignment, type Assignment } from './conditions.ts';
import { httpAssign, httpTransport } from './http-transport.ts';
import { LoadingScreen } from './loading-screen.ts';
import { loadProtocol } from './protocol-library.ts';
import { download } from '../site/download.ts';
import { toCsv, toJson } from './results-export.ts';
import type { ResultsTransport } from './results-transport.ts';
import type { SessionRecord, TrialDisplay } from './study-records.ts';
import { StudySession } from './study-session.ts';
import { StudyStore } from './study-store.ts';
import { STUDY_CSS } from './study-styles.ts';
import { CrowdView } from './stimulus-crowd-view.ts';
import { LoadError, StimulusPreparer, type Stimulus } from './stimulus-preparer.ts';
import { UploadSender } from './upload-sender.ts';
import { plannedTestTrials, type TrialSpec } from './trial-plan.ts';
import { figureHeightPx, runCalibration } from './calibration-screen.ts';
import { runPreflight } from './preflight-screen.ts';
import { DEFAULT_STRINGS, fill, studyStrings, type StudyStrings } from './strings.ts';
import { trialControls, trialKind, type TrialResponse } from './trial-kinds/index.ts';
import { wait, type ControlsContext, type TrialStage } from './trial-kinds/trial-kind.ts';

/** Both characters share one colour: nothing on screen hints at which is the original. */
const FIGURE_COLOR = '#c9ced8';

export interface StudyOptions {
  studyId: string;
  participant: string;
  /** Dev/test builds only: expose window.__studyAutomation. */
  automation: boolean;
  /** With automation: enable responses without waiting for the presentation. */
  fast: boolean;
  params: URLSearchParams;
  /** Set when a study platform hosts the page (JATOS): it receives the results and ends the study. */
  host?: StudyHost;
}

/** What a hosting platform (jatos.ts) provides instead of the protocol's receiver and redirect. */
export interface StudyHost {
  transport(session: SessionRecord): ResultsTransport;
  /** Ends the study on the platform; `redirectUrl` is the protocol's, placeholders filled. */
  finish(redirectUrl: string | undefined): void;
  /** Balances condition groups across the platform's participants (JATOS: its batch session data). */
  assign?(session: SessionRecord, protocol: Protocol): Promise<Assignment>;
}

/** How long the completion page waits for the last answers to reach the receiver before it offers to go on. */
const COMPLETION_SEND_MS = 20_000;

export function studyOptions(params: URLSearchParams): StudyOptions {
  const testBuild = import.meta.env.DEV || import.meta.env.MODE === 'test';
  const automation = testBuild && params.get('automation') === '1';
  return {
    studyId: params.get('study') ?? '',
    participant: params.get('participant') ?? '',
    automation,
    fast: automation && params.get('fast') === '1',
    params,
  };
}

/** What the automation hook reads; kept outside the DOM on purpose. */
export interface LiveTrial {
  trial: TrialSpec;
  sequence: number;
  ready: boolean;
}

export async function startStudy(document: Document, options: StudyOptions): Promise<void> {
  const style = el(document, 'style', { text: STUDY_CSS });
  const root = el(document, 'main', { className: 'study', testId: 'study' });
  document.head.append(style);
  document.body.replaceChildren(root);
  document.title = 'Study';
  // The protocol's strings once it is loaded; its own loading errors are told in the defaults.
  let strings: StudyStrings = DEFAULT_STRINGS;
  const fail = (error: unknown) => {
    const advice = error instanceof LoadError ? strings.loadFailedAdvice : null;
    root.replaceChildren(el(document, 'div', { className: 'card' }, [
      el(document, 'h1', { text: strings.cannotStartTitle }),
      el(document, 'p', { className: 'error', testId: 'study-error', text: error instanceof Error ? error.message : String(error) }),
      advice === null ? null : el(document, 'p', { className: 'muted', text: advice }),
    ]));
  };
  try {
    if (!/^[A-Za-z0-9_.-]{1,128}$/.test(options.participant)) throw new Error('participant: the link needs &participant=<id> (letters, digits, _ . -)');
    const [{ protocol, hash, site }, manifest] = await Promise.all([loadProtocol(options.studyId), siteManifest()]);
    strings = studyStrings(protocol.strings);
    const recruitment = Object.fromEntries((protocol.recruitment?.params ?? []).flatMap((name) => {
      const value = options.params.get(name);
      return value === null ? [] : [[name, value]];
    }));
    const transport = transportFor(manifest, protocol.upload, options.host);
    const store = await StudyStore.open();
    const session = await StudySession.open(store, {
      protocol, protocolHash: hash, participant: options.participant, recruitment, uploads: transport !== null, assign: assignerFor(manifest, protocol, options.host),
    });
    const sender = transport === null ? null : new UploadSender(store, () => session.record, transport(session.record));
    if (sender !== null) {
      // Answers left unsent by an earlier page go out now; a hidden or closing page sends what is pending once more.
      sender.kick();
      document.addEventListener('visibilitychange', () => {
        if (document.visibilityState === 'hidden') void sender.flush();
      });
      window.addEventListener('pagehide', () => void sender.flush());
    }

    // Before consent and before the downloads: a machine the study cannot run on stops here.
    const returnUrl = protocol.environment?.returnUrl;
    const preflight = await runPreflight({
      document,
      root,
      requirements: protocol.environment,
      strings,
      returnUrl: returnUrl === undefined ? undefined : fillRecruitment(returnUrl, recruitment),
      refused: async (reasons, report) => {
        await session.recordRefusal(reasons, report);
        sender?.kick();
      },
    });
    await session.recordEnvironment(preflight.report, preflight.verdict);
    sender?.kick();
    const height = protocol.presentation.figureHeight;
    if (height !== undefined && height.unit !== 'px' && session.record.pxPerCm === undefined) {
      await session.recordCalibration(await runCalibration(document, root, strings));
    }

    const index = await fetchLibraryIndex();
    const preparer = new StimulusPreparer(new CodecClient(), protocol, index, site.database);
    const clipBytes = protocol.stimuli.clips.map((c) => index.clips.find((e) => e.id === c.file)?.stream?.bytes ?? null);
    const loading = new LoadingScreen(document, root, [
      { step: 'codec', bytes: manifest.codec?.bytes ?? null },
      { step: 'clips', bytes: clipBytes.every((b) => b !== null) ? clipBytes.reduce((a, b) => a! + b!, 0) : null },
      ...(preparer.needsDatabase() ? [{ step: 'database' as const, bytes: site.database?.bytes ?? null }] : []),
    ], strings);
    await preparer.load((progress) => loading.update(progress));

    const app = new StudyApp(document, root, session, preparer, options, sender, strings);
    // The constant condition lets a production build drop the hook's module entirely.
    if ((import.meta.env.DEV || import.meta.env.MODE === 'test') && options.automation) {
      const { installAutomation } = await import('./automation.ts');
      installAutomation(window, session, () => app.live, sender);
    }
    await app.render();
  } catch (error) {
    fail(error);
  }
}

/** Fills `{PARAM}` placeholders of a protocol URL from the recruitment params. */
function fillRecruitment(url: string, recruitment: Record<string, string>): string {
  return url.replace(/\{([A-Za-z0-9_]+)\}/g, (_, name: string) => encodeURIComponent(recruitment[name] ?? ''));
}

/**
 * Who balances condition groups: the hosting platform, the self-hosted receiver (`api/assign`,
 * beside `api/records`), or, where there is neither or it cannot answer, the hash rule
 * (conditions.ts).
 */
function assignerFor(manifest: SiteManifest, protocol: Protocol, host: StudyHost | undefined): ((session: SessionRecord) => Promise<Assignment>) | undefined {
  const fallback = (session: SessionRecord) => hashAssignment(protocol, session.participant);
  if (manifest.receiver === 'jatos' && host?.assign !== undefined) return (session) => host.assign!(session, protocol).catch(() => fallback(session));
  const { upload } = protocol;
  if (manifest.receiver !== 'protocol' || upload === undefined) return undefined;
  const url = new URL('assign', siteUrl(upload.url)).href;
  return (session) => httpAssign(url, session).catch(() => fallback(session));
}

/** Who receives this session's results: the hosting platform, the protocol's receiver, or nobody. */
function transportFor(manifest: SiteManifest, upload: { url: string } | undefined, host: StudyHost | undefined): ((session: SessionRecord) => ResultsTransport) | null {
  if (manifest.receiver === 'jatos') {
    if (host === undefined) throw new Error('site.json: this package runs inside JATOS, but jatos.js is not on the page');
    return (session) => host.transport(session);
  }
  if (manifest.receiver === 'protocol' && upload !== undefined) return (session) => httpTransport(siteUrl(upload.url), session.writeKey);
  return null;
}

class StudyApp {
  live: LiveTrial | null = null;
  private readonly stage: HTMLElement;
  private readonly canvas: HTMLCanvasElement;
  private readonly grey: HTMLElement;
  private readonly stageLabel: HTMLElement;
  private view: SkeletonView | null = null;
  private crowdView: CrowdView | null = null;
  private readonly timer = new FrameTimer();
  private presentationToken = 0;
  private keyHandler: ((event: KeyboardEvent) => void) | null = null;
  private readonly attention: AttentionMonitor;
  /** The trial the attention counts belong to: they start afresh only when another trial is shown. */
  private attentionTrial: string | null = null;

  constructor(
    private readonly document: Document,
    private readonly root: HTMLElement,
    private readonly session: StudySession,
    private readonly preparer: StimulusPreparer,
    private readonly options: StudyOptions,
    private readonly sender: UploadSender | null,
    private readonly strings: StudyStrings,
  ) {
    this.attention = new AttentionMonitor(document);
    if (this.pausesOutsideFullscreen()) {
      this.attention.onFullscreenExit(() => {
        if (this.session.currentTrial() !== null) void this.render();
      });
      this.attention.onFullscreenReturn(() => {
        this.attention.setPaused(false);
        void this.render();
      });
    }
    this.canvas = el(document, 'canvas', { testId: 'study-canvas' });
    this.grey = el(document, 'div', { className: 'grey-card' });
    this.stageLabel = el(document, 'div', { className: 'stage-label' });
    this.stage = el(document, 'div', { className: 'stage' }, [this.canvas, this.grey, this.stageLabel]);
  }

  private get protocol(): Protocol {
    return this.session.protocol;
  }

  /** The protocol pauses the trials while the page is out of fullscreen. */
  private pausesOutsideFullscreen(): boolean {
    const env = this.protocol.environment;
    return env !== undefined && env.fullscreen !== 'off' && env.pauseOutsideFullscreen;
  }

  async render(): Promise<void> {
    this.live = null;
    this.presentationToken++;
    this.setKeys(null);
    const { phase } = this.session;
    const p = this.protocol;
    const t = this.strings;
    if (this.session.currentTrial() !== null && this.pausesOutsideFullscreen() && !this.attention.fullscreen) {
      this.attention.setPaused(true);
      this.page({ title: t.pausedTitle, paragraphs: [t.pausedFullscreen] }, [button(this.document, t.returnToFullscreen, 'resume-fullscreen', () => {
        void this.document.documentElement.requestFullscreen().catch(() => undefined);
      })]);
    } else if (phase === 'consent') {
      this.page(p.consent, [button(this.document, p.consent.acceptLabel, 'consent-accept', () => this.act(() => this.session.acceptConsent()))]);
    } else if (phase === 'instructions') {
      const i = this.session.record.instructionPage;
      const last = i + 1 >= p.instructions.length;
      this.page(p.instructions[i], [button(this.document, last ? t.start : t.next, last ? 'start' : 'next', () => this.act(() => this.session.continue()))]);
    } else if (phase === 'break') {
      this.page({ title: t.breakTitle, paragraphs: [p.breaks?.message ?? t.breakMessage] }, [button(this.document, t.continue, 'next', () => this.act(() => this.session.continue()))]);
    } else if (phase === 'next-part') {
      const { parts } = this.session.base;
      const n = (this.session.record.partIndex ?? 0) + 1;
      const title = fill(t.partDoneTitle, { n, total: parts?.items.length ?? n });
      this.page({ title, paragraphs: [parts?.message ?? t.partDoneMessage] }, [button(this.document, t.continue, 'next', () => this.act(() => this.session.continue()))]);
    } else if (phase === 'debrief' && p.debrief !== undefined) {
      this.page(p.debrief, [button(this.document, t.next, 'next', () => this.act(() => this.session.continue()))]);
    } else if (phase === 'completion') {
      await this.complete();
    } else {
      await this.showTrial(this.session.currentTrial()!);
    }
  }

  /** Runs a session step (it stores before it resolves), hands what it queued to the sender, then shows the next screen. */
  private act(step: () => Promise<void>): void {
    step()
      .then(() => {
        this.sender?.kick();
        return this.render();
      })
      .catch((error: unknown) => this.showError(error));
  }

  private page(page: Page, actions: HTMLElement[]): void {
    this.root.replaceChildren(el(this.document, 'div', { className: 'card' }, [
      el(this.document, 'h1', { text: page.title }),
      ...paragraphs(this.document, page.paragraphs),
      el(this.document, 'div', { className: 'controls' }, actions),
    ]));
  }

  /** Answers stay stored; the participant sees why the study stopped (a reload retries). */
  private showError(error: unknown): void {
    this.presentationToken++;
    this.live = null;
    this.root.replaceChildren(el(this.document, 'div', { className: 'card' }, [
      el(this.document, 'h1', { text: this.strings.stoppedTitle }),
      el(this.document, 'p', { className: 'error', testId: 'study-error', text: error instanceof Error ? error.message : String(error) }),
      el(this.document, 'p', { className: 'muted', text: this.strings.stoppedAdvice }),
    ]));
  }

  private progress(trial: TrialSpec): HTMLElement {
    const planned = plannedTestTrials({ protocol: this.protocol, participant: this.session.record.participant });
    const t = this.strings;
    const n = trial.index + 1;
    const label = trial.block === 'training'
      ? fill(t.practiceProgress, { n, total: this.protocol.training?.trials.length ?? 0 })
      : planned !== null ? fill(t.trialProgress, { n, total: planned }) : fill(t.trialProgressOpen, { n });
    const fraction = trial.block === 'training' || planned === null ? null : trial.index / planned;
    return el(this.document, 'div', {}, [
      el(this.document, 'div', { className: 'muted', testId: 'progress', text: label }),
      fraction === null ? null : el(this.document, 'div', { className: 'progress' }, [el(this.document, 'div', { attrs: { style: `width:${(100 * fraction).toFixed(1)}%` } })]),
    ]);
  }

  private async showTrial(trial: TrialSpec): Promise<void> {
    const token = this.presentationToken;
    const status = el(this.document, 'p', { className: 'muted', testId: 'trial-status', text: this.strings.preparing });
    const controls = el(this.document, 'div', { className: 'controls' });
    this.grey.hidden = true;
    this.stageLabel.textContent = '';
    this.root.replaceChildren(this.progress(trial), el(this.document, 'h1', { text: trial.question }), this.stage, status, controls);
    const kind = trialKind(trial.kind);
    if (kind.view === 'crowd') this.crowdView ??= new CrowdView(this.canvas, FIGURE_COLOR);
    else this.view ??= new SkeletonView(this.canvas);
    const stimulus = await this.preparer.prepare(trial);
    if (token !== this.presentationToken) return;
    // Prepare the possible next trials while this one plays.
    for (const next of this.session.upcomingTrials()) void this.preparer.prepare(next).catch(() => undefined);
    status.textContent = '';
    if (this.attentionTrial !== trial.id) {
      this.attention.reset();
      this.attentionTrial = trial.id;
    }
    const presentedAt = new Date().toISOString();
    this.timer.start();
    let enabledAt = performance.now();
    const submit = (response: TrialResponse) => {
      if (this.live === null || this.live.trial.id !== trial.id || !this.live.ready) return;
      this.live = { ...this.live, ready: false };
      const timing = this.timer.stop();
      const rtMs = performance.now() - enabledAt;
      this.act(async () => {
        const record = await this.session.answer(trial, {
          response, rtMs, timing, presentedAt, cr: stimulus.test.cr, databaseSha256: stimulus.databaseSha256,
          display: this.display(), attention: this.attention.current(),
        });
        // Practice feedback (protocol training.feedback), shown after the answer is stored.
        if (record !== null && record.block === 'training' && record.correct !== null && this.protocol.training?.feedback === true) {
          status.textContent = record.correct ? this.strings.feedbackCorrect : this.strings.feedbackWrong;
          await wait(this.options.fast ? 0 : 1500);
        }
      });
    };
    const context: ControlsContext = { document: this.document, protocol: this.protocol, setKeys: (handler) => this.setKeys(handler), strings: this.strings };
    const { elements, enable } = trialControls(trial.kind, context, trial, submit);
    controls.append(...elements);
    this.live = { trial, sequence: this.session.record.answered, ready: false };
    const ready = () => {
      if (token !== this.presentationToken) return;
      enabledAt = performance.now();
      enable();
      this.live = { trial, sequence: this.session.record.answered, ready: true };
    };
    const presentation = kind.present(this.stageFor(stimulus, token), trial, stimulus, this.protocol);
    if (this.options.fast) ready();
    else void presentation.then(ready);
  }

  /** The stage as this trial's kind sees it; `token` tells it when the screen has moved on. */
  private stageFor(stimulus: Stimulus, token: number): TrialStage {
    return {
      showFigures: (motions) => this.view!.show(motions.map((motion) => ({ motion, color: FIGURE_COLOR })), stimulus.fps, this.framing()),
      showCrowd: (members) => this.crowdView!.show(members, stimulus.fps),
      grey: (shown) => {
        this.grey.hidden = !shown;
      },
      label: (text) => {
        this.stageLabel.textContent = text;
      },
      loopMs: () => ((this.protocol.presentation.loops ?? 1) * 1000 * stimulus.original.frameCount) / stimulus.fps,
      current: () => token === this.presentationToken,
      strings: this.strings,
    };
  }

  /** The protocol's figure size, in CSS px, for the view (none: the view frames the figures itself). */
  private framing(): SizedFraming | undefined {
    const height = this.protocol.presentation.figureHeight;
    return height === undefined ? undefined : { figureHeightPx: figureHeightPx(height, this.session.record.pxPerCm) };
  }

  /** How the trial is shown right now: the window, the stage canvas in device px, fullscreen or not. */
  private display(): TrialDisplay {
    const win = this.document.defaultView!;
    return {
      viewportWidth: win.innerWidth,
      viewportHeight: win.innerHeight,
      canvasWidthPx: this.canvas.width,
      canvasHeightPx: this.canvas.height,
      fullscreen: this.attention.fullscreen,
      figureHeightPx: this.view?.achievedFigureHeightPx ?? null,
      pxPerCm: this.session.record.pxPerCm ?? null,
    };
  }

  private setKeys(handler: ((event: KeyboardEvent) => void) | null): void {
    if (this.keyHandler !== null) this.document.removeEventListener('keydown', this.keyHandler);
    this.keyHandler = handler;
    if (handler !== null) this.document.addEventListener('keydown', handler);
  }

  /**
   * The end: every answer is stored here already; waits (a while) for the receiver to have
   * them all before it ends the study on the platform or redirects, so a participant who
   * leaves at once still leaves the researcher everything.
   */
  private async complete(): Promise<void> {
    const d = this.document;
    const p = this.protocol;
    const records = await this.session.trials();
    const t = this.strings;
    const status = el(d, 'p', { className: 'muted', testId: 'completion-status', text: t.storedHere });
    const fileBase = `${p.id}-${this.session.record.participant}`;
    const controls = el(d, 'div', { className: 'controls' }, [
      button(d, t.downloadCsv, 'export-csv', () => download(d, `${fileBase}.csv`, toCsv(records), 'text/csv')),
      button(d, t.downloadJson, 'export-json', () => download(d, `${fileBase}.json`, toJson(records), 'application/json')),
    ]);
    this.root.replaceChildren(el(d, 'div', { className: 'card' }, [el(d, 'h1', { text: t.doneTitle }), el(d, 'p', { text: p.completion.message }), status, controls]));
    const recruitment = this.session.record.recruitment;
    const redirectUrl = p.completion.redirectUrl === undefined ? undefined : fillRecruitment(p.completion.redirectUrl, recruitment);
    const finish = () => {
      if (this.options.host !== undefined) this.options.host.finish(redirectUrl);
      else if (redirectUrl !== undefined) window.location.assign(redirectUrl);
    };
    const sender = this.sender;
    if (sender === null) return finish();
    status.textContent = t.sending;
    if (await sender.drain(COMPLETION_SEND_MS)) {
      status.textContent = t.sent;
      return finish();
    }
    const { pending, lastError, state } = sender.current();
    status.textContent = state === 'stopped'
      ? fill(t.sendStopped, { error: lastError ?? '' })
      : fill(t.sendPending, { pending, error: lastError ?? t.stillTrying });
    const onward = button(d, t.continue, 'completion-continue', finish);
    controls.append(onward);
    const stop = sender.onChange((now) => {
      if (now.pending === 0 && now.state === 'idle') {
        stop();
        status.textContent = t.sent;
        onward.remove();
        finish();
      }
    });
  }
}

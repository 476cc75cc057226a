/**
 * The page inside JATOS 3.x (a `package:jatos` build): which protocol this component runs, who
 * the participant is, where the answers go and how the run ends. Only the part of jatos.js's
 * API this app uses is typed here (JATOS 3.11 jatos.js, result-data.js, study-run.js).
 *
 * The packaged index.html loads `jatos.js` before the app, so `window.jatos` exists from the
 * start; its data (component input, URL query parameters, component list) is there once
 * `jatos.onLoad` fires, after jatos.js fetched `initData`.
 */
import type { ResultsTransport } from './results-transport.ts';
import type { StudyHost } from './study-app.ts';
import { TransportError } from './results-transport.ts';
import type { UploadBatch } from './upload-wire.ts';

/** A jatos.js promise: jQuery-Deferred-like in every 3.x version, and a thenable. */
type JatosPromise = PromiseLike<unknown>;

export interface JatosComponentInfo {
  uuid: string;
  title: string;
  active: boolean;
  /** 1-based, as `jatos.componentPos`. */
  position: number;
}

/** The subset of `window.jatos` the app uses. */
export interface JatosApi {
  onLoad(callback: () => void): void;
  /** JSON input of the running component (JATOS ≥ 3.8 also names it `componentInput`). */
  componentJsonInput: unknown;
  /** Query parameters of the study link that started this run (`initData.urlQueryParameters`). */
  urlQueryParameters: Record<string, string>;
  studyResultId?: string | number;
  studyResultUuid?: string;
  componentPos: number;
  componentList: JatosComponentInfo[];
  /** POST `…/resultData`: appends to this component result's data. */
  appendResultData(data: string): JatosPromise;
  /** Moves on to the next active component (or ends the study after the last one). */
  startNextComponent(): void;
  /** Ends the study run (FINISHED) and shows JATOS's end page (or the study's end redirect). */
  endStudy(): void;
  /** Ends the study run, then goes to `url` (e.g. Prolific's completion link). */
  endStudyAndRedirect(url: string): void;
}

/** The recruitment parameters a study link may carry (Prolific's names). */
export const RECRUITMENT_PARAMS = ['PROLIFIC_PID', 'STUDY_ID', 'SESSION_ID'] as const;

export interface JatosStudyStart {
  api: JatosApi;
  protocolId: string;
  participant: string;
  recruitment: Record<string, string>;
  /**
   * The study link's query parameters with `study` and `participant` set: what
   * `studyOptions(params)` (study-app.ts) reads from `location.search` outside JATOS, where
   * the component page's own URL (`/publix/<run>/<component>/start`) carries none.
   */
  params: URLSearchParams;
  /** False while an active component follows this one. */
  last: boolean;
}

/** `window.jatos` when the page runs inside JATOS, else null. */
export function jatosApi(target: object = globalThis): JatosApi | null {
  const api = (target as { jatos?: unknown }).jatos;
  return typeof api === 'object' && api !== null && typeof (api as JatosApi).onLoad === 'function' ? (api as JatosApi) : null;
}

/** Participant: `participant` from the study link, else `PROLIFIC_PID`, else one per JATOS study run. */
export function jatosParticipant(api: JatosApi): string {
  const query = api.urlQueryParameters ?? {};
  const run = api.studyResultId ?? api.studyResultUuid;
  const participant = query.participant || query.PROLIFIC_PID || (run === undefined ? '' : `jatos-${run}`);
  if (participant === '') throw new Error('JATOS: no participant id (no participant or PROLIFIC_PID in the study link, and no study result id)');
  return participant;
}

/** The protocol id the component's JSON input names (`{ "protocol": "<id>" }`, set by package:jatos). */
export function jatosProtocolId(api: JatosApi): string {
  const input = api.componentJsonInput as { protocol?: unknown } | null | undefined;
  const id = input?.protocol;
  if (typeof id !== 'string' || id === '') {
    throw new Error(`JATOS: this component's JSON input names no protocol; set it to {"protocol": "<id>"} in the component's properties (it is ${JSON.stringify(input ?? null)})`);
  }
  return id;
}

/**
 * Waits for jatos.js (`jatos.onLoad`) and reads what the app needs to start. Resolves null
 * when the page is not inside JATOS; rejects with a readable message when JATOS never
 * finishes loading or the component names no protocol.
 */
export async function jatosSession(target: object = globalThis, timeoutMs = 30_000): Promise<JatosStudyStart | null> {
  const api = jatosApi(target);
  if (api === null) return null;
  await new Promise<void>((resolve, reject) => {
    const timer = setTimeout(() => reject(new Error(`JATOS: jatos.js did not finish loading within ${timeoutMs / 1000} s (is the JATOS server reachable?)`)), timeoutMs);
    api.onLoad(() => {
      clearTimeout(timer);
      resolve();
    });
  });
  const protocolId = jatosProtocolId(api);
  const participant = jatosParticipant(api);
  const query = api.urlQueryParameters ?? {};
  const recruitment = Object.fromEntries(RECRUITMENT_PARAMS.flatMap((name) => (query[name] === undefined ? [] : [[name, query[name]]])));
  const params = new URLSearchParams(query);
  params.set('study', protocolId);
  params.set('participant', participant);
  const last = !api.componentList.some((c) => c.active && c.position > api.componentPos);
  return { api, protocolId, participant, recruitment, params, last };
}

/** Batches go to `jatos.appendResultData`, one JSON line each; JATOS concatenates them into the component result's data. */
export function jatosTransport(api: JatosApi): ResultsTransport {
  return {
    describe: 'jatos.appendResultData',
    // jatos.js queues its requests itself (its HTTP loop), so `final` needs nothing extra.
    async send(batch: UploadBatch): Promise<void> {
      try {
        await api.appendResultData(`${JSON.stringify(batch)}\n`);
      } catch (error) {
        const reason = error instanceof Error ? error.message : typeof error === 'string' ? error : JSON.stringify(error);
        throw new TransportError(`JATOS did not store the answers (${reason})`, null);
      }
    },
  };
}

/**
 * Ends this component once its answers are stored: the next protocol's component when one
 * follows, else the end of the study run, going on to `redirectUrl` (the protocol's
 * `completion.redirectUrl`, placeholders already filled by study-app.ts) if there is one.
 */
export function endInJatos(start: JatosStudyStart, redirectUrl: string | undefined): void {
  if (!start.last) start.api.startNextComponent();
  else if (redirectUrl !== undefined) start.api.endStudyAndRedirect(redirectUrl);
  else start.api.endStudy();
}

/** What study-app.ts's `StudyOptions.host` takes: JATOS receives the answers and ends the run. */
export function jatosHost(start: JatosStudyStart): StudyHost {
  const transport = jatosTransport(start.api);
  return { transport: () => transport, finish: (redirectUrl) => endInJatos(start, redirectUrl) };
}

/**
 * The page inside JATOS 3.x (a `package:jatos` build): which protocol this component runs, who
 * the participant is, where the answers go, how the run ends, and balanced condition groups
 * kept in JATOS's batch session. Only the part of jatos.js's API this app uses is typed here
 * (JATOS 3.11 jatos.js, result-data.js, study-run.js, channels.js).
 *
 * The packaged index.html loads `jatos.js` before the app, so `window.jatos` exists from the
 * start; its data (component input, URL query parameters, component list) is there once
 * `jatos.onLoad` fires, after jatos.js fetched `initData`.
 */
import { assignmentGroups, balancedChoice, type Assignment } from './conditions.ts';
import type { Protocol } from './protocol.ts';
import type { ResultsTransport } from './results-transport.ts';
import type { StudyHost } from './study-app.ts';
import type { SessionRecord } from './study-records.ts';
import { TransportError } from './results-transport.ts';
import type { SessionHeader, UploadBatch } from './upload-wire.ts';

/** A jatos.js promise: jQuery-Deferred-like in every 3.x version, and a thenable. */
type JatosPromise = PromiseLike<unknown>;

export interface JatosComponentInfo {
  uuid: string;
  title: string;
  active: boolean;
  /** 1-based, as `jatos.componentPos`. */
  position: number;
}

/**
 * The batch session: JSON shared by every study run of the batch. Reads see jatos.js's local
 * copy; each write is one JSON Patch operation sent over the batch channel, which JATOS
 * refuses (the promise rejects) when `batchSessionVersioning` is on and another run changed
 * the data first.
 */
export interface JatosBatchSession {
  /**
   * The value at a JSON Pointer, undefined when its last field is missing; jatos.js (its
   * fast-json-patch `getValueByPointer`) throws when a field on the way is missing.
   */
  find(pointer: string): unknown;
  add(pointer: string, value: unknown): JatosPromise;
  replace(pointer: string, value: unknown): JatosPromise;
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
  batchSession: JatosBatchSession;
  /** Read when a patch is sent: true sends the local version, which JATOS checks (default true). */
  batchSessionVersioning: boolean;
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

/**
 * The batch session's field for this app's condition assignments:
 * `{ "<protocolId>@<protocolHash>": { "<sessionId>": BatchAssignment } }`, so protocols and
 * their revisions balance separately and a researcher's own batch-session fields stay apart.
 */
export const CONDITIONS_FIELD = 'mocapConditions';

/** One session's place in a group (times in ms since the epoch, by the participant's clock). */
export interface BatchAssignment {
  condition: string;
  assignedAt: number;
  /** Last time a batch of this session's answers reached JATOS (at most every LAST_SEEN_EVERY_MS). */
  lastSeenAt: number;
  finished: boolean;
}

/** How often stored answers refresh `lastSeenAt`: each refresh is broadcast to every open run of the batch. */
export const LAST_SEEN_EVERY_MS = 30_000;
/** Tries of a versioned write before the assignment gives up (study-app.ts then falls back to the hash rule). */
export const ASSIGN_ATTEMPTS = 10;

export interface JatosHostOptions {
  /** Wall clock in ms; injectable so tests can pass the abandon timeout. */
  now?: () => number;
}

/** Before try `attempt` of a refused write: random, so runs that collided do not collide again in step. */
const backoff = (attempt: number) => new Promise<void>((resolve) => setTimeout(resolve, Math.random() * 150 * attempt));

const token = (key: string) => key.replace(/~/g, '~0').replace(/\//g, '~1');
const protocolPointer = (s: Pick<SessionHeader, 'protocolId' | 'protocolHash'>) => `/${CONDITIONS_FIELD}/${token(`${s.protocolId}@${s.protocolHash}`)}`;
const sessionPointer = (s: Pick<SessionHeader, 'protocolId' | 'protocolHash' | 'sessionId'>) => `${protocolPointer(s)}/${token(s.sessionId)}`;

/** This protocol's places and this session's, read through the one field that always may be missing (see `find`). */
function placesIn(api: JatosApi, s: Pick<SessionHeader, 'protocolId' | 'protocolHash' | 'sessionId'>) {
  const all = api.batchSession.find(`/${CONDITIONS_FIELD}`) as Record<string, Record<string, BatchAssignment>> | undefined;
  const places = all?.[`${s.protocolId}@${s.protocolHash}`];
  return { all, places, own: places?.[s.sessionId] };
}

/** A balanced session keeps its place while it is finished or was heard from within the timeout. */
function holdsPlace(entry: BatchAssignment, nowMs: number, abandonAfterMs: number): boolean {
  return entry.finished || nowMs - entry.lastSeenAt < abandonAfterMs;
}

/** Sends one patch with `batchSessionVersioning` set for it (jatos.js reads the flag as it sends). */
function sendPatch(api: JatosApi, versioning: boolean, send: (b: JatosBatchSession) => JatosPromise): JatosPromise {
  const before = api.batchSessionVersioning;
  api.batchSessionVersioning = versioning;
  try {
    return send(api.batchSession);
  } finally {
    api.batchSessionVersioning = before;
  }
}

/**
 * Balanced assignment through the batch session: reads the live places of this protocol from
 * jatos.js's copy, takes `balancedChoice`, and writes this session's entry with a versioned
 * patch, so of two runs that chose from the same data only the first is stored; the other
 * reads again (its copy has meanwhile received the winner's patch) and chooses anew. The
 * missing levels of the field are created by the same single patch.
 */
async function assignInBatch(api: JatosApi, session: SessionRecord, protocol: Protocol, now: () => number): Promise<Assignment> {
  // The conditions' groups, or the parts' orders.
  const { groups, abandonAfterMinutes } = assignmentGroups(protocol)!;
  const abandonAfterMs = abandonAfterMinutes * 60_000;
  let reason = '';
  for (let attempt = 1; attempt <= ASSIGN_ATTEMPTS; attempt++) {
    if (attempt > 1) await backoff(attempt);
    const { all, places, own } = placesIn(api, session);
    if (own !== undefined) return { condition: own.condition, method: 'balanced' };
    const at = now();
    const live = new Map<string, number>();
    for (const entry of Object.values(places ?? {})) if (holdsPlace(entry, at, abandonAfterMs)) live.set(entry.condition, (live.get(entry.condition) ?? 0) + 1);
    const entry: BatchAssignment = { condition: balancedChoice(groups, live), assignedAt: at, lastSeenAt: at, finished: false };
    const [pointer, value] =
      places !== undefined ? [sessionPointer(session), entry]
      : all !== undefined ? [protocolPointer(session), { [session.sessionId]: entry }]
      : [`/${CONDITIONS_FIELD}`, { [`${session.protocolId}@${session.protocolHash}`]: { [session.sessionId]: entry } }];
    try {
      await sendPatch(api, true, (b) => b.add(pointer, value));
      return { condition: entry.condition, method: 'balanced' };
    } catch (error) {
      reason = typeof error === 'string' ? error : error instanceof Error ? error.message : JSON.stringify(error);
    }
  }
  throw new Error(`JATOS batch session: no place stored after ${ASSIGN_ATTEMPTS} tries (${reason})`);
}

/**
 * After a batch of answers is stored: refreshes the session's `lastSeenAt` (at most every
 * LAST_SEEN_EVERY_MS) and sets `finished` when the batch carries the `finished` event. Only the
 * session itself writes its entry, so the patch goes unversioned (JATOS applies it to the latest
 * data) and cannot lose to another run's write. Sessions without an entry (no balanced
 * conditions, or assigned by the hash rule) write nothing.
 */
async function touchInBatch(api: JatosApi, batch: UploadBatch, now: () => number): Promise<void> {
  const pointer = sessionPointer(batch.session);
  const entry = placesIn(api, batch.session).own;
  if (entry === undefined) return;
  const finished = entry.finished || batch.records.some((r) => r.kind === 'event' && r.event === 'finished');
  const at = now();
  if (finished === entry.finished && at - entry.lastSeenAt < LAST_SEEN_EVERY_MS) return;
  await sendPatch(api, false, (b) => b.replace(pointer, { ...entry, lastSeenAt: at, finished }));
}

/**
 * What study-app.ts's `StudyOptions.host` takes: JATOS receives the answers, balances condition
 * groups in its batch session and ends the run. Batch-session writes go one at a time (jatos.js
 * refuses a second versioned patch while one is pending).
 */
export function jatosHost(start: JatosStudyStart, options: JatosHostOptions = {}): StudyHost {
  const { api } = start;
  const now = options.now ?? Date.now;
  let writes: Promise<unknown> = Promise.resolve();
  const serial = <T>(write: () => Promise<T>): Promise<T> => {
    const result = writes.then(write);
    writes = result.catch(() => undefined);
    return result;
  };
  const answers = jatosTransport(api);
  const transport: ResultsTransport = {
    describe: answers.describe,
    async send(batch, sendOptions) {
      await answers.send(batch, sendOptions);
      // The answers are stored; a lost refresh only risks the place looking abandoned later.
      await serial(() => touchInBatch(api, batch, now)).catch((error: unknown) => console.warn('JATOS batch session: last-seen not updated', error));
    },
  };
  return {
    transport: () => transport,
    finish: (redirectUrl) => endInJatos(start, redirectUrl),
    assign: (session, protocol) => serial(() => assignInBatch(api, session, protocol, now)),
  };
}

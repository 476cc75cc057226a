/**
 * A JATOS test double: imports a `.jzip` and runs its study the way JATOS 3.11 (jatos.js
 * 3.11.3) does, for the parts this app uses. Followed from JATOS/JATOS:
 *
 * - import: modules/common/app/utils/common/StudyUploadUnmarshaller.java (one `.jas`,
 *   `version` ≤ 3, `data` the study), ImportExportService (the one folder of the zip holds the
 *   study assets, moved to `dirName`);
 * - routes: modules/publix/conf/publix.routes (`/publix/:studyCode` study link,
 *   `/publix/:srUuid/:compUuid/start`, `…/initData`, `POST …/resultData`,
 *   `POST /publix/:srUuid/studySessionData`, `GET /publix/:srUuid/end`, assets and `jatos.js`
 *   via `/publix/:srUuid/:compUuid/*file`, StudyAssets.viaStudyPath);
 * - states: controllers/publix/Publix.java and services/publix/PublixUtils.java: a run starts
 *   STARTED; `startComponent` finishes the previous component result (FINISHED, or RELOADED /
 *   FAIL when the same component starts again and is (not) reloadable) and creates a new one
 *   STARTED; `initData` puts study and component result in DATA_RETRIEVED; appended result data
 *   is concatenated to the current component result's data; `end` with successful=true finishes
 *   every open component result and the study result (FINISHED, confirmation code), else FAIL;
 * - the batch channel, as JATOS's recent 3.x sources have it (the publix `batch` package:
 *   BatchChannelActor, BatchDispatcher, BatchActionHandler, BatchActionMsgBuilder; the Batch
 *   model's `batchSessionData` "{}" and `batchSessionVersion` 1): the WebSocket
 *   `/publix/:srUuid/batch/open`; jatos.js's `{"action":"READY"}` registers the channel and is
 *   answered `OPENED` with the session data and version; `{"heartbeat":"ping"}` gets a pong;
 *   `SESSION` (`id`, `patches`, `version`, `versioning`) is refused with `SESSION_FAIL` (and
 *   `errorMsg`) when versioning is on and the version is not the stored one, or when the JSON
 *   Patch does not apply; else the patched data is stored, the version goes up by one, every
 *   channel of the batch gets `SESSION` with the patches and the new version, then the sender
 *   `SESSION_ACK`. A study run that ends gets `CLOSED` on its channel. Node handles one
 *   message at a time, so JATOS's compare-and-set retries for unversioned patches never run.
 *   The WebSocket is the `ws` package's server. JATOS applies the patches with its own (JVM)
 *   JSON Patch library; the double applies them with fast-json-patch, the library jatos.js
 *   loads in the page, with each operation validated against the data (a missing parent or
 *   target, a failed `test`, a bad index: refused, nothing stored). So what is stored and
 *   refused follows RFC 6902, while the refusal's `errorMsg` text is fast-json-patch's, not
 *   JATOS's.
 *
 * Left out (this app uses none of it): group channels, result files, abort, study session data
 * beyond storing it, worker types other than General Multiple, preview (PRE) runs, several
 * batches (every run is in the one default batch).
 */
import { randomUUID } from 'node:crypto';
import { mkdtemp, mkdir, readFile, rm, writeFile } from 'node:fs/promises';
import { createRequire } from 'node:module';
import { tmpdir } from 'node:os';
import path from 'node:path';
import { fileURLToPath } from 'node:url';
import Fastify, { type FastifyReply } from 'fastify';
import fastifyStatic from '@fastify/static';
import jsonpatch, { type Operation } from 'fast-json-patch';
import { unzipSync } from 'fflate';
import { WebSocketServer, type WebSocket } from 'ws';

export type StudyState = 'STARTED' | 'DATA_RETRIEVED' | 'FINISHED' | 'FAIL';
export type ComponentState = 'STARTED' | 'DATA_RETRIEVED' | 'FINISHED' | 'RELOADED' | 'FAIL';

interface Component {
  id: number;
  uuid: string;
  title: string;
  htmlFilePath: string;
  reloadable: boolean;
  active: boolean;
  jsonData: string | null;
}

interface Study {
  id: number;
  uuid: string;
  title: string;
  dirName: string;
  jsonData: string | null;
  componentList: Component[];
}

export interface ComponentResult {
  id: number;
  componentUuid: string;
  state: ComponentState;
  /** Everything appended, in order (JATOS stores the concatenation). */
  data: string;
  /** Each appended body as it arrived, to see how often the page appended. */
  appends: string[];
}

export interface StudyResult {
  id: number;
  uuid: string;
  state: StudyState;
  urlQueryParameters: Record<string, string>;
  studySessionData: string;
  componentResults: ComponentResult[];
  confirmationCode: string | null;
  message: string | null;
}

export interface JatosDouble {
  /** e.g. `http://127.0.0.1:41234` */
  origin: string;
  study: Study;
  /** The General Multiple study link with the given query parameters. */
  studyLink(query?: Record<string, string>): string;
  studyResults(): StudyResult[];
  /** The default batch's session as JATOS stores it, and how many patches it refused for a stale version. */
  batchSession(): { data: unknown; version: number; versionConflicts: number };
  close(): Promise<void>;
}

const HERE = path.dirname(fileURLToPath(import.meta.url));
/** fast-json-patch's browser bundle: a plain script that defines the global `jsonpatch`. */
const FAST_JSON_PATCH_JS = createRequire(import.meta.url).resolve('fast-json-patch/dist/fast-json-patch.min.js');

/**
 * What the double serves as `jatos.js`: fast-json-patch's browser bundle, then the double's
 * jatos.js, as one script (real jatos.js loads the same bundle as a script of its own first).
 */
export async function doubleJatosJs(): Promise<string> {
  const [patch, jatos] = await Promise.all([readFile(FAST_JSON_PATCH_JS, 'utf8'), readFile(path.join(HERE, 'jatos.js'), 'utf8')]);
  return `${patch}\n${jatos}`;
}

/** The data after the patches, validated operation by operation; throws with the reason when one cannot apply. */
function applyBatchPatches(data: unknown, patches: Operation[]): unknown {
  return jsonpatch.applyPatch(data, patches, true).newDocument;
}
/** Study.SERIAL_VERSION in JATOS 3.x: newer `.jas` files are refused. */
const SERIAL_VERSION = 3;

/** Unpacks a `.jzip` as JATOS's importer does; throws with JATOS's reasons for a refusal. */
async function importStudy(jzip: string, assetsRoot: string): Promise<Study> {
  const entries = unzipSync(new Uint8Array(await readFile(jzip)));
  const names = Object.keys(entries).filter((n) => !n.endsWith('/'));
  const jas = names.filter((n) => !n.includes('/') && n.endsWith('.jas'));
  if (jas.length !== 1) throw new Error(`import: the archive needs exactly one .jas file at its top (found ${jas.length})`);
  const folders = new Set(names.filter((n) => n.includes('/')).map((n) => n.split('/')[0]));
  if (folders.size !== 1) throw new Error(`import: the archive needs exactly one study assets folder (found ${[...folders].join(', ') || 'none'})`);
  const file = JSON.parse(new TextDecoder().decode(entries[jas[0]])) as { version: string | number; data: Omit<Study, 'id'> };
  if (Number(file.version) > SERIAL_VERSION) throw new Error('import: study version too new');
  if (Number(file.version) !== SERIAL_VERSION) throw new Error(`import: unsupported study version ${file.version}`);
  const study: Study = { ...file.data, id: 1, componentList: file.data.componentList.map((c, i) => ({ ...c, id: i + 1 })) };
  if (!/^[^\s*?"\\/,`<>|:~!§$%&]+$/.test(study.dirName)) throw new Error(`import: illegal study assets folder name "${study.dirName}"`);
  const [folder] = folders;
  for (const name of names.filter((n) => n.startsWith(`${folder}/`))) {
    // JATOS moves the zip's folder to dirName, whatever the folder was called.
    const target = path.join(assetsRoot, study.dirName, name.slice(folder.length + 1));
    await mkdir(path.dirname(target), { recursive: true });
    await writeFile(target, entries[name]);
  }
  for (const c of study.componentList) {
    if (!names.includes(`${folder}/${c.htmlFilePath}`)) throw new Error(`import: component "${c.title}": HTML file ${c.htmlFilePath} does not exist in the study assets`);
  }
  return study;
}

export async function startJatosDouble(jzip: string): Promise<JatosDouble> {
  const assetsRoot = await mkdtemp(path.join(tmpdir(), 'jatos-double-'));
  const study = await importStudy(jzip, assetsRoot);
  const studyCode = randomUUID().replace(/-/g, '').slice(0, 11);
  const results: StudyResult[] = [];
  let nextComponentResultId = 1;
  const batch = { data: '{}', version: 1, versionConflicts: 0 };
  /** Open batch channels by study result uuid; registered once jatos.js said READY. */
  const channels = new Map<string, { peer: WebSocket; registered: boolean }>();
  const sockets = new WebSocketServer({ noServer: true });
  // jatos.js posts result data as text/plain: Fastify's own text parser gives the body as a string.
  const app = Fastify({ logger: false });
  await app.register(fastifyStatic, { root: path.join(assetsRoot, study.dirName), serve: false });

  const runOf = (uuid: string) => results.find((r) => r.uuid === uuid);
  const componentOf = (uuid: string) => study.componentList.find((c) => c.uuid === uuid);
  const done = (r: StudyResult) => r.state === 'FINISHED' || r.state === 'FAIL';
  const componentDone = (cr: ComponentResult) => cr.state === 'FINISHED' || cr.state === 'RELOADED' || cr.state === 'FAIL';
  /** PublixUtils.retrieveCurrentComponentResult: the last one, unless it is done. */
  const current = (r: StudyResult) => {
    const last = r.componentResults.at(-1);
    return last === undefined || componentDone(last) ? undefined : last;
  };
  const finish = (r: StudyResult, successful: boolean, message: string | null) => {
    if (successful) {
      for (const cr of r.componentResults) if (!componentDone(cr)) cr.state = 'FINISHED';
      r.confirmationCode = randomUUID();
    }
    r.state = successful ? 'FINISHED' : 'FAIL';
    r.message = message;
    r.studySessionData = '';
    // BatchDispatcher.poisonChannel: the run's channel is told CLOSED and closed.
    const channel = channels.get(r.uuid);
    channel?.peer.send(JSON.stringify({ action: 'CLOSED' }));
    channel?.peer.close();
  };
  const refuse = (reply: FastifyReply, status: number, message: string) => reply.code(status).type('text/plain').send(message);

  // The study link (General Multiple worker): a new study result, then its first active component.
  app.get<{ Params: { code: string }; Querystring: Record<string, string> }>('/publix/:code', async (request, reply) => {
    if (request.params.code !== studyCode) return refuse(reply, 404, `No study link with code ${request.params.code}`);
    const first = study.componentList.find((c) => c.active);
    if (first === undefined) return refuse(reply, 404, 'The study has no active components');
    const run: StudyResult = {
      id: results.length + 1,
      uuid: randomUUID(),
      state: 'STARTED',
      urlQueryParameters: { ...request.query },
      studySessionData: '{}',
      componentResults: [],
      confirmationCode: null,
      message: null,
    };
    results.push(run);
    return reply.redirect(`/publix/${run.uuid}/${first.uuid}/start`, 303);
  });

  app.get<{ Params: { sr: string; comp: string } }>('/publix/:sr/:comp/start', async (request, reply) => {
    const run = runOf(request.params.sr);
    const component = componentOf(request.params.comp);
    if (run === undefined || component === undefined) return refuse(reply, 400, 'Unknown study result or component');
    if (done(run)) return refuse(reply, 403, 'This study run is already finished');
    if (!component.active) return refuse(reply, 403, `Component ${component.id} is not active`);
    const last = run.componentResults.at(-1);
    if (last !== undefined && !componentDone(last)) {
      if (last.componentUuid !== component.uuid) last.state = 'FINISHED';
      else if (component.reloadable) last.state = 'RELOADED';
      else {
        last.state = 'FAIL';
        finish(run, false, `Component ${component.id} is not allowed to be reloaded.`);
        return refuse(reply, 403, run.message!);
      }
    }
    run.componentResults.push({ id: nextComponentResultId++, componentUuid: component.uuid, state: 'STARTED', data: '', appends: [] });
    const position = study.componentList.indexOf(component) + 1;
    const ids = new URLSearchParams({
      studyId: String(study.id), studyResultId: String(run.id), studyResultUuid: run.uuid, componentId: String(component.id),
      componentResultId: String(run.componentResults.at(-1)!.id), componentPos: String(position), workerType: 'GeneralMultiple',
    });
    reply.header('set-cookie', `JATOS_IDS_${run.id}=${encodeURIComponent(ids.toString())}; Path=/`);
    // StudyAssets.retrieveComponentHtmlFile: never cached (a cached page would confuse the study flow).
    reply.header('cache-control', 'no-cache, no-store');
    return reply.sendFile(component.htmlFilePath, { cacheControl: false });
  });

  app.get<{ Params: { sr: string; comp: string } }>('/publix/:sr/:comp/initData', async (request, reply) => {
    const run = runOf(request.params.sr);
    const component = componentOf(request.params.comp);
    if (run === undefined || component === undefined) return refuse(reply, 400, 'Unknown study result or component');
    const cr = current(run);
    if (done(run) || cr === undefined) return refuse(reply, 403, 'No running component');
    run.state = 'DATA_RETRIEVED';
    cr.state = 'DATA_RETRIEVED';
    return {
      studySessionData: run.studySessionData,
      studyProperties: { id: study.id, uuid: study.uuid, title: study.title, dirName: study.dirName, studyInput: study.jsonData },
      batchProperties: { id: 1, title: 'Default', batchInput: null },
      componentList: study.componentList.map((c, i) => ({ id: c.id, uuid: c.uuid, title: c.title, active: c.active, reloadable: c.reloadable, position: i + 1 })),
      componentProperties: { id: component.id, uuid: component.uuid, title: component.title, htmlFilePath: component.htmlFilePath, reloadable: component.reloadable, componentInput: component.jsonData },
      urlQueryParameters: run.urlQueryParameters,
      studyCode,
    };
  });

  app.post<{ Params: { sr: string; comp: string }; Body: string }>('/publix/:sr/:comp/resultData', async (request, reply) => {
    const run = runOf(request.params.sr);
    if (run === undefined || componentOf(request.params.comp) === undefined) return refuse(reply, 400, 'Unknown study result or component');
    const cr = current(run);
    if (done(run) || cr === undefined) return refuse(reply, 403, 'Impossible to put result data to component result');
    if (typeof request.body !== 'string') return refuse(reply, 400, 'Result data empty');
    cr.data += request.body;
    cr.appends.push(request.body);
    return reply.type('text/plain').send(' ');
  });

  app.post<{ Params: { sr: string }; Body: string }>('/publix/:sr/studySessionData', async (request, reply) => {
    const run = runOf(request.params.sr);
    if (run === undefined || done(run)) return refuse(reply, 403, 'No running study');
    run.studySessionData = String(request.body ?? '');
    return reply.type('text/plain').send(' ');
  });

  app.get<{ Params: { sr: string }; Querystring: { successful?: string; message?: string } }>('/publix/:sr/end', async (request, reply) => {
    const run = runOf(request.params.sr);
    if (run === undefined) return refuse(reply, 400, 'Unknown study result');
    const successful = request.query.successful !== 'false';
    if (!done(run)) finish(run, successful, request.query.message ?? null);
    if (request.headers['x-requested-with'] === 'XMLHttpRequest') return reply.type('text/plain').send(' ');
    return reply.redirect(`/publix/${run.uuid}/final/endPage.html`, 303);
  });

  app.get<{ Params: { sr: string } }>('/publix/:sr/final/endPage.html', async (request, reply) => {
    const run = runOf(request.params.sr);
    const code = run?.confirmationCode ?? '';
    return reply.type('text/html').send(`<!doctype html><title>End</title><p data-testid="jatos-end">The study is finished.</p><p>Confirmation code: <span data-testid="confirmation-code">${code}</span></p>`);
  });

  // JATOS serves its own icon at /favicon.ico; a page without an icon link (the end page) asks for it.
  app.get('/favicon.ico', async (_request, reply) => reply.code(204).send());

  app.get<{ Params: { sr: string; comp: string; '*': string } }>('/publix/:sr/:comp/*', async (request, reply) => {
    const file = request.params['*'];
    if (file === 'jatos.js') return reply.type('application/javascript').send(await doubleJatosJs());
    if (runOf(request.params.sr) === undefined) return refuse(reply, 400, `A study result ${request.params.sr} doesn't exist.`);
    return reply.sendFile(decodeURIComponent(file));
  });

  /** BatchActionHandler.tryUpdate for one `SESSION` message; the answers in the order JATOS sends them. */
  const sessionAction = (msg: { id: number; version: number; versioning: boolean; patches: Operation[] }, sender: WebSocket) => {
    const fail = (errorMsg: string) => sender.send(JSON.stringify({ action: 'SESSION_FAIL', id: msg.id, version: batch.version, errorMsg }));
    if (msg.versioning && msg.version !== batch.version) {
      batch.versionConflicts++;
      return fail(`Version mismatch (client version: ${msg.version}, current: ${batch.version}).`);
    }
    let patched: unknown;
    try {
      patched = applyBatchPatches(JSON.parse(batch.data), msg.patches);
    } catch (error) {
      // fast-json-patch's JsonPatchError adds the operation and the whole document on further lines.
      return fail(`Failed to apply patch: ${String((error as Error).message).split('\n')[0]}`);
    }
    batch.data = JSON.stringify(patched);
    batch.version++;
    const update = JSON.stringify({ action: 'SESSION', patches: msg.patches, version: batch.version });
    for (const channel of channels.values()) if (channel.registered) channel.peer.send(update);
    sender.send(JSON.stringify({ action: 'SESSION_ACK', id: msg.id, version: batch.version }));
  };

  app.server.on('upgrade', (request, socket, head) => {
    const match = /^\/publix\/([^/]+)\/batch\/open$/.exec(new URL(request.url ?? '', 'http://x').pathname);
    const run = match === null ? undefined : runOf(match[1]);
    if (run === undefined || done(run)) return void socket.end('HTTP/1.1 403 Forbidden\r\n\r\n');
    // ws answers a request that is not a valid WebSocket handshake with 400 itself.
    sockets.handleUpgrade(request, socket, head, (peer) => {
      // One channel per study run: the next component's page replaces the previous page's.
      channels.get(run.uuid)?.peer.close();
      const channel = { peer, registered: false };
      channels.set(run.uuid, channel);
      peer.on('close', () => {
        if (channels.get(run.uuid) === channel) channels.delete(run.uuid);
      });
      // A broken frame from the page: ws closes the connection (then 'close' above).
      peer.on('error', () => peer.terminate());
      peer.on('message', (data, isBinary) => {
        // jatos.js sends text frames only.
        if (isBinary) return;
        let msg: Record<string, unknown>;
        try {
          msg = JSON.parse(data.toString()) as Record<string, unknown>;
        } catch {
          return peer.send(JSON.stringify({ action: 'ERROR', errorMsg: 'Invalid JSON' }));
        }
        if (msg.action === 'READY') {
          channel.registered = true;
          return peer.send(JSON.stringify({ action: 'OPENED', data: JSON.parse(batch.data), version: batch.version }));
        }
        if ('heartbeat' in msg) return peer.send(JSON.stringify({ heartbeat: 'pong' }));
        if (msg.action === 'SESSION') return sessionAction(msg as never, peer);
        peer.send(JSON.stringify({ action: 'ERROR', errorMsg: `Unknown action ${String(msg.action)}` }));
      });
    });
  });

  const origin = await app.listen({ host: '127.0.0.1', port: 0 });
  return {
    origin,
    study,
    studyLink: (query = {}) => `${origin}/publix/${studyCode}${Object.keys(query).length > 0 ? `?${new URLSearchParams(query)}` : ''}`,
    studyResults: () => structuredClone(results),
    batchSession: () => ({ data: JSON.parse(batch.data) as unknown, version: batch.version, versionConflicts: batch.versionConflicts }),
    async close() {
      for (const channel of channels.values()) channel.peer.close();
      sockets.close();
      await app.close();
      await rm(assetsRoot, { recursive: true, force: true });
    },
  };
}

/**
 * The self-hosted study server: serves one built study folder at a URL prefix and receives
 * its results (web/deploy/DEPLOY.md, "Results on the wire" and "The receiver").
 *
 * Participants can only add records to their own session: a batch must name a protocol this
 * build serves, every record must belong to the batch's session, and the session's write key
 * (stored as a hash on first sight) must match. Reading anything back takes the researcher's
 * admin token. Every refusal is `{ error }` JSON naming the problem, and stores nothing.
 */
import { createHash, timingSafeEqual } from 'node:crypto';
import { readFileSync, realpathSync } from 'node:fs';
import path from 'node:path';
import fastifyRateLimit from '@fastify/rate-limit';
import fastifyStatic from '@fastify/static';
import Fastify, { type FastifyInstance, type FastifyReply, type FastifyRequest, type FastifyServerOptions } from 'fastify';
import { assignmentGroups } from '../src/study/conditions.ts';
import { validateProtocol } from '../src/study/protocol.ts';
import { assignRequestSchema, eventRecordIdProblem, uploadBatchSchema, type AssignAnswer, type AssignRequest, type UploadBatch } from '../src/study/upload-wire.ts';
import { ResultsDb, SessionMismatch, type BalancedGroups, type ExportFormat } from './results-db.ts';

export interface StudyServerLimits {
  /** Largest request body in bytes (413 above); a browser batch stays below 60 000. */
  bodyBytes: number;
  /** Batches per minute per write key (429 above). */
  batchesPerMinute: number;
}

const DEFAULT_LIMITS: StudyServerLimits = { bodyBytes: 256 * 1024, batchesPerMinute: 120 };

export interface StudyServerOptions {
  /** A folder `npm run build:study` wrote (it has a site.json). */
  dir: string;
  dbFile: string;
  /** URL path the folder is served at, e.g. `/studies/et/`; default `/`. */
  prefix?: string;
  adminToken: string;
  limits?: Partial<StudyServerLimits>;
  logger?: FastifyServerOptions['logger'];
  /** Wall clock in ms (default Date.now); tests move it past a protocol's abandon timeout. */
  now?: () => number;
}

/** The receiver's refusal of a batch, before anything is stored. */
interface Refusal {
  status: 400 | 403 | 404 | 422;
  error: string;
}

/** Protocol id → the hashes this build serves it with, from site.json. */
type ServedProtocols = ReadonlyMap<string, ReadonlySet<string>>;

/** `<protocol id>\n<hash>` → its balanced condition groups, for the protocols that declare them. */
type ServedConditions = ReadonlyMap<string, BalancedGroups>;

/**
 * A Fastify app serving `dir` and receiving into `dbFile`; the caller listens. Closing the app
 * closes the database.
 */
export async function createStudyServer(options: StudyServerOptions): Promise<FastifyInstance> {
  const prefix = normalisePrefix(options.prefix ?? '/');
  const limits = { ...DEFAULT_LIMITS, ...options.limits };
  if (options.adminToken === '') throw new Error('the admin token must not be empty');
  const { protocols, conditions } = readServedProtocols(options.dir);
  const now = options.now ?? Date.now;
  refuseDbInside(options.dir, options.dbFile);
  const db = ResultsDb.open(options.dbFile);
  const adminHash = sha256(options.adminToken);

  const app = Fastify({
    logger: options.logger ?? false,
    // Fastify's defaults strip unknown properties and coerce types; the wire schema means them as refusals.
    ajv: { customOptions: { removeAdditional: false, coerceTypes: false, useDefaults: false } },
  });
  app.addHook('onClose', async () => db.close());
  // Batches are application/json only: Fastify would otherwise read text/plain bodies as strings.
  app.removeContentTypeParser('text/plain');
  app.setErrorHandler((error: Error & { statusCode?: number }, request, reply) => {
    const status = error.statusCode ?? 500;
    if (status >= 500) {
      request.log.error(error);
      return reply.code(500).send({ error: 'internal error; see the server log' });
    }
    return reply.code(status).send({ error: error.message });
  });
  app.setNotFoundHandler((request, reply) =>
    reply.code(404).send({ error: `nothing at ${request.method} ${request.url.split('?')[0]}` }),
  );
  app.addHook('onSend', async (_request, reply) => {
    reply.header('x-content-type-options', 'nosniff');
  });

  await app.register(fastifyRateLimit, { global: false });
  const api = `${prefix}api/`;

  /** Researcher routes: the admin token, or 401 before anything is read. */
  const requireAdmin = async (request: FastifyRequest, reply: FastifyReply): Promise<FastifyReply | undefined> => {
    const token = bearerToken(request);
    if (token !== null && timingSafeEqual(sha256(token), adminHash)) return undefined;
    return reply.code(401).send({ error: 'this needs the admin token: Authorization: Bearer <token>' });
  };

  // Per write key (a session), or per address before a session has one.
  const rateLimit = {
    max: limits.batchesPerMinute,
    timeWindow: 60_000,
    keyGenerator: (request: FastifyRequest) => request.headers.authorization ?? `ip ${request.ip}`,
    errorResponseBuilder: (_request: FastifyRequest, context: { max: number; after: string }) =>
      Object.assign(new Error(`more than ${context.max} batches a minute for this session; retry in ${context.after}`), {
        statusCode: 429,
      }),
  };

  app.post(
    `${api}records`,
    { bodyLimit: limits.bodyBytes, schema: { body: uploadBatchSchema() }, config: { rateLimit } },
    async (request, reply) => {
      const key = bearerToken(request);
      if (key === null) return reply.code(401).send({ error: 'Authorization: Bearer <write key> is missing' });
      const batch = request.body as UploadBatch;
      const refusal = refuseBatch(batch, protocols);
      if (refusal !== null) return reply.code(refusal.status).send({ error: refusal.error });
      try {
        return db.storeBatch(batch, sha256(key), new Date(now()).toISOString());
      } catch (error) {
        if (error instanceof SessionMismatch) return reply.code(403).send({ error: error.message });
        throw error;
      }
    },
  );

  app.post(
    `${api}assign`,
    { bodyLimit: 16 * 1024, schema: { body: assignRequestSchema() }, config: { rateLimit } },
    async (request, reply) => {
      const key = bearerToken(request);
      if (key === null) return reply.code(401).send({ error: 'Authorization: Bearer <write key> is missing' });
      const { session } = request.body as AssignRequest;
      const refusal = refuseBatch({ version: 1, session, records: [] }, protocols);
      if (refusal !== null) return reply.code(refusal.status).send({ error: refusal.error });
      const balanced = conditions.get(`${session.protocolId}\n${session.protocolHash}`);
      if (balanced === undefined) return reply.code(422).send({ error: `protocol ${JSON.stringify(session.protocolId)} has no balanced conditions` });
      try {
        const answer: AssignAnswer = { condition: db.assign(session, sha256(key), balanced, now()), method: 'balanced' };
        return answer;
      } catch (error) {
        if (error instanceof SessionMismatch) return reply.code(403).send({ error: error.message });
        throw error;
      }
    },
  );

  const exportRoute = (format: ExportFormat, type: string) => async (_request: FastifyRequest, reply: FastifyReply) =>
    reply.type(type).header('cache-control', 'no-store').send(db.exportText(format));
  app.get(`${api}export.csv`, { onRequest: requireAdmin }, exportRoute('csv', 'text/csv; charset=utf-8'));
  app.get(`${api}export.json`, { onRequest: requireAdmin }, exportRoute('json', 'application/json; charset=utf-8'));
  app.get(`${api}sessions`, { onRequest: requireAdmin }, async (_request, reply) =>
    reply.header('cache-control', 'no-store').send(db.sessions()),
  );
  // Anything else under api/ is not a file of the folder, and a GET of it still needs the token.
  app.all(`${api}*`, async (request, reply) => {
    const refused = request.method === 'GET' || request.method === 'HEAD' ? await requireAdmin(request, reply) : undefined;
    return refused ?? reply.callNotFound();
  });

  const root = path.resolve(options.dir);
  await app.register(fastifyStatic, {
    root,
    prefix,
    index: ['index.html'],
    list: false,
    dotfiles: 'ignore',
    cacheControl: false,
    setHeaders: (reply, file) => {
      reply.header('cache-control', cachePolicy(path.relative(root, file)));
    },
  });
  // Without the slash the page's relative URLs would resolve one folder up.
  if (prefix !== '/') {
    app.get(prefix.slice(0, -1), async (request, reply) => {
      const query = request.url.slice(prefix.length - 1);
      return reply.redirect(`${prefix}${query}`, 301);
    });
  }
  return app;
}

/**
 * Vite's `assets/` and the content-addressed `primitive-db/` never change under one name;
 * everything else (index.html, site.json, protocols, clips) is revalidated on every load.
 */
function cachePolicy(relativeFile: string): string {
  const [top] = relativeFile.split(path.sep);
  return top === 'assets' || top === 'primitive-db' ? 'public, max-age=31536000, immutable' : 'no-cache';
}

/**
 * Why a schema-valid batch is refused, or null: a time or number the schema admits but the
 * database cannot order by, a protocol that is not this build's, or a record that does not
 * belong to its session.
 */
function refuseBatch(batch: UploadBatch, protocols: ServedProtocols): Refusal | null {
  const { session } = batch;
  // The schema's date-time admits times Date cannot read (leap seconds); sessions are ordered by this one.
  if (Number.isNaN(Date.parse(session.startedAt))) return { status: 400, error: 'session.startedAt is not a readable time' };
  const hashes = protocols.get(session.protocolId);
  if (hashes === undefined) {
    const served = [...protocols.keys()].map((id) => JSON.stringify(id)).join(', ');
    return { status: 404, error: `unknown protocol id ${JSON.stringify(session.protocolId)}; this build serves ${served}` };
  }
  if (!hashes.has(session.protocolHash)) {
    return {
      status: 422,
      error: `session.protocolHash ${session.protocolHash} is not this build's protocol ${JSON.stringify(session.protocolId)}`,
    };
  }
  if (session.sessionKey !== `${session.protocolId}/${session.participant}`) {
    return { status: 403, error: 'session.sessionKey is not <protocolId>/<participant>' };
  }
  for (const [i, record] of batch.records.entries()) {
    const at = `records[${i}]`;
    if (record.kind === 'event') {
      const problem = eventRecordIdProblem(session.sessionId, record.event, record.recordId);
      if (problem !== null) return { status: 403, error: `${at}.recordId ${problem}` };
      continue;
    }
    const { trial } = record;
    // The schema's integer admits 1e20; the database orders by sequence as a 64-bit integer.
    if (!Number.isSafeInteger(trial.sequence)) return { status: 400, error: `${at}.trial.sequence is not a safe integer` };
    if (record.recordId !== trial.trialId) return { status: 403, error: `${at}.recordId differs from its trial.trialId` };
    if (!trial.trialId.startsWith(`${session.sessionKey}/`)) {
      return { status: 403, error: `${at}.trial.trialId does not start with the session's sessionKey/` };
    }
    for (const field of ['sessionKey', 'participant', 'protocolId', 'protocolHash', 'sessionId'] as const) {
      if (trial[field] !== session[field]) return { status: 403, error: `${at}.trial.${field} differs from session.${field}` };
    }
  }
  return null;
}

/**
 * The protocols of a study build, from its site.json, and the balanced condition groups of
 * those that declare them (from the protocol files the build wrote); throws when `dir` is not
 * a build.
 */
function readServedProtocols(dir: string): { protocols: ServedProtocols; conditions: ServedConditions } {
  const file = path.join(dir, 'site.json');
  let site: { kind?: unknown; protocols?: unknown };
  try {
    site = JSON.parse(readFileSync(file, 'utf8')) as typeof site;
  } catch (error) {
    const reason = (error as NodeJS.ErrnoException).code === 'ENOENT' ? 'it has no site.json' : `${file}: ${(error as Error).message}`;
    throw new Error(`${dir} is not a study build (npm run build:study): ${reason}`);
  }
  if (site.kind !== 'mocap-perception-lab-site' || !Array.isArray(site.protocols)) {
    throw new Error(`${file} is not a study site manifest (kind "mocap-perception-lab-site" with a protocols list)`);
  }
  const protocols = new Map<string, Set<string>>();
  const conditions = new Map<string, BalancedGroups>();
  for (const entry of site.protocols as { id?: unknown; hash?: unknown; file?: unknown }[]) {
    if (typeof entry?.id !== 'string' || typeof entry.hash !== 'string') {
      throw new Error(`${file}: every protocols[] entry needs a string id and hash`);
    }
    protocols.set(entry.id, (protocols.get(entry.id) ?? new Set()).add(entry.hash));
    const balanced = typeof entry.file === 'string' ? balancedGroupsOf(path.join(dir, entry.file)) : null;
    if (balanced !== null) conditions.set(`${entry.id}\n${entry.hash}`, balanced);
  }
  return { protocols, conditions };
}

/** A protocol file's balanced groups (its conditions, or its parts' orders), or null when it has none (or is not readable as a protocol: the page will say so). */
function balancedGroupsOf(protocolFile: string): BalancedGroups | null {
  let raw: unknown;
  try {
    raw = JSON.parse(readFileSync(protocolFile, 'utf8'));
  } catch {
    return null;
  }
  const result = validateProtocol(raw);
  const groups = result.ok ? assignmentGroups(result.protocol) : null;
  if (groups === null || groups.assignment !== 'balanced') return null;
  return { groups: groups.groups, abandonAfterMs: groups.abandonAfterMinutes * 60_000 };
}

/** A database inside the served folder would be downloadable by anyone. */
function refuseDbInside(dir: string, dbFile: string): void {
  const served = realpathSync(dir);
  let dbDir: string;
  try {
    dbDir = realpathSync(path.dirname(path.resolve(dbFile)));
  } catch {
    throw new Error(`cannot open results database ${dbFile}: its folder does not exist`);
  }
  const relative = path.relative(served, dbDir);
  if (relative === '' || (!relative.startsWith('..') && !path.isAbsolute(relative))) {
    throw new Error(`the results database ${dbFile} must not be inside the served folder ${dir}`);
  }
}

/** `/`, `/studies/et/`: a leading and a trailing slash, plain path segments between. */
export function normalisePrefix(prefix: string): string {
  const withSlashes = `/${prefix}/`.replace(/\/+/g, '/');
  const segments = withSlashes.split('/').slice(1, -1);
  if (segments.some((s) => s === '.' || s === '..' || !/^[A-Za-z0-9._~-]+$/.test(s))) {
    throw new Error(`--prefix ${prefix}: use a URL path of plain segments, like /studies/et/`);
  }
  return withSlashes;
}

function bearerToken(request: FastifyRequest): string | null {
  const match = /^Bearer +(\S+) *$/i.exec(request.headers.authorization ?? '');
  return match === null ? null : match[1];
}

function sha256(text: string): Buffer {
  return createHash('sha256').update(text).digest();
}

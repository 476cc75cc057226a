/**
 * The self-hosted receiver (web/server/study-server.ts, results-db.ts and their CLIs) as a
 * browser and a researcher meet it: a real server on 127.0.0.1, a real SQLite file, a small
 * study folder written here. Every refusal is checked to leave the database as it was.
 */
import { spawn, type ChildProcess } from 'node:child_process';
import { createHash, randomUUID } from 'node:crypto';
import { mkdirSync, mkdtempSync, readFileSync, rmSync, writeFileSync } from 'node:fs';
import http from 'node:http';
import { tmpdir } from 'node:os';
import path from 'node:path';
import { createInterface } from 'node:readline';
import Database from 'better-sqlite3';
import type { FastifyInstance } from 'fastify';
import fc from 'fast-check';
import { afterAll, beforeAll, describe, expect, it } from 'vitest';
import { RESULT_COLUMNS } from '../../web/src/study/record-schema.ts';
import { parseCsv, parseResults } from '../../web/src/study/results-export.ts';
import type { TrialRecord } from '../../web/src/study/study-records.ts';
import type { OutboxRecord, SessionHeader, UploadBatch } from '../../web/src/study/upload-wire.ts';
import { main as serveMain } from '../../web/server/serve-study-cli.ts';
import { main as dataMain } from '../../web/server/study-data-cli.ts';
import { ResultsDb } from '../../web/server/results-db.ts';
import { createStudyServer, type StudyServerOptions } from '../../web/server/study-server.ts';

const repoRoot = path.resolve(import.meta.dirname, '..', '..');
const PREFIX = '/studies/et/';
const ADMIN = 'admin-token-for-tests';
const PROTOCOLS = [
  { id: 'et-2afc', hash: 'a1'.repeat(32) },
  { id: 'dscqs-pilot', hash: 'b2'.repeat(32) },
];

let work: string;

/** A study build as build:study writes it, reduced to what the server reads or serves. */
function writeStudyFolder(dir: string): void {
  mkdirSync(path.join(dir, 'assets'), { recursive: true });
  mkdirSync(path.join(dir, 'protocols'));
  mkdirSync(path.join(dir, 'api'));
  writeFileSync(
    path.join(dir, 'site.json'),
    JSON.stringify({
      kind: 'mocap-perception-lab-site', version: 1, mode: 'test', receiver: 'protocol',
      protocols: PROTOCOLS.map((p) => ({ ...p, file: `protocols/${p.id}.json` })),
      bytes: { total: 0, beforeFirstTrial: {} },
    }),
  );
  writeFileSync(path.join(dir, 'index.html'), '<!doctype html><title>study</title><script src="./assets/app-3f2a1b.js"></script>');
  writeFileSync(path.join(dir, 'assets', 'app-3f2a1b.js'), 'console.log("study")');
  writeFileSync(path.join(dir, 'assets', 'codec_bg-77aa01.wasm'), Buffer.from([0, 0x61, 0x73, 0x6d, 1, 0, 0, 0]));
  for (const p of PROTOCOLS) writeFileSync(path.join(dir, 'protocols', `${p.id}.json`), JSON.stringify({ id: p.id }));
  writeFileSync(path.join(dir, '.env'), 'SECRET=dotfile');
  writeFileSync(path.join(dir, 'api', 'records'), 'a file that must never be served');
}

async function startServer(name: string, options: Partial<StudyServerOptions> = {}) {
  const dir = path.join(work, name);
  writeStudyFolder(dir);
  const dbFile = path.join(work, `${name}.sqlite`);
  const app = await createStudyServer({ dir, dbFile, prefix: PREFIX, adminToken: ADMIN, ...options });
  await app.listen({ host: '127.0.0.1', port: 0 });
  const address = app.server.address();
  if (typeof address !== 'object' || address === null) throw new Error('no address');
  return { app, dbFile, origin: `http://127.0.0.1:${address.port}` };
}

// ---------------------------------------------------------------- batches

function sessionOf(participant: string, protocol = PROTOCOLS[0]): SessionHeader {
  return {
    sessionId: randomUUID(), sessionKey: `${protocol.id}/${participant}`, participant, protocolId: protocol.id,
    protocolHash: protocol.hash, startedAt: '2026-03-01T09:00:00.000Z', recruitment: { PROLIFIC_PID: participant },
  };
}

/** Every column set to a non-empty value, with text that needs CSV quoting. */
function trialOf(s: SessionHeader, sequence: number, over: Partial<TrialRecord> = {}): TrialRecord {
  return {
    trialId: `${s.sessionKey}/test-${sequence}`, sessionKey: s.sessionKey, sequence, participant: s.participant,
    protocolId: s.protocolId, protocolHash: s.protocolHash, trial: `test-${sequence}`, block: 'test', index: sequence,
    procedure: 'staircase', track: 'walk', caseId: 'case-1', condition: 'wavelet, low', method: '2afc', run: 'r1',
    clip: 'walk', clipFile: 'asf-amc/02/02_01.amc', codec: 'wavelet', knob: 'alpha', knobValue: 0.125, level: 0.9,
    params: '{"qp":9,"note":"a, \\"b\\"\\nc"}', cr: 12.5, referenceSide: 'left', response: 'right', correct: false,
    scoreA: 3.5, scoreB: 2, scoreReference: 3.5, scoreTest: 2, difference: 1.5, score: 4, rtMs: 812,
    levelAfter: 0.92, reversals: 1, thresholdAfter: 0.0125, refreshHz: 59.94, frames: 30, droppedFrames: 1,
    longestFrameMs: 33.4, presentationMs: 500, presentedAt: `2026-03-01T09:0${sequence % 10}:00.000Z`,
    respondedAt: `2026-03-01T09:0${sequence % 10}:01.500Z`, recruitment: JSON.stringify(s.recruitment),
    sessionId: s.sessionId, databaseSha256: 'c3'.repeat(32), viewportWidth: 1280, viewportHeight: 720, canvasWidthPx: 1232,
    canvasHeightPx: 446, fullscreen: true, fullscreenExits: 1, blurs: 2, hiddenCount: 1, awayMs: 1530, pausedMs: 0,
    assignedCondition: 'low', assignment: 'balanced', figureHeightPx: 377.95, pxPerCm: 37.795,
    part: 'limbs', partIndex: 1, ...over,
  };
}

const trialRecord = (t: TrialRecord): OutboxRecord => ({ recordId: t.trialId, kind: 'trial', trial: t });
const eventRecord = (s: SessionHeader, event: 'started' | 'finished', at: string): OutboxRecord => ({
  recordId: `${s.sessionId}/${event}`, kind: 'event', event, at,
});

function batchOf(s: SessionHeader, records: OutboxRecord[]): UploadBatch {
  return { version: 1, session: s, records };
}

interface Answer {
  status: number;
  body: { error?: string; stored?: string[]; duplicates?: string[] };
}

async function post(origin: string, body: unknown, key: string | null, headers: Record<string, string> = {}): Promise<Answer> {
  const response = await fetch(`${origin}${PREFIX}api/records`, {
    method: 'POST',
    headers: { 'content-type': 'application/json', ...(key === null ? {} : { authorization: `Bearer ${key}` }), ...headers },
    body: typeof body === 'string' ? body : JSON.stringify(body),
  });
  return { status: response.status, body: (await response.json()) as Answer['body'] };
}

async function get(origin: string, route: string, token: string | null = ADMIN): Promise<Response> {
  return fetch(`${origin}${PREFIX}${route}`, { headers: token === null ? {} : { authorization: `Bearer ${token}` } });
}

/** Row counts and a hash of every row of every table: equal snapshots mean nothing was written. */
function snapshot(dbFile: string): { counts: Record<string, number>; sha256: string } {
  const db = new Database(dbFile, { readonly: true });
  try {
    const tables = db.prepare(`SELECT name FROM sqlite_master WHERE type = 'table' ORDER BY name`).pluck().all() as string[];
    const hash = createHash('sha256');
    const counts: Record<string, number> = {};
    for (const table of tables) {
      const rows = db.prepare(`SELECT * FROM "${table}" ORDER BY 1, 2`).raw().all();
      counts[table] = rows.length;
      hash.update(`${table}\n${JSON.stringify(rows)}\n`);
    }
    return { counts, sha256: hash.digest('hex') };
  } finally {
    db.close();
  }
}

/** recordIds of a session that the database holds. */
function storedIds(dbFile: string, sessionId: string): string[] {
  const db = new Database(dbFile, { readonly: true });
  try {
    return db.prepare(`SELECT record_id FROM records WHERE session_id = ? ORDER BY record_id`).pluck().all(sessionId) as string[];
  } finally {
    db.close();
  }
}

beforeAll(() => {
  work = mkdtempSync(path.join(tmpdir(), 'study-server-'));
  writeFileSync(path.join(work, 'secret.txt'), 'outside the served folder');
});
afterAll(() => rmSync(work, { recursive: true, force: true }));

// ---------------------------------------------------------------- receiver

describe('receiver', () => {
  let server: { app: FastifyInstance; dbFile: string; origin: string };
  beforeAll(async () => {
    server = await startServer('receiver', { limits: { batchesPerMinute: 10_000 } });
  });
  afterAll(() => server.app.close());

  it('stores a batch; the CSV and JSON exports have RESULT_COLUMNS and read back to the records', async () => {
    const s = sessionOf('r-store', PROTOCOLS[1]);
    const trials = [trialOf(s, 0), trialOf(s, 1, { correct: true, track: null, cr: null }), trialOf(s, 2)];
    const started = eventRecord(s, 'started', s.startedAt);
    const answer = await post(server.origin, batchOf(s, [started, ...[...trials].reverse().map(trialRecord)]), 'write-key-1');
    expect(answer).toEqual({ status: 200, body: { stored: [started.recordId, ...trials.map((t) => t.trialId).reverse()], duplicates: [] } });

    const csvResponse = await get(server.origin, 'api/export.csv');
    expect(csvResponse.headers.get('content-type')).toMatch(/^text\/csv/);
    const csv = await csvResponse.text();
    expect(parseCsv(csv)[0]).toEqual([...RESULT_COLUMNS]);
    const mine = (rows: TrialRecord[]) => rows.filter((r) => r.sessionId === s.sessionId);
    expect(mine(parseResults(csv))).toEqual(trials);
    const json = await (await get(server.origin, 'api/export.json')).text();
    expect(mine(parseResults(json))).toEqual(trials);
  });

  it('the same batch again is all duplicates and changes nothing', async () => {
    const s = sessionOf('r-dup');
    const batch = batchOf(s, [trialRecord(trialOf(s, 0)), trialRecord(trialOf(s, 1))]);
    expect((await post(server.origin, batch, 'write-key-2')).body.stored).toHaveLength(2);
    const before = snapshot(server.dbFile);
    expect(await post(server.origin, batch, 'write-key-2')).toEqual({
      status: 200, body: { stored: [], duplicates: [`${s.sessionKey}/test-0`, `${s.sessionKey}/test-1`] },
    });
    expect(snapshot(server.dbFile)).toEqual(before);
  });

  it('two browser sessions of one participant are two sessions; exports order by session start, then sequence', async () => {
    const first = sessionOf('r-twice');
    // Posted later but started earlier (08:00Z), written with an offset so its text sorts after the first's 09:00Z.
    const second = { ...sessionOf('r-twice'), startedAt: '2026-03-01T10:00:00.000+02:00' };
    await post(server.origin, batchOf(first, [eventRecord(first, 'started', first.startedAt), trialRecord(trialOf(first, 0))]), 'key-a');
    // Trial ids that sort against their sequence, sent out of order.
    const secondTrials = [trialOf(second, 0, { trialId: `${second.sessionKey}/z-training` }), trialOf(second, 1, { trialId: `${second.sessionKey}/a-test` })];
    const finishedAt = '2026-03-01T10:30:00.000Z';
    await post(server.origin, batchOf(second, [eventRecord(second, 'finished', finishedAt), ...[...secondTrials].reverse().map(trialRecord)]), 'key-b');

    const sessions = ((await (await get(server.origin, 'api/sessions')).json()) as Record<string, unknown>[]).filter((r) => r.participant === 'r-twice');
    expect(sessions).toEqual([
      expect.objectContaining({ sessionId: second.sessionId, trials: 2, lastTrialAt: secondTrials[1].respondedAt, finished: true, finishedAt }),
      {
        sessionId: first.sessionId, sessionKey: first.sessionKey, participant: 'r-twice', protocolId: first.protocolId,
        protocolHash: first.protocolHash, startedAt: first.startedAt, lastTrialAt: trialOf(first, 0).respondedAt,
        trials: 1, finished: false, finishedAt: null, environment: null, refusals: [], condition: null,
      },
    ]);
    const rows = parseResults(await (await get(server.origin, 'api/export.csv')).text()).filter((r) => r.participant === 'r-twice');
    expect(rows.map((r) => [r.sessionId, r.sequence])).toEqual([[second.sessionId, 0], [second.sessionId, 1], [first.sessionId, 0]]);
  });

  it('keeps the pre-flight: the session environment once, and every refusal with its reasons', async () => {
    const s = sessionOf('r-preflight');
    const environment = { userAgent: 'UA, "quoted"', viewport: { width: 900, height: 600 }, refreshHz: 59.9, warnings: [] };
    const refusal = (reasons: string[], at: string): OutboxRecord => ({
      recordId: `${s.sessionId}/preflight-refused/${randomUUID()}`, kind: 'event', event: 'preflight-refused', at, data: { reasons, environment },
    });
    const records: OutboxRecord[] = [
      refusal(['window-too-small'], '2026-03-01T09:00:01.000Z'),
      refusal(['window-too-small', 'mobile-device'], '2026-03-01T09:00:05.000Z'),
      { recordId: `${s.sessionId}/environment`, kind: 'event', event: 'environment', at: '2026-03-01T09:00:09.000Z', data: environment },
    ];
    expect((await post(server.origin, batchOf(s, records), 'key-preflight')).body.stored).toHaveLength(3);
    const sessions = (await (await get(server.origin, 'api/sessions')).json()) as Record<string, unknown>[];
    expect(sessions.find((r) => r.sessionId === s.sessionId)).toMatchObject({
      environment, refusals: ['window-too-small', 'window-too-small', 'mobile-device'], trials: 0,
    });
    // A once-per-session event under a repeated event's id, and a repeated one without its uuid, are refused.
    const wrong = [
      { ...records[2], recordId: `${s.sessionId}/environment/${randomUUID()}` },
      { ...records[0], recordId: `${s.sessionId}/preflight-refused` },
    ];
    for (const record of wrong) {
      const answer = await post(server.origin, batchOf(s, [record]), 'key-preflight');
      expect(answer.status).toBe(403);
      expect(answer.body.error).toMatch(/recordId must be/);
    }
  });

  describe('refuses, storing nothing', () => {
    // A session the database already holds (with key-known), for the key and identity cases.
    const known = sessionOf('r-known');
    beforeAll(async () => {
      expect((await post(server.origin, batchOf(known, [trialRecord(trialOf(known, 0))]), 'key-known')).status).toBe(200);
    });
    const fresh = sessionOf('r-refused');
    const valid = (s = fresh) => batchOf(s, [trialRecord(trialOf(s, 0)), trialRecord(trialOf(s, 1))]);
    const withTrial = (over: Partial<TrialRecord>, keepRecordId = true): UploadBatch => {
      const good = trialOf(fresh, 1);
      const bad = { ...good, ...over };
      return batchOf(fresh, [trialRecord(trialOf(fresh, 0)), { recordId: keepRecordId ? bad.trialId : good.trialId, kind: 'trial', trial: bad }]);
    };
    const cases: [string, number, RegExp, () => { body: unknown; key?: string | null; headers?: Record<string, string> }][] = [
      ['malformed JSON', 400, /JSON/i, () => ({ body: '{"version": 1, "session": ' })],
      ['an empty body', 400, /empty/i, () => ({ body: '' })],
      ['a missing field', 400, /sequence/, () => { const b = valid(); delete (b.records[1] as { trial: Partial<TrialRecord> }).trial.sequence; return { body: b }; }],
      ['an extra field', 400, /additional/i, () => ({ body: { ...valid(), extra: true } })],
      ['a string where a number belongs', 400, /rtMs/, () => ({ body: withTrial({ rtMs: '812' as unknown as number }) })],
      ['a string over the field limit', 400, /params/, () => ({ body: withTrial({ params: 'x'.repeat(5000) }) })],
      ['wire version 2', 400, /version/, () => ({ body: { ...valid(), version: 2 } })],
      ['a sequence beyond 2^53', 400, /sequence/, () => ({ body: withTrial({ sequence: 1e20 }) })],
      ['a start time Date cannot read', 400, /startedAt/, () => ({ body: valid({ ...fresh, startedAt: '2016-12-31T23:59:60Z' }) })],
      ['a body over the limit', 413, /large|limit/i, () => ({ body: withTrial({ params: 'x'.repeat(300_000) }) })],
      ['another content type', 415, /content-type|media/i, () => ({ body: JSON.stringify(valid()), headers: { 'content-type': 'text/plain' } })],
      ['no write key', 401, /Bearer/, () => ({ body: valid(), key: null })],
      ['an unknown protocol id', 404, /"nope"/, () => { const s = { ...sessionOf('r-refused'), protocolId: 'nope', sessionKey: 'nope/r-refused' }; return { body: valid(s) }; }],
      ['a hash this build does not serve', 422, /protocolHash/, () => ({ body: valid({ ...sessionOf('r-refused'), protocolHash: 'f'.repeat(64) }) })],
      ['another key for a known session', 403, /write key/, () => ({ body: valid(known), key: 'key-other' })],
      ['another participant for a known session', 403, /differs from the one session/, () => ({ body: valid({ ...known, participant: 'x', sessionKey: `${known.protocolId}/x` }), key: 'key-known' })],
      ['a session key that is not protocol/participant', 403, /sessionKey/, () => ({ body: valid({ ...fresh, sessionKey: 'et-2afc/someone-else' }) })],
      ...(['sessionKey', 'participant', 'protocolId', 'protocolHash', 'sessionId'] as const).map(
        (field): (typeof cases)[number] => [`a trial with another ${field}`, 403, new RegExp(`trial\\.${field}`), () => ({
          body: withTrial({ [field]: field === 'protocolHash' ? PROTOCOLS[1].hash : field === 'sessionId' ? randomUUID() : 'dscqs-pilot' }),
        })],
      ),
      ['a trialId outside the session', 403, /trialId/, () => ({ body: withTrial({ trialId: 'et-2afc/other/test-1' }) })],
      ['a recordId that is not the trialId', 403, /recordId/, () => ({ body: withTrial({ trialId: `${fresh.sessionKey}/test-9` }, false) })],
      ['an event under another recordId', 403, /recordId/, () => ({ body: batchOf(fresh, [{ ...eventRecord(fresh, 'finished', fresh.startedAt), recordId: `${fresh.sessionId}/started` }]) })],
    ];

    it.each(cases)('%s → %i', async (_name, status, message, make) => {
      const { body, key = 'key-fresh', headers } = make();
      const before = snapshot(server.dbFile);
      const answer = await post(server.origin, body, key, headers);
      expect(answer.status).toBe(status);
      expect(answer.body.error).toMatch(message);
      expect(snapshot(server.dbFile)).toEqual(before);
    });

    it('a batch the database fails halfway through is rolled back whole (500, nothing stored)', async () => {
      // A trigger in the real database file refuses the batch's last record, after the session row and the first records went in.
      const poison = new Database(server.dbFile);
      poison.exec(`CREATE TRIGGER poison BEFORE INSERT ON records WHEN NEW.record_id LIKE '%/poison'
                   BEGIN SELECT RAISE(ABORT, 'poisoned record'); END`);
      try {
        const before = snapshot(server.dbFile);
        const s = sessionOf('r-poison');
        const answer = await post(server.origin, batchOf(s, [trialRecord(trialOf(s, 0)), trialRecord(trialOf(s, 1)), trialRecord(trialOf(s, 2, { trialId: `${s.sessionKey}/poison` }))]), 'key-poison');
        expect(answer).toEqual({ status: 500, body: { error: expect.stringMatching(/server log/) } });
        expect(snapshot(server.dbFile)).toEqual(before);
      } finally {
        poison.exec('DROP TRIGGER poison');
        poison.close();
      }
    });

    it('and after all of them the fresh session is still free to start', async () => {
      expect(storedIds(server.dbFile, fresh.sessionId)).toEqual([]);
      expect((await post(server.origin, valid(), 'key-fresh')).body.stored).toHaveLength(2);
    });
  });

  it('reading needs the admin token: every GET under api/ is 401 without it or with another', async () => {
    for (const route of ['api/export.csv', 'api/export.json', 'api/sessions', 'api/records', 'api/nothing-here']) {
      for (const token of [null, 'wrong-token', 'key-known']) {
        const response = await get(server.origin, route, token);
        expect(response.status, `${route} with ${token}`).toBe(401);
        expect(((await response.json()) as { error: string }).error).toMatch(/admin token/);
      }
    }
    expect((await get(server.origin, 'api/sessions')).headers.get('cache-control')).toBe('no-store');
    expect((await get(server.origin, 'api/nothing-here')).status).toBe(404);
    expect((await get(server.origin, 'api/records')).status).toBe(404);
  });
});

// ---------------------------------------------------------------- static side

/** A request with the path exactly as written (fetch would normalise `..` and friends away). */
function rawGet(origin: string, rawPath: string): Promise<{ status: number; body: string; headers: http.IncomingHttpHeaders }> {
  return new Promise((resolve, reject) => {
    const request = http.request(`${origin}/`, { path: rawPath }, (response) => {
      const chunks: Buffer[] = [];
      response.on('data', (chunk: Buffer) => chunks.push(chunk));
      response.on('end', () => resolve({ status: response.statusCode ?? 0, body: Buffer.concat(chunks).toString(), headers: response.headers }));
    });
    request.on('error', reject);
    request.end();
  });
}

describe('static side', () => {
  let server: { app: FastifyInstance; dbFile: string; origin: string };
  beforeAll(async () => {
    server = await startServer('static');
  });
  afterAll(() => server.app.close());

  it('serves the folder at the prefix, with and without the slash, with sensible cache headers and types', async () => {
    const noSlash = await rawGet(server.origin, '/studies/et?PROLIFIC_PID=p1');
    expect(noSlash.status).toBe(301);
    expect(noSlash.headers.location).toBe('/studies/et/?PROLIFIC_PID=p1');
    for (const route of ['', '?PROLIFIC_PID=p1', 'index.html']) {
      const page = await fetch(`${server.origin}${PREFIX}${route}`);
      expect(page.status).toBe(200);
      expect(page.headers.get('content-type')).toMatch(/^text\/html/);
      expect(page.headers.get('cache-control')).toBe('no-cache');
      expect(await page.text()).toContain('<title>study</title>');
    }
    const site = await fetch(`${server.origin}${PREFIX}site.json`);
    expect([site.status, site.headers.get('cache-control')]).toEqual([200, 'no-cache']);
    const wasm = await fetch(`${server.origin}${PREFIX}assets/codec_bg-77aa01.wasm`);
    expect(wasm.headers.get('content-type')).toBe('application/wasm');
    expect(wasm.headers.get('cache-control')).toBe('public, max-age=31536000, immutable');
    expect(wasm.headers.get('x-content-type-options')).toBe('nosniff');
  });

  it('serves nothing outside the prefix, no listings, no dotfiles, nothing above the folder', async () => {
    const attempts = [
      '/', '/index.html', '/studies/index.html', `${PREFIX}assets/`, `${PREFIX}.env`, `${PREFIX}protocols`,
      `${PREFIX}..%2fsecret.txt`, `${PREFIX}..%2f..%2fsecret.txt`, `${PREFIX}%2e%2e/%2e%2e/secret.txt`,
      `${PREFIX}assets/..%2f..%2f..%2fsecret.txt`, `${PREFIX}..\\..\\secret.txt`, `${PREFIX}index.html%00.js`,
      `${PREFIX}%00`, `${PREFIX}/../../secret.txt`, '/studies/et/../../secret.txt', `${PREFIX}%2fetc%2fpasswd`,
    ];
    for (const attempt of attempts) {
      const answer = await rawGet(server.origin, attempt);
      expect(answer.status, attempt).toBeGreaterThanOrEqual(400);
      expect(answer.status, attempt).toBeLessThan(500);
      expect(answer.body, attempt).not.toMatch(/outside the served folder|SECRET=|root:/);
    }
  });

  it('upgrades a version-1 results database in place, keeping its rows; a reader refuses it and says how to upgrade', async () => {
    const dbFile = path.join(work, 'v1.sqlite');
    const v1 = new Database(dbFile);
    v1.exec(`
      CREATE TABLE sessions (session_id TEXT PRIMARY KEY, key_sha256 BLOB NOT NULL, session_key TEXT NOT NULL, participant TEXT NOT NULL,
        protocol_id TEXT NOT NULL, protocol_hash TEXT NOT NULL, started_at TEXT NOT NULL, started_ms INTEGER NOT NULL,
        recruitment TEXT NOT NULL, received_at TEXT NOT NULL) STRICT;
      CREATE TABLE records (session_id TEXT NOT NULL REFERENCES sessions (session_id), record_id TEXT NOT NULL,
        kind TEXT NOT NULL CHECK (kind IN ('trial', 'event')), sequence INTEGER, at TEXT NOT NULL,
        event TEXT CHECK (event IN ('started', 'finished')), body TEXT NOT NULL, received_at TEXT NOT NULL,
        PRIMARY KEY (session_id, record_id)) STRICT;
      CREATE INDEX records_by_session ON records (session_id, kind, sequence);
      PRAGMA application_id = ${0x4d504c52};
      PRAGMA user_version = 1;`);
    const s = sessionOf('r-v1');
    const trial = trialOf(s, 0);
    v1.prepare(`INSERT INTO sessions VALUES (?, ?, ?, ?, ?, ?, ?, ?, ?, ?)`).run(
      s.sessionId, createHash('sha256').update('key-v1').digest(), s.sessionKey, s.participant, s.protocolId, s.protocolHash,
      s.startedAt, Date.parse(s.startedAt), JSON.stringify(s.recruitment), s.startedAt,
    );
    v1.prepare(`INSERT INTO records VALUES (?, ?, 'trial', 0, ?, NULL, ?, ?)`).run(s.sessionId, trial.trialId, trial.respondedAt, JSON.stringify(trial), s.startedAt);
    v1.close();
    expect(() => ResultsDb.open(dbFile, { readonly: true })).toThrow(/schema version 1; this receiver reads version 2 \(open it once with `npm run serve:study`/);
    const { app, origin } = await startServer('v1-upgrade', { dbFile });
    try {
      const environment: OutboxRecord = { recordId: `${s.sessionId}/environment`, kind: 'event', event: 'environment', at: s.startedAt, data: { refreshHz: 60 } };
      expect((await post(origin, batchOf(s, [environment, trialRecord(trialOf(s, 1))]), 'key-v1')).status).toBe(200);
      const rows = parseResults(await (await get(origin, 'api/export.csv')).text()).filter((r) => r.sessionId === s.sessionId);
      expect(rows.map((r) => r.sequence)).toEqual([0, 1]);
    } finally {
      await app.close();
    }
    const reopened = new Database(dbFile, { readonly: true });
    expect(reopened.pragma('user_version', { simple: true })).toBe(2);
    reopened.close();
  });

  it('refuses to start with the database inside the served folder, or a folder that is not a build', async () => {
    const dir = path.join(work, 'static');
    await expect(createStudyServer({ dir, dbFile: path.join(dir, 'assets', 'r.sqlite'), adminToken: ADMIN })).rejects.toThrow(/inside the served folder/);
    await expect(createStudyServer({ dir: work, dbFile: path.join(work, 'x.sqlite'), adminToken: ADMIN })).rejects.toThrow(/no site\.json/);
    await expect(createStudyServer({ dir, dbFile: path.join(work, 'x.sqlite'), prefix: '/a/../b', adminToken: ADMIN })).rejects.toThrow(/prefix/);
  });
});

// ---------------------------------------------------------------- rate limit

describe('rate limit', () => {
  it('answers 429 past the limit for one write key, stores nothing of it, and keeps other sessions going', async () => {
    const server = await startServer('limited', { limits: { batchesPerMinute: 3 } });
    try {
      const s = sessionOf('r-busy');
      for (let i = 0; i < 3; i++) expect((await post(server.origin, batchOf(s, [trialRecord(trialOf(s, i))]), 'busy-key')).status).toBe(200);
      const before = snapshot(server.dbFile);
      const limited = await post(server.origin, batchOf(s, [trialRecord(trialOf(s, 3))]), 'busy-key');
      expect(limited.status).toBe(429);
      expect(limited.body.error).toMatch(/batches a minute/);
      expect(snapshot(server.dbFile)).toEqual(before);
      const other = sessionOf('r-calm');
      expect((await post(server.origin, batchOf(other, [trialRecord(trialOf(other, 0))]), 'calm-key')).status).toBe(200);
    } finally {
      await server.app.close();
    }
  });
});

// ---------------------------------------------------------------- hostile bodies

describe('hostile bodies (property)', () => {
  let server: { app: FastifyInstance; dbFile: string; origin: string };
  beforeAll(async () => {
    server = await startServer('hostile', { limits: { batchesPerMinute: 100_000 } });
  });
  afterAll(() => server.app.close());

  /** What a generated request must get: 'stored' means 200 with every record new. */
  type Expect = 'stored' | 'refused';
  interface Attempt { session: SessionHeader; body: unknown; key: string; expect: Expect }

  const TRIAL_STRINGS = RESULT_COLUMNS.filter((c) => typeof trialOf(sessionOf('x'), 0)[c] === 'string');
  type Valid = { session: SessionHeader; batch: UploadBatch; key: string };
  const validBatch = fc.record({ participant: fc.stringMatching(/^[A-Za-z0-9_.-]{1,20}$/), trials: fc.integer({ min: 1, max: 5 }), finished: fc.boolean() })
    .map(({ participant, trials, finished }): Valid => {
      const s = sessionOf(participant, PROTOCOLS[participant.length % 2]);
      const records = Array.from({ length: trials }, (_, i) => trialRecord(trialOf(s, i)));
      if (finished) records.push(eventRecord(s, 'finished', '2026-03-01T11:00:00Z'));
      return { session: s, batch: batchOf(s, records), key: `key-${s.sessionId}` };
    });
  /** A copy of the batch to break, and its first record's trial (validBatch always starts with one). */
  const broken = (v: Valid) => {
    const batch = structuredClone(v.batch);
    const record = batch.records[0] as unknown as Record<string, unknown>;
    return { batch, record, trial: record.trial as Record<string, unknown> };
  };
  const column = fc.constantFrom(...RESULT_COLUMNS);
  /** Mutations that each break one rule of the wire format or the receiver. */
  const mutations: fc.Arbitrary<(v: Valid) => unknown>[] = [
    column.map((c) => (v: Valid) => { const b = broken(v); delete b.trial[c]; return b.batch; }),
    fc.tuple(column, fc.constantFrom<unknown>({}, [1], { $gt: '' }, [])).map(([c, wrong]) => (v: Valid) => {
      const b = broken(v); b.trial[c] = wrong; return b.batch;
    }),
    fc.tuple(fc.constantFrom('batch', 'session', 'record', 'trial'), fc.string({ minLength: 1, maxLength: 12 })).map(([where, name]) => (v: Valid) => {
      const b = broken(v);
      const target = { batch: b.batch as unknown as Record<string, unknown>, session: b.batch.session as unknown as Record<string, unknown>, record: b.record, trial: b.trial }[where]!;
      target[name in target || name === '__proto__' ? `${name}_extra` : name] = 'extra';
      return b.batch;
    }),
    fc.tuple(fc.constantFrom(...TRIAL_STRINGS), fc.integer({ min: 4097, max: 400_000 })).map(([c, n]) => (v: Valid) => {
      const b = broken(v); b.trial[c] = 'é'.repeat(n); return b.batch;
    }),
    fc.constantFrom('sessionKey', 'participant', 'protocolId', 'protocolHash', 'sessionId').map((field) => (v: Valid) => {
      const b = broken(v);
      b.trial[field] = field === 'protocolHash' ? 'e'.repeat(64) : field === 'sessionId' ? randomUUID() : `${String(b.trial[field])}-other`;
      return b.batch;
    }),
    fc.constantFrom<unknown>('unknown', 0.5, null).map((protocolId) => (v: Valid) => ({ ...v.batch, session: { ...v.batch.session, protocolId } })),
    fc.json().map((text) => () => text),
    fc.anything().map((value) => () => value),
  ];

  it('each gets a 4xx or a 200 that stored exactly its records, and no batch is ever half stored', async () => {
    const attempts: Attempt[] = [];
    const attempt = fc.oneof(
      { weight: 2, arbitrary: validBatch.map((v): Attempt => ({ session: v.session, body: v.batch, key: v.key, expect: 'stored' })) },
      { weight: 5, arbitrary: fc.tuple(validBatch, fc.oneof(...mutations)).map(([v, mutate]): Attempt => ({ session: v.session, body: mutate(v), key: v.key, expect: 'refused' })) },
      // The right body under a key that is not the session's: first post it properly, then replay with another key.
      { weight: 1, arbitrary: validBatch.map((v): Attempt => ({ session: v.session, body: v.batch, key: `${v.key}-stolen`, expect: 'refused' })) },
    );
    await fc.assert(
      fc.asyncProperty(attempt, async (a) => {
        if (a.key.endsWith('-stolen')) {
          const first = (a.body as UploadBatch).records.slice(0, 1);
          expect((await post(server.origin, { ...(a.body as UploadBatch), records: first }, a.key.replace(/-stolen$/, ''))).status).toBe(200);
        }
        const before = snapshot(server.dbFile);
        const answer = await post(server.origin, a.body, a.key);
        attempts.push(a);
        if (a.expect === 'stored') {
          const ids = (a.body as UploadBatch).records.map((r) => r.recordId);
          expect(answer).toEqual({ status: 200, body: { stored: ids, duplicates: [] } });
          expect(storedIds(server.dbFile, a.session.sessionId)).toEqual([...ids].sort());
        } else {
          expect(answer.status, JSON.stringify(answer.body)).toBeGreaterThanOrEqual(400);
          expect(answer.status).toBeLessThan(500);
          expect(typeof answer.body.error).toBe('string');
          expect(snapshot(server.dbFile)).toEqual(before);
        }
      }),
      { numRuns: 120, seed: 20260301 },
    );
    // All or nothing, over every session the run touched.
    for (const a of attempts) {
      const ids = storedIds(server.dbFile, a.session.sessionId);
      const body = a.body as Partial<UploadBatch>;
      if (a.expect === 'stored') expect(ids).toHaveLength(body.records?.length ?? -1);
      else if (!a.key.endsWith('-stolen')) expect(ids).toEqual([]);
    }
  });
});

// ---------------------------------------------------------------- command line

/** `node web/run-ts.mjs FILE args…` from the repo root; resolves with its exit code and output. */
function runCli(file: string, args: string[], env: NodeJS.ProcessEnv = process.env) {
  const child = spawn(process.execPath, ['web/run-ts.mjs', file, ...args], { cwd: repoRoot, env, stdio: ['ignore', 'pipe', 'pipe'] });
  let stdout = '';
  let stderr = '';
  child.stdout.on('data', (chunk: Buffer) => (stdout += chunk.toString()));
  child.stderr.on('data', (chunk: Buffer) => (stderr += chunk.toString()));
  const done = new Promise<{ code: number | null; stdout: string; stderr: string }>((resolve) =>
    child.on('close', (code) => resolve({ code, stdout, stderr })),
  );
  return { child, done };
}

/** The first stdout lines of a starting server, up to its `serving` line. */
function linesUntilServing(child: ChildProcess): Promise<string[]> {
  return new Promise((resolve, reject) => {
    const lines: string[] = [];
    const reader = createInterface({ input: child.stdout! });
    reader.on('line', (line) => {
      lines.push(line);
      if (line.startsWith('serving ')) resolve(lines);
    });
    child.on('close', (code) => reject(new Error(`server exited (${code}) before serving: ${lines.join('\n')}`)));
  });
}

describe('command line', () => {
  it('serve:study receives until SIGTERM; study-data export and sessions read the same rows offline', async () => {
    const dir = path.join(work, 'cli');
    writeStudyFolder(dir);
    const dbFile = path.join(work, 'cli.sqlite');
    const { STUDY_ADMIN_TOKEN: _unset, ...env } = process.env;
    const server = runCli('web/server/serve-study-cli.ts', [dir, '--port', '0', '--db', dbFile, '--prefix', '/studies/et'], env);
    const lines = await linesUntilServing(server.child);
    const origin = /^serving (http:\/\/127\.0\.0\.1:\d+)\/studies\/et\/$/.exec(lines.at(-1)!)?.[1];
    expect(origin, lines.join('\n')).toBeDefined();
    const token = /^admin token \(generated\): (\S+)$/m.exec(lines.join('\n'))?.[1];

    const s = sessionOf('cli-p');
    const trials = [trialOf(s, 0), trialOf(s, 1)];
    expect((await post(origin!, batchOf(s, [...trials.map(trialRecord), eventRecord(s, 'finished', '2026-03-01T09:30:00Z')]), 'cli-key')).status).toBe(200);
    expect(token).toBeDefined();
    expect((await get(origin!, 'api/sessions', token!)).status).toBe(200);
    // An offline read while the server still has the database open (WAL).
    const live = await runCli('web/server/study-data-cli.ts', ['sessions', '--db', dbFile]).done;
    expect(live.code, live.stderr).toBe(0);
    expect(JSON.parse(live.stdout)).toMatchObject([{ sessionId: s.sessionId, trials: 2 }]);
    server.child.kill('SIGTERM');
    expect((await server.done).code).toBe(0);

    const exported = await runCli('web/server/study-data-cli.ts', ['export', '--db', dbFile, '--format', 'csv']).done;
    expect(exported.code, exported.stderr).toBe(0);
    expect(parseResults(exported.stdout)).toEqual(trials);
    const outFile = path.join(work, 'cli-export.json');
    const [json, sessions] = await Promise.all([
      runCli('web/server/study-data-cli.ts', ['export', '--db', dbFile, '--format', 'json', '--out', outFile]).done,
      runCli('web/server/study-data-cli.ts', ['sessions', '--db', dbFile]).done,
    ]);
    expect(json.code, json.stderr).toBe(0);
    expect(parseResults(readFileSync(outFile, 'utf8'))).toEqual(trials);
    expect(JSON.parse(sessions.stdout)).toMatchObject([{ sessionId: s.sessionId, trials: 2, finished: true, finishedAt: '2026-03-01T09:30:00Z' }]);
  });

  it('a refused start prints its reason on stderr and exits 1', async () => {
    const blocker = http.createServer();
    await new Promise<void>((resolve) => blocker.listen(0, '127.0.0.1', resolve));
    try {
      const dir = path.join(work, 'cli-busy');
      writeStudyFolder(dir);
      const port = String((blocker.address() as { port: number }).port);
      const result = await runCli('web/server/serve-study-cli.ts', [dir, '--port', port, '--db', path.join(work, 'busy.sqlite'), '--token', 't']).done;
      expect(result.code).toBe(1);
      expect(result.stderr).toMatch(new RegExp(`port ${port} on 127\\.0\\.0\\.1 is in use`));
    } finally {
      blocker.close();
    }
  });

  // The same mains in-process (web/run-ts.mjs turns a rejection into stderr and exit 1, as above).
  beforeAll(() => writeStudyFolder(path.join(work, 'cli-errors')));
  it.each([
    ['a folder without site.json', () => serveMain([work, '--port', '0', '--db', path.join(work, 'e1.sqlite')]), /no site\.json/],
    ['a database in a missing folder', () => serveMain([path.join(work, 'cli-errors'), '--port', '0', '--db', path.join(work, 'no-such-folder', 'e.sqlite')]), /cannot open results database/],
    ['a database under a file', () => serveMain([path.join(work, 'cli-errors'), '--port', '0', '--db', path.join(work, 'secret.txt', 'e.sqlite')]), /cannot open results database/],
    ['a port that is not a number', () => serveMain([path.join(work, 'cli-errors'), '--port', 'eighty', '--db', path.join(work, 'e.sqlite')]), /--port eighty[^]*usage: npm run serve:study/],
    ['an unknown option', () => serveMain([path.join(work, 'cli-errors'), '--db', path.join(work, 'e.sqlite'), '--colour']), /colour[^]*usage: npm run serve:study/],
    ['export of a missing database', () => dataMain(['export', '--db', path.join(work, 'missing.sqlite'), '--format', 'csv']), /cannot open results database/],
    ['export in another format', () => dataMain(['export', '--db', path.join(work, 'any.sqlite'), '--format', 'xlsx']), /--format must be csv or json/],
    ['a file that is not a database', () => dataMain(['sessions', '--db', path.join(work, 'secret.txt')]), /cannot read results database .*not a database/],
    ['an SQLite file of someone else', () => {
      const foreign = path.join(work, 'foreign.sqlite');
      new Database(foreign).exec('CREATE TABLE t (x)').close();
      return dataMain(['sessions', '--db', foreign]);
    }, /not a Mocap Perception Lab results database/],
    ['no command', () => dataMain([]), /usage:/],
  ])('%s: a clear error', async (_name, run, message) => {
    await expect(run()).rejects.toThrow(message);
  });
});

/**
 * The self-hosted receiver's SQLite store (better-sqlite3): one row per session, one per
 * received record. The server writes through it and `study-data` reads through it offline,
 * so both exports come from the same queries.
 *
 * A batch is stored in one transaction and records are keyed by `(sessionId, recordId)` with
 * `ON CONFLICT DO NOTHING`, so a batch sent twice (a lost answer, a resumed session) is stored
 * once and a refused batch leaves nothing behind. WAL lets an offline export read while the
 * server keeps writing.
 */
import { timingSafeEqual } from 'node:crypto';
import Database from 'better-sqlite3';
import { balancedChoice } from '../src/study/conditions.ts';
import { toCsv, toJson } from '../src/study/results-export.ts';
import type { TrialRecord } from '../src/study/study-records.ts';
import { SESSION_EVENTS, type SessionHeader, type UploadAck, type UploadBatch } from '../src/study/upload-wire.ts';

/** Marks the file as ours (`PRAGMA application_id`, "MPLR"), so another SQLite file is not mistaken for results. */
const APPLICATION_ID = 0x4d504c52;
/** `PRAGMA user_version`; bump it with a step in MIGRATIONS when the tables change. */
const SCHEMA_VERSION = 2;

const EVENT_CHECK = `event IN (${SESSION_EVENTS.map((e) => `'${e}'`).join(', ')})`;

const RECORDS_TABLE = (name: string) => `
  CREATE TABLE ${name} (
    session_id TEXT NOT NULL REFERENCES sessions (session_id),
    record_id TEXT NOT NULL,
    kind TEXT NOT NULL CHECK (kind IN ('trial', 'event')),
    -- Trials: TrialRecord.sequence and respondedAt. Events: NULL and the event's at.
    sequence INTEGER,
    at TEXT NOT NULL,
    event TEXT CHECK (${EVENT_CHECK}),
    -- The trial record, or the whole event record, as received.
    body TEXT NOT NULL,
    received_at TEXT NOT NULL,
    PRIMARY KEY (session_id, record_id)
  ) STRICT;`;

/** Which condition group (conditions.ts) the receiver put each session in, for `balanced` assignment. */
const ASSIGNMENTS_TABLE = `
  CREATE TABLE assignments (
    session_id TEXT PRIMARY KEY REFERENCES sessions (session_id),
    protocol_id TEXT NOT NULL,
    protocol_hash TEXT NOT NULL,
    condition TEXT NOT NULL,
    assigned_at TEXT NOT NULL
  ) STRICT;
  CREATE INDEX assignments_by_protocol ON assignments (protocol_id, protocol_hash);`;

const SCHEMA = `
  CREATE TABLE sessions (
    session_id TEXT PRIMARY KEY,
    -- SHA-256 of the write key the first batch carried; later batches must match it.
    key_sha256 BLOB NOT NULL,
    session_key TEXT NOT NULL,
    participant TEXT NOT NULL,
    protocol_id TEXT NOT NULL,
    protocol_hash TEXT NOT NULL,
    started_at TEXT NOT NULL,
    -- started_at as epoch ms: exports order by it whatever UTC offset the browser wrote.
    started_ms INTEGER NOT NULL,
    recruitment TEXT NOT NULL,
    received_at TEXT NOT NULL
  ) STRICT;
  ${RECORDS_TABLE('records')}
  CREATE INDEX records_by_session ON records (session_id, kind, sequence);
  ${ASSIGNMENTS_TABLE}
`;

/**
 * Steps from each older version to the next, run in one transaction when a writer opens an
 * older file (a reader refuses it and names the version). 1 → 2: the pre-flight's
 * `environment` and `preflight-refused` events (SQLite cannot change a CHECK in place, so
 * the records table is copied into a new one) and the condition assignments.
 */
const MIGRATIONS: Record<number, string> = {
  1: `${RECORDS_TABLE('records_v2')}
      INSERT INTO records_v2 SELECT * FROM records;
      DROP TABLE records;
      ALTER TABLE records_v2 RENAME TO records;
      CREATE INDEX records_by_session ON records (session_id, kind, sequence);
      ${ASSIGNMENTS_TABLE}`,
};

/** One row of `GET <prefix>api/sessions` and `study-data sessions`. */
export interface SessionSummary extends Omit<SessionHeader, 'recruitment'> {
  /** respondedAt of the trial with the highest sequence; null before the first trial. */
  lastTrialAt: string | null;
  trials: number;
  finished: boolean;
  finishedAt: string | null;
  /** The `environment` event's data (the machine the session ran on); null before its pre-flight passed. */
  environment: Record<string, unknown> | null;
  /** Reason codes of every refused pre-flight, oldest first (environment.ts `PreflightCode`). */
  refusals: string[];
  /** The condition group this receiver assigned the session (balanced assignment), or null. */
  condition: string | null;
}

/** A protocol's groups and how long a silent, unfinished session keeps its slot (conditions.ts). */
export interface BalancedGroups {
  groups: readonly string[];
  abandonAfterMs: number;
}

/** A batch the stored session refuses (HTTP 403); the transaction is rolled back. */
export class SessionMismatch extends Error {}

export type ExportFormat = 'csv' | 'json';

export class ResultsDb {
  private readonly statements = new Map<string, Database.Statement>();

  private constructor(private readonly db: Database.Database) {}

  /**
   * Opens (and for a writer, creates) a results database. `readonly` is for offline reading:
   * the file must exist and is never changed.
   */
  static open(file: string, options: { readonly?: boolean } = {}): ResultsDb {
    const readonly = options.readonly ?? false;
    let db: Database.Database;
    try {
      db = new Database(file, { readonly, fileMustExist: readonly });
    } catch (error) {
      throw new Error(`cannot open results database ${file}: ${(error as Error).message}`);
    }
    try {
      prepareSchema(db, file, readonly);
    } catch (error) {
      db.close();
      // SQLite's own (e.g. SQLITE_NOTADB for a text file) name no file; prepareSchema's do.
      const fromSqlite = (error as { code?: unknown }).code?.toString().startsWith('SQLITE_') ?? false;
      throw fromSqlite ? new Error(`cannot read results database ${file}: ${(error as Error).message}`) : error;
    }
    return new ResultsDb(db);
  }

  /**
   * Stores a batch whose records were already checked against its session header: the
   * session row on first sight (with the write key's hash), then every record not yet stored.
   * Throws SessionMismatch, storing nothing, when the session exists with another key or
   * identity.
   */
  storeBatch(batch: UploadBatch, keySha256: Buffer, receivedAt: string): UploadAck {
    return this.db.transaction((): UploadAck => {
      this.admitSession(batch.session, keySha256, receivedAt);
      const ack: UploadAck = { stored: [], duplicates: [] };
      for (const record of batch.records) {
        const row =
          record.kind === 'trial'
            ? { sequence: record.trial.sequence, at: record.trial.respondedAt, event: null, body: JSON.stringify(record.trial) }
            : { sequence: null, at: record.at, event: record.event, body: JSON.stringify(record) };
        const { changes } = this.statement(
          `INSERT INTO records (session_id, record_id, kind, sequence, at, event, body, received_at)
           VALUES (@sessionId, @recordId, @kind, @sequence, @at, @event, @body, @receivedAt)
           ON CONFLICT (session_id, record_id) DO NOTHING`,
        ).run({ sessionId: batch.session.sessionId, recordId: record.recordId, kind: record.kind, receivedAt, ...row });
        (changes === 1 ? ack.stored : ack.duplicates).push(record.recordId);
      }
      return ack;
    }).immediate();
  }

  /** Every trial, ordered by session start, then session, then sequence. */
  trials(): TrialRecord[] {
    const rows = this.statement(
      `SELECT r.body FROM records r JOIN sessions s USING (session_id)
       WHERE r.kind = 'trial' ORDER BY s.started_ms, s.session_id, r.sequence, r.record_id`,
    ).all() as { body: string }[];
    return rows.map((r) => JSON.parse(r.body) as TrialRecord);
  }

  sessions(): SessionSummary[] {
    const rows = this.statement(
      `SELECT s.session_id AS sessionId, s.session_key AS sessionKey, s.participant, s.protocol_id AS protocolId,
              s.protocol_hash AS protocolHash, s.started_at AS startedAt,
              (SELECT at FROM records WHERE session_id = s.session_id AND kind = 'trial'
                ORDER BY sequence DESC LIMIT 1) AS lastTrialAt,
              (SELECT count(*) FROM records WHERE session_id = s.session_id AND kind = 'trial') AS trials,
              (SELECT at FROM records WHERE session_id = s.session_id AND kind = 'event' AND event = 'finished'
                ORDER BY at LIMIT 1) AS finishedAt,
              (SELECT json_extract(body, '$.data') FROM records WHERE session_id = s.session_id AND kind = 'event'
                AND event = 'environment' LIMIT 1) AS environment,
              (SELECT json_group_array(json(reasons)) FROM (SELECT json_extract(body, '$.data.reasons') AS reasons FROM records
                WHERE session_id = s.session_id AND kind = 'event' AND event = 'preflight-refused' ORDER BY at)) AS refusals,
              (SELECT condition FROM assignments WHERE session_id = s.session_id) AS condition
       FROM sessions s ORDER BY s.started_ms, s.session_id`,
    ).all() as (Omit<SessionSummary, 'finished' | 'environment' | 'refusals'> & { environment: string | null; refusals: string })[];
    return rows.map((r) => ({
      ...r,
      finished: r.finishedAt !== null,
      environment: r.environment === null ? null : (JSON.parse(r.environment) as Record<string, unknown>),
      refusals: (JSON.parse(r.refusals) as (string[] | null)[]).flatMap((reasons) => reasons ?? []),
    }));
  }

  /**
   * The session's condition group: the one it has, or (first asked) the group with the fewest
   * live sessions of this protocol, ties to the first declared (conditions.ts `balancedChoice`).
   * A session is live once assigned until it finishes or has sent nothing for
   * `abandonAfterMs`; finished ones count for good. One immediate transaction, so two
   * participants consenting at once cannot both take the last place.
   */
  assign(session: SessionHeader, keySha256: Buffer, balanced: BalancedGroups, nowMs: number): string {
    const at = new Date(nowMs).toISOString();
    const cutoff = new Date(nowMs - balanced.abandonAfterMs).toISOString();
    return this.db.transaction(() => {
      this.admitSession(session, keySha256, at);
      const known = this.statement(`SELECT condition FROM assignments WHERE session_id = ?`).get(session.sessionId) as { condition: string } | undefined;
      if (known !== undefined) return known.condition;
      const live = this.statement(
        `SELECT a.condition AS condition, count(*) AS n FROM assignments a
         WHERE a.protocol_id = @protocolId AND a.protocol_hash = @protocolHash AND (
           a.assigned_at >= @cutoff
           OR EXISTS (SELECT 1 FROM records r WHERE r.session_id = a.session_id
                      AND (r.received_at >= @cutoff OR (r.kind = 'event' AND r.event = 'finished'))))
         GROUP BY a.condition`,
      ).all({ protocolId: session.protocolId, protocolHash: session.protocolHash, cutoff }) as { condition: string; n: number }[];
      const condition = balancedChoice(balanced.groups, new Map(live.map((r) => [r.condition, r.n])));
      this.statement(
        `INSERT INTO assignments (session_id, protocol_id, protocol_hash, condition, assigned_at) VALUES (?, ?, ?, ?, ?)`,
      ).run(session.sessionId, session.protocolId, session.protocolHash, condition, at);
      return condition;
    }).immediate();
  }

  /** The researcher's export, the same text as the participant-side download. */
  exportText(format: ExportFormat): string {
    const trials = this.trials();
    return format === 'csv' ? toCsv(trials) : toJson(trials);
  }

  close(): void {
    this.db.close();
  }

  private admitSession(session: SessionHeader, keySha256: Buffer, receivedAt: string): void {
    const known = this.statement(
      `SELECT key_sha256, session_key, participant, protocol_id, protocol_hash FROM sessions WHERE session_id = ?`,
    ).get(session.sessionId) as
      | { key_sha256: Buffer; session_key: string; participant: string; protocol_id: string; protocol_hash: string }
      | undefined;
    if (known === undefined) {
      this.statement(
        `INSERT INTO sessions (session_id, key_sha256, session_key, participant, protocol_id, protocol_hash,
                               started_at, started_ms, recruitment, received_at)
         VALUES (@sessionId, @key, @sessionKey, @participant, @protocolId, @protocolHash,
                 @startedAt, @startedMs, @recruitment, @receivedAt)`,
      ).run({
        ...session,
        key: keySha256,
        startedMs: Date.parse(session.startedAt),
        recruitment: JSON.stringify(session.recruitment),
        receivedAt,
      });
      return;
    }
    if (!timingSafeEqual(known.key_sha256, keySha256)) {
      throw new SessionMismatch(`session ${session.sessionId} was started with another write key`);
    }
    const stored: Record<string, string> = {
      sessionKey: known.session_key,
      participant: known.participant,
      protocolId: known.protocol_id,
      protocolHash: known.protocol_hash,
    };
    for (const [field, value] of Object.entries(stored)) {
      if (session[field as keyof SessionHeader] !== value) {
        throw new SessionMismatch(`session.${field} differs from the one session ${session.sessionId} started with`);
      }
    }
  }

  /** Prepared once per connection: better-sqlite3 does not cache statements itself. */
  private statement(sql: string): Database.Statement {
    let statement = this.statements.get(sql);
    if (statement === undefined) {
      statement = this.db.prepare(sql);
      this.statements.set(sql, statement);
    }
    return statement;
  }
}

/** Checks the file is a results database of this version; a writer creates the tables in a fresh one. */
function prepareSchema(db: Database.Database, file: string, readonly: boolean): void {
  const applicationId = db.pragma('application_id', { simple: true }) as number;
  const version = db.pragma('user_version', { simple: true }) as number;
  const empty = (db.prepare(`SELECT count(*) AS n FROM sqlite_master`).get() as { n: number }).n === 0;
  if (applicationId === 0 && version === 0 && empty) {
    if (readonly) throw new Error(`${file} holds no results yet (an empty SQLite file)`);
    db.pragma('journal_mode = WAL');
    db.transaction(() => {
      db.exec(SCHEMA);
      db.pragma(`application_id = ${APPLICATION_ID}`);
      db.pragma(`user_version = ${SCHEMA_VERSION}`);
    }).immediate();
  } else if (applicationId !== APPLICATION_ID) {
    throw new Error(`${file} is an SQLite file but not a Mocap Perception Lab results database`);
  } else if (version > SCHEMA_VERSION || (version < SCHEMA_VERSION && (readonly || MIGRATIONS[version] === undefined))) {
    const advice = version > SCHEMA_VERSION ? 'update this receiver' : 'open it once with `npm run serve:study` to upgrade it';
    throw new Error(`${file} has results schema version ${version}; this receiver reads version ${SCHEMA_VERSION} (${advice})`);
  } else if (!readonly) {
    db.pragma('journal_mode = WAL');
    db.transaction(() => {
      for (let v = version; v < SCHEMA_VERSION; v++) db.exec(MIGRATIONS[v]);
      db.pragma(`user_version = ${SCHEMA_VERSION}`);
    }).immediate();
  }
  if (!readonly) db.pragma('foreign_keys = ON');
}

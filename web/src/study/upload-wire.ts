/**
 * What the participant's browser sends to a results receiver (the self-hosted server's
 * `POST <prefix>api/records`, or one `jatos.appendResultData` line), and what the receiver
 * answers. The contract is in web/deploy/DEPLOY.md ("Results on the wire"); both sides
 * validate against the schema below.
 *
 * Every record has a stable `recordId`, so a batch sent twice (a lost answer, a resumed
 * session, a pagehide flush racing a normal send) is stored once.
 */
import { MAX_FIELD_CHARS, trialRecordSchema } from './record-schema.ts';
import type { TrialRecord } from './study-records.ts';

export const WIRE_VERSION = 1;

/** A batch stays below the 64 KiB a browser allows for keepalive requests in flight. */
export const MAX_BATCH_BYTES = 60_000;
export const MAX_BATCH_RECORDS = 50;

/** Who sent the batch; the same for every batch of one browser session. */
export interface SessionHeader {
  /** Random per browser session (crypto.randomUUID): two browsers of one participant are two sessions. */
  sessionId: string;
  /** `<protocol id>/<participant id>`, as on every trial record. */
  sessionKey: string;
  participant: string;
  protocolId: string;
  protocolHash: string;
  startedAt: string;
  recruitment: Record<string, string>;
}

/**
 * Session events a researcher needs to see even when no trial follows: milestones, the
 * machine the session ran on (its data is environment.ts's EnvironmentReport) and pre-flight
 * refusals (their data names the reasons).
 */
export const SESSION_EVENTS = ['started', 'environment', 'preflight-refused', 'finished'] as const;
export type SessionEventName = (typeof SESSION_EVENTS)[number];

/** Events a session may send more than once (a participant refused, then retrying); each carries its own id. */
const REPEATED_EVENTS: ReadonlySet<SessionEventName> = new Set(['preflight-refused']);

/**
 * An event's recordId: `<sessionId>/<event>` for the once-per-session events, so a receiver
 * keeps one of each; `<sessionId>/<event>/<uuid>` for repeated ones.
 */
export function eventRecordId(sessionId: string, event: SessionEventName, unique?: string): string {
  return REPEATED_EVENTS.has(event) ? `${sessionId}/${event}/${unique ?? crypto.randomUUID()}` : `${sessionId}/${event}`;
}

/** Why a received event's recordId is not the one its session and name give, or null when it is. */
export function eventRecordIdProblem(sessionId: string, event: SessionEventName, recordId: string): string | null {
  if (!REPEATED_EVENTS.has(event)) return recordId === `${sessionId}/${event}` ? null : `must be ${sessionId}/${event}`;
  const prefix = `${sessionId}/${event}/`;
  return recordId.startsWith(prefix) && /^[0-9a-f-]{36}$/.test(recordId.slice(prefix.length)) ? null : `must be ${prefix}<uuid>`;
}

export type OutboxRecord =
  | { recordId: string; kind: 'trial'; trial: TrialRecord }
  | { recordId: string; kind: 'event'; event: SessionEventName; at: string; data?: Record<string, unknown> };

export interface UploadBatch {
  version: typeof WIRE_VERSION;
  session: SessionHeader;
  records: OutboxRecord[];
}

/**
 * `POST <prefix>api/assign` (with the session's write key): the self-hosted receiver puts a
 * consenting session of a protocol with `conditions` in a group (conditions.ts, `balanced`).
 * Asking again answers the same group.
 */
export interface AssignRequest {
  version: typeof WIRE_VERSION;
  session: SessionHeader;
}

export interface AssignAnswer {
  condition: string;
  method: 'balanced';
}

/** The receiver's answer to a stored batch (HTTP 200): each recordId in one of the lists. */
export interface UploadAck {
  stored: string[];
  duplicates: string[];
}

const ID = { type: 'string', minLength: 1, maxLength: 256 };
const TEXT = { type: 'string', maxLength: MAX_FIELD_CHARS };
const TIMESTAMP = { type: 'string', format: 'date-time', maxLength: 64 };

function sessionHeaderSchema(): Record<string, unknown> {
  return {
    type: 'object',
    additionalProperties: false,
    required: ['sessionId', 'sessionKey', 'participant', 'protocolId', 'protocolHash', 'startedAt', 'recruitment'],
    properties: {
      sessionId: { type: 'string', pattern: '^[A-Za-z0-9-]{8,64}$' },
      sessionKey: ID,
      participant: { type: 'string', pattern: '^[A-Za-z0-9_.-]{1,128}$' },
      protocolId: ID,
      protocolHash: { type: 'string', pattern: '^[0-9a-f]{64}$' },
      startedAt: TIMESTAMP,
      recruitment: { type: 'object', maxProperties: 32, additionalProperties: TEXT },
    },
  };
}

/** JSON Schema (draft-07) of an AssignRequest. */
export function assignRequestSchema(): Record<string, unknown> {
  return {
    type: 'object',
    additionalProperties: false,
    required: ['version', 'session'],
    properties: { version: { const: WIRE_VERSION }, session: sessionHeaderSchema() },
  };
}

/** JSON Schema (draft-07) of an UploadBatch. */
export function uploadBatchSchema(): Record<string, unknown> {
  return {
    type: 'object',
    additionalProperties: false,
    required: ['version', 'session', 'records'],
    properties: {
      version: { const: WIRE_VERSION },
      session: sessionHeaderSchema(),
      records: {
        type: 'array',
        minItems: 1,
        maxItems: MAX_BATCH_RECORDS,
        items: {
          oneOf: [
            {
              type: 'object',
              additionalProperties: false,
              required: ['recordId', 'kind', 'trial'],
              properties: { recordId: ID, kind: { const: 'trial' }, trial: trialRecordSchema() },
            },
            {
              type: 'object',
              additionalProperties: false,
              required: ['recordId', 'kind', 'event', 'at'],
              properties: {
                recordId: ID,
                kind: { const: 'event' },
                event: { enum: [...SESSION_EVENTS] },
                at: TIMESTAMP,
                data: { type: 'object', maxProperties: 64 },
              },
            },
          ],
        },
      },
    },
  };
}

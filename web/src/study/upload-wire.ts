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

/** Session milestones a researcher needs to see even when no trial follows. */
export type SessionEventName = 'started' | 'finished';

export type OutboxRecord =
  | { recordId: string; kind: 'trial'; trial: TrialRecord }
  | { recordId: string; kind: 'event'; event: SessionEventName; at: string; data?: Record<string, unknown> };

export interface UploadBatch {
  version: typeof WIRE_VERSION;
  session: SessionHeader;
  records: OutboxRecord[];
}

/** The receiver's answer to a stored batch (HTTP 200): each recordId in one of the lists. */
export interface UploadAck {
  stored: string[];
  duplicates: string[];
}

const ID = { type: 'string', minLength: 1, maxLength: 256 };
const TEXT = { type: 'string', maxLength: MAX_FIELD_CHARS };
const TIMESTAMP = { type: 'string', format: 'date-time', maxLength: 64 };

/** JSON Schema (draft-07) of an UploadBatch. */
export function uploadBatchSchema(): Record<string, unknown> {
  return {
    type: 'object',
    additionalProperties: false,
    required: ['version', 'session', 'records'],
    properties: {
      version: { const: WIRE_VERSION },
      session: {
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
      },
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
                event: { enum: ['started', 'finished'] },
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

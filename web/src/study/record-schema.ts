/**
 * The trial record's columns as data: their order in every export (`RESULT_COLUMNS`), their
 * types, and the JSON Schema a receiver checks uploaded records against. The participant-side
 * export, the self-hosted receiver and its offline export all read this one table.
 */
import type { TrialRecord } from './study-records.ts';

type FieldType = 'string' | 'string?' | 'integer' | 'integer?' | 'number' | 'number?' | 'boolean?' | 'block';

/** In export order; new columns go at the end (external scripts read the first ones by position). */
const TRIAL_FIELDS = [
  ['trialId', 'string'], ['sessionKey', 'string'], ['sequence', 'integer'], ['participant', 'string'],
  ['protocolId', 'string'], ['protocolHash', 'string'], ['trial', 'string'], ['block', 'block'], ['index', 'integer'],
  ['procedure', 'string'], ['track', 'string?'], ['caseId', 'string?'], ['condition', 'string?'], ['method', 'string?'],
  ['run', 'string?'], ['clip', 'string'], ['clipFile', 'string'], ['codec', 'string'], ['knob', 'string'],
  ['knobValue', 'number'], ['level', 'number'], ['params', 'string'], ['cr', 'number?'], ['referenceSide', 'string?'],
  ['response', 'string'], ['correct', 'boolean?'], ['scoreA', 'number?'], ['scoreB', 'number?'],
  ['scoreReference', 'number?'], ['scoreTest', 'number?'], ['difference', 'number?'], ['score', 'number?'],
  ['rtMs', 'integer'], ['levelAfter', 'number?'], ['reversals', 'integer?'], ['thresholdAfter', 'number?'],
  ['refreshHz', 'number?'], ['frames', 'integer'], ['droppedFrames', 'integer'], ['longestFrameMs', 'number?'],
  ['presentationMs', 'integer'], ['presentedAt', 'string'], ['respondedAt', 'string'], ['recruitment', 'string'],
  ['sessionId', 'string'], ['databaseSha256', 'string?'],
  ['viewportWidth', 'integer?'], ['viewportHeight', 'integer?'], ['canvasWidthPx', 'integer?'], ['canvasHeightPx', 'integer?'],
  ['fullscreen', 'boolean?'], ['fullscreenExits', 'integer?'], ['blurs', 'integer?'], ['hiddenCount', 'integer?'],
  ['awayMs', 'integer?'], ['pausedMs', 'integer?'], ['assignedCondition', 'string?'], ['assignment', 'string?'],
  ['figureHeightPx', 'number?'], ['pxPerCm', 'number?'], ['part', 'string?'], ['partIndex', 'integer?'],
] as const satisfies readonly (readonly [keyof TrialRecord, FieldType])[];

/** Compile-time check that the table names every field of TrialRecord exactly once. */
type Listed = (typeof TRIAL_FIELDS)[number][0];
const everyFieldListed: [Exclude<keyof TrialRecord, Listed>] extends [never] ? true : never = true;
void everyFieldListed;

export const RESULT_COLUMNS: readonly (keyof TrialRecord)[] = TRIAL_FIELDS.map(([name]) => name);

/** Columns read back as numbers from CSV. */
export const NUMERIC_COLUMNS: ReadonlySet<keyof TrialRecord> = new Set(
  TRIAL_FIELDS.filter(([, type]) => type.startsWith('integer') || type.startsWith('number')).map(([name]) => name),
);

/** Columns read back as booleans from CSV. */
export const BOOLEAN_COLUMNS: ReadonlySet<keyof TrialRecord> = new Set(
  TRIAL_FIELDS.filter(([, type]) => type === 'boolean?').map(([name]) => name),
);

/** Longest string a receiver accepts in one field (params and recruitment are JSON text). */
export const MAX_FIELD_CHARS = 4096;

function fieldSchema(type: FieldType): Record<string, unknown> {
  const text = { type: 'string', maxLength: MAX_FIELD_CHARS };
  switch (type) {
    case 'string': return text;
    case 'string?': return { anyOf: [text, { type: 'null' }] };
    case 'block': return { enum: ['training', 'test', 'catch'] };
    case 'boolean?': return { type: ['boolean', 'null'] };
    default: {
      const base = type.replace('?', '');
      return type.endsWith('?') ? { type: [base, 'null'] } : { type: base };
    }
  }
}

/** JSON Schema (draft-07) of one TrialRecord: every column present, nothing else. */
export function trialRecordSchema(): Record<string, unknown> {
  return {
    type: 'object',
    additionalProperties: false,
    required: [...RESULT_COLUMNS],
    properties: Object.fromEntries(TRIAL_FIELDS.map(([name, type]) => [name, fieldSchema(type)])),
  };
}

/**
 * The JSON Schema of protocol files. The procedure parameter schemas are the procedures' own
 * (jsPsych style: a procedure declares its parameters as data); this module only assembles
 * them. `study-protocols/protocol.schema.json` is this object written out; a unit test checks
 * the file is current (regenerate with `npm run simulate -- schema`).
 */
import { EXCLUSION_SCHEMA } from '../analysis/exclusion-rules.ts';
import { CONDITIONS_SCHEMA, PARTS_SCHEMA } from './conditions.ts';
import { ENVIRONMENT_SCHEMA } from './environment.ts';
import { QUEST_PLUS_PARAMS_SCHEMA } from './quest-plus.ts';
import type { SchemaType } from './schema-type.ts';
import { STAIRCASE_PARAMS_SCHEMA } from './staircase.ts';
import { STRINGS_SCHEMA } from './strings.ts';
import { DSCQS_PARAMS_SCHEMA } from './trial-kinds/dscqs.ts';
import { RATING_PARAMS_SCHEMA } from './trial-kinds/rating.ts';

export const PROCEDURE_PARAM_SCHEMAS = {
  staircase: STAIRCASE_PARAMS_SCHEMA,
  'quest-plus': QUEST_PLUS_PARAMS_SCHEMA,
  dscqs: DSCQS_PARAMS_SCHEMA,
  rating: RATING_PARAMS_SCHEMA,
} as const;

export type ProcedureType = keyof typeof PROCEDURE_PARAM_SCHEMAS;
/** A procedure's params as its schema describes them (with the schema defaults filled in). */
export type ProcedureParams<T extends ProcedureType> = SchemaType<(typeof PROCEDURE_PARAM_SCHEMAS)[T]>;
export const ADAPTIVE_TYPES: readonly ProcedureType[] = ['staircase', 'quest-plus'];

const id = { type: 'string', pattern: '^[A-Za-z0-9_.-]+$', minLength: 1, maxLength: 64 } as const;
const text = { type: 'string', maxLength: 4000 } as const;
const page = {
  type: 'object',
  additionalProperties: false,
  required: ['title', 'paragraphs'],
  properties: { title: text, paragraphs: { type: 'array', items: text } },
} as const;

/** One stimulus condition for the rating procedures: a clip at a knob value. */
const ratingCase = {
  type: 'object',
  additionalProperties: false,
  required: ['id', 'clip', 'level'],
  properties: {
    id,
    clip: id,
    level: { type: 'number' },
    /** Overrides of the stimuli's fixed codec params (e.g. weights for the ch. 6 chain study). */
    params: { type: 'object', additionalProperties: { type: ['number', 'string'] } },
    condition: { type: 'string', maxLength: 200, description: 'Condition label the analysis groups by (defaults to the case id).' },
    method: { type: 'string', maxLength: 200, description: 'Method label compared by t-tests (e.g. perceptual vs uniform).' },
    /** For crowd layouts: the other characters' knob values and distances. */
    crowd: {
      type: 'array',
      items: {
        type: 'object',
        additionalProperties: false,
        required: ['level', 'distanceM'],
        properties: { level: { type: 'number' }, distanceM: { type: 'number', minimum: 0 }, offsetM: { type: 'number' } },
      },
    },
  },
} as const;

const procedureTypes = Object.keys(PROCEDURE_PARAM_SCHEMAS);

export function protocolSchema(): Record<string, unknown> {
  return {
    $schema: 'http://json-schema.org/draft-07/schema#',
    $id: 'https://mocap-perception-lab/study-protocols/protocol.schema.json',
    title: 'Mocap Perception Lab study protocol',
    type: 'object',
    additionalProperties: false,
    required: ['id', 'title', 'version', 'seed', 'consent', 'instructions', 'stimuli', 'procedure', 'presentation', 'completion'],
    properties: {
      $schema: { type: 'string' },
      id,
      title: text,
      version: { type: 'integer', minimum: 1 },
      description: text,
      source: { ...text, description: 'Where the design comes from (thesis chapter and lines).' },
      seed: { type: 'string', minLength: 1, description: 'Seed of every random choice, mixed with the participant id.' },
      consent: {
        type: 'object',
        additionalProperties: false,
        required: ['title', 'paragraphs', 'acceptLabel'],
        properties: { title: text, paragraphs: { type: 'array', items: text }, acceptLabel: text },
      },
      instructions: { type: 'array', minItems: 1, items: page },
      stimuli: {
        type: 'object',
        additionalProperties: false,
        required: ['clips', 'codec', 'knob'],
        properties: {
          clips: {
            type: 'array',
            minItems: 1,
            items: {
              type: 'object',
              additionalProperties: false,
              required: ['id', 'file'],
              properties: {
                id,
                file: { type: 'string', description: 'Library id: path in the data folder, e.g. asf-amc/02/02_02.amc.' },
                label: text,
              },
            },
          },
          codec: { ...id, description: 'Codec registry name.' },
          knob: { ...id, description: 'The codec parameter the procedure level (or a case level) sets.' },
          params: { type: 'object', additionalProperties: { type: ['number', 'string'] }, description: 'Fixed codec params.' },
          knobFromLevel: {
            type: 'object',
            additionalProperties: false,
            required: ['scale', 'offset'],
            properties: { scale: { type: 'number' }, offset: { type: 'number' } },
            description: 'knob = offset + scale × level, so a level can be a distortion that rises (e.g. 1 − alpha).',
          },
          primitiveDatabase: {
            type: 'object',
            additionalProperties: false,
            required: ['training'],
            properties: {
              training: { type: 'array', minItems: 1, maxItems: 64, items: { type: 'string' }, description: 'Library ids of the training clips, in order.' },
            },
            description:
              'The database the primitives codec encodes against, trained in the browser before the first stimulus as `mocap-codec db build --train <clips>` does (default: the thesis set, 02_02 + 61_04).',
          },
        },
      },
      procedure: {
        type: 'object',
        additionalProperties: false,
        required: ['type', 'params'],
        properties: {
          type: { enum: procedureTypes },
          params: { type: 'object' },
          tracks: {
            type: 'array',
            minItems: 1,
            items: {
              type: 'object',
              additionalProperties: false,
              required: ['id', 'clip'],
              properties: { id, clip: id },
            },
            description: 'Adaptive procedures: one interleaved track (staircase) per entry.',
          },
          interleave: { enum: ['alternate', 'random'], default: 'alternate' },
          cases: { type: 'array', minItems: 1, items: ratingCase, description: 'Rating procedures: the conditions.' },
          repeat: { type: 'array', items: id, description: 'Case ids shown twice (consistency check).' },
          runs: {
            type: 'array',
            items: {
              type: 'object',
              additionalProperties: false,
              required: ['id', 'question'],
              properties: { id, question: text, instructions: page },
            },
            description: 'Repeat every case once per run with a different question (crowd study).',
          },
          order: { enum: ['shuffle', 'fixed'], default: 'shuffle' },
        },
        allOf: [
          ...Object.entries(PROCEDURE_PARAM_SCHEMAS).map(([type, schema]) => ({
            if: { properties: { type: { const: type } } },
            then: {
              properties: { params: schema },
              required: ADAPTIVE_TYPES.includes(type as ProcedureType) ? ['tracks'] : ['cases'],
            },
          })),
        ],
      },
      training: {
        type: 'object',
        additionalProperties: false,
        required: ['trials'],
        properties: {
          feedback: { type: 'boolean', default: false },
          trials: {
            type: 'array',
            items: {
              type: 'object',
              additionalProperties: false,
              required: ['clip', 'level'],
              properties: { clip: id, level: { type: 'number' }, label: text },
            },
          },
        },
      },
      presentation: {
        type: 'object',
        additionalProperties: false,
        required: ['layout', 'question'],
        properties: {
          layout: { enum: ['side-by-side', 'sequential', 'crowd'] },
          question: text,
          loops: { type: 'integer', minimum: 1, default: 1, description: 'Plays before responses are enabled.' },
          leftLabel: text,
          rightLabel: text,
          figureHeight: {
            type: 'object',
            additionalProperties: false,
            required: ['value', 'unit'],
            description:
              'The figure\'s height on screen (its whole trajectory, every frame): CSS px, or cm / degrees of visual angle after the credit-card calibration (README "Stimulus size"). The camera is then fixed, looking straight at the figures.',
            properties: {
              value: { type: 'number', exclusiveMinimum: 0 },
              unit: { enum: ['px', 'cm', 'deg'] },
              viewingDistanceCm: { type: 'number', exclusiveMinimum: 0, description: 'Needed for deg: the viewing distance the participant is asked to keep.' },
            },
          },
        },
      },
      catchTrials: {
        type: 'object',
        additionalProperties: false,
        required: ['everyTrials', 'level'],
        properties: {
          everyTrials: { type: 'integer', minimum: 2, description: 'One obvious trial after every N test trials.' },
          level: { type: 'number', description: 'A level every attentive participant gets right.' },
        },
      },
      exclusion: EXCLUSION_SCHEMA,
      breaks: {
        type: 'object',
        additionalProperties: false,
        required: ['everyTrials'],
        properties: { everyTrials: { type: 'integer', minimum: 1 }, message: text },
      },
      debrief: page,
      completion: {
        type: 'object',
        additionalProperties: false,
        required: ['message'],
        properties: {
          message: text,
          redirectUrl: { type: 'string', pattern: '^https?://', description: 'Opened after results are stored; {PARAM} placeholders are filled from recruitment params.' },
        },
      },
      upload: {
        type: 'object',
        additionalProperties: false,
        required: ['url'],
        description: 'The results receiver: every trial is sent as soon as it is stored (web/deploy/DEPLOY.md). Relative URLs resolve against the study page, so one build works wherever it is deployed; inside JATOS results go to JATOS instead.',
        properties: {
          url: { type: 'string', minLength: 1, maxLength: 2048, pattern: '^(https?://|/|[A-Za-z0-9._~-])', description: 'e.g. "api/records" for `npm run serve:study`.' },
        },
      },
      environment: ENVIRONMENT_SCHEMA,
      strings: STRINGS_SCHEMA,
      conditions: CONDITIONS_SCHEMA,
      parts: PARTS_SCHEMA,
      recruitment: {
        type: 'object',
        additionalProperties: false,
        properties: { params: { type: 'array', items: id, description: 'URL parameters to record (e.g. PROLIFIC_PID).' } },
      },
    },
  };
}

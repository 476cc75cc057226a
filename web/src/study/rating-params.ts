/**
 * Parameter schemas of the two rating procedures. DSCQS (ITU-R BT.500): each case plays
 * A, grey, B, grey, A*, grey, B* with the reference hidden at A or B, then both are rated.
 * Side-by-side rating (thesis ch. 3): original next to the compressed clip, one score.
 */

export interface RatingScale {
  min: number;
  max: number;
  step: number;
  labels?: string[];
}

export interface DscqsParams {
  scale: RatingScale;
  /** How long each of A, B, A*, B* plays (ms); 0 = one loop of the clip. */
  stimulusMs: number;
  /** Mid-grey card between presentations (BT.500 suggests ~3 s). */
  greyMs: number;
}

export interface RatingParams {
  scale: RatingScale;
  /** Whole-session cap in minutes (thesis ch. 3: 40). 0 = none. */
  timeCapMinutes: number;
}

const SCALE_SCHEMA = {
  type: 'object',
  additionalProperties: false,
  required: ['min', 'max', 'step'],
  properties: {
    min: { type: 'number' },
    max: { type: 'number' },
    step: { type: 'number', exclusiveMinimum: 0 },
    labels: { type: 'array', items: { type: 'string' }, description: 'One label per integer score from min to max.' },
  },
} as const;

export const DSCQS_PARAMS_SCHEMA = {
  type: 'object',
  additionalProperties: false,
  required: ['scale'],
  properties: {
    scale: SCALE_SCHEMA,
    stimulusMs: { type: 'integer', minimum: 0, default: 0 },
    greyMs: { type: 'integer', minimum: 0, default: 3000 },
  },
} as const;

export const RATING_PARAMS_SCHEMA = {
  type: 'object',
  additionalProperties: false,
  required: ['scale'],
  properties: {
    scale: SCALE_SCHEMA,
    timeCapMinutes: { type: 'number', minimum: 0, default: 0 },
  },
} as const;

/** The values a scale offers, e.g. 1, 1.5, …, 5. */
export function scaleValues(scale: RatingScale): number[] {
  const out: number[] = [];
  const n = Math.round((scale.max - scale.min) / scale.step);
  for (let i = 0; i <= n; i++) out.push(Math.round((scale.min + i * scale.step) * 1e6) / 1e6);
  return out;
}

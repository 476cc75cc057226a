/** The response scale of the rating kinds (DSCQS, rating, crowd): its schema, type and values. */
import type { SchemaType } from '../schema-type.ts';

export const SCALE_SCHEMA = {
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

export type RatingScale = SchemaType<typeof SCALE_SCHEMA>;

/** The values a scale offers, e.g. 1, 1.5, …, 5. */
export function scaleValues(scale: RatingScale): number[] {
  const out: number[] = [];
  const n = Math.round((scale.max - scale.min) / scale.step);
  for (let i = 0; i <= n; i++) out.push(Math.round((scale.min + i * scale.step) * 1e6) / 1e6);
  return out;
}

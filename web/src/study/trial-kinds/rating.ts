/**
 * Side-by-side rating (thesis ch. 3): the original next to the compressed clip, one score on
 * the procedure's scale (buttons, or digit keys for whole-number scores).
 */
import { el } from '../dom.ts';
import type { SchemaType } from '../schema-type.ts';
import { SCALE_SCHEMA, scaleValues } from './scale.ts';
import { procedureParams, ResponseButtons, UNSCORED, wait, type TrialKind } from './trial-kind.ts';

export const RATING_PARAMS_SCHEMA = {
  type: 'object',
  additionalProperties: false,
  required: ['scale'],
  properties: {
    scale: SCALE_SCHEMA,
    /** Whole-session cap in minutes (thesis ch. 3: 40). 0 = none. */
    timeCapMinutes: { type: 'number', minimum: 0, default: 0 },
  },
} as const;

export type RatingParams = SchemaType<typeof RATING_PARAMS_SCHEMA>;

export interface RatingResponse {
  score: number;
}

export const rating = {
  runs: (protocol) => protocol.procedure.type === 'rating' && protocol.presentation.layout !== 'crowd',
  referenceSides: null,
  outcomes: [null],
  view: 'figures',
  present(stage, _trial, stimulus) {
    stage.showFigures([stimulus.original, stimulus.test.motion]);
    return wait(stage.loopMs());
  },
  controls({ document: d, protocol, setKeys }, _trial, submit) {
    const { scale } = procedureParams(protocol, 'rating');
    const buttons = new ResponseButtons(d);
    const row = el(d, 'div', { className: 'scale-row' }, scaleValues(scale).map((value) =>
      buttons.add(String(value), `rate-${value}`, () => submit({ score: value })),
    ));
    // Digit keys pick the whole-number scores.
    setKeys((event) => {
      if (/^[0-9]$/.test(event.key)) d.querySelector<HTMLButtonElement>(`[data-testid="rate-${event.key}"]`)?.click();
    });
    return { elements: [row], enable: () => buttons.enable() };
  },
  score: (_trial, { score }) => ({ ...UNSCORED, response: String(score), score }),
} satisfies TrialKind<RatingResponse>;

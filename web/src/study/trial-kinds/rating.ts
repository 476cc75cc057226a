/**
 * Side-by-side rating (thesis ch. 3): the original next to the compressed clip, one score on
 * the procedure's scale (buttons; or digit keys for whole-number scores, ←/→ and Enter for any).
 */
import { el } from '../dom.ts';
import type { SchemaType } from '../schema-type.ts';
import { SCALE_SCHEMA, scaleValues } from './scale.ts';
import { ScaleKeys } from './scale-keys.ts';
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
    const values = scaleValues(scale);
    const cells = values.map((value) => buttons.add(String(value), `rate-${value}`, () => submit({ score: value })));
    // Digits answer with whole scores at once; ←/→ move over every score and Enter answers.
    const keys = new ScaleKeys(cells, values, false);
    setKeys((event) => {
      if (event.key === 'Enter') keys.highlighted()?.click();
      else keys.key(event);
    });
    return { elements: [el(d, 'div', { className: 'scale-row' }, cells)], enable: () => buttons.enable() };
  },
  score: (_trial, { score }) => ({ ...UNSCORED, response: String(score), score }),
} satisfies TrialKind<RatingResponse>;

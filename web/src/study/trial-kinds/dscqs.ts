/**
 * BT.500 double-stimulus continuous quality scale: A, grey, B, grey, A*, grey, B* with the
 * original hidden at A or B (drawn per trial), then A and B are each rated on the scale and
 * "Next" submits the pair (or with the keyboard: ↑/↓ row, ←/→ or a digit score, Enter). Records both scores, which one was the reference, and the
 * difference score (reference − test) the analysis averages.
 */
import { button, el } from '../dom.ts';
import type { SchemaType } from '../schema-type.ts';
import { SCALE_SCHEMA, scaleValues } from './scale.ts';
import { ScaleKeys } from './scale-keys.ts';
import { procedureParams, ResponseButtons, UNSCORED, wait, type TrialKind } from './trial-kind.ts';

export const DSCQS_PARAMS_SCHEMA = {
  type: 'object',
  additionalProperties: false,
  required: ['scale'],
  properties: {
    scale: SCALE_SCHEMA,
    /** How long each of A, B, A*, B* plays (ms); 0 = one loop of the clip. */
    stimulusMs: { type: 'integer', minimum: 0, default: 0 },
    /** Mid-grey card between presentations (BT.500 suggests ~3 s). */
    greyMs: { type: 'integer', minimum: 0, default: 3000 },
  },
} as const;

export type DscqsParams = SchemaType<typeof DSCQS_PARAMS_SCHEMA>;

export interface DscqsResponse {
  a: number;
  b: number;
}

export const dscqs = {
  runs: (protocol) => protocol.procedure.type === 'dscqs',
  referenceSides: ['A', 'B'],
  outcomes: [null],
  view: 'figures',
  async present(stage, trial, stimulus, protocol) {
    const params = procedureParams(protocol, 'dscqs');
    const [a, b] = trial.referenceSide === 'A' ? [stimulus.original, stimulus.test.motion] : [stimulus.test.motion, stimulus.original];
    const duration = params.stimulusMs > 0 ? params.stimulusMs : stage.loopMs();
    const sequence = [['A', a], ['B', b], ['A*', a], ['B*', b]] as const;
    for (const [i, [label, motion]] of sequence.entries()) {
      if (!stage.current()) return;
      if (i > 0) {
        stage.grey(true);
        stage.label('');
        await wait(params.greyMs);
        stage.grey(false);
      }
      stage.label(label);
      stage.showFigures([motion]);
      await wait(duration);
    }
    stage.label(stage.strings.rateBoth);
  },
  controls({ document: d, protocol, setKeys, strings }, _trial, submit) {
    const { scale } = procedureParams(protocol, 'dscqs');
    const values = scaleValues(scale);
    const buttons = new ResponseButtons(d);
    const chosen: { a: number | null; b: number | null } = { a: null, b: null };
    // Not among `buttons`: it enables once both A and B are rated, not with the scale.
    const next = button(d, strings.next, 'next', () => {
      if (chosen.a !== null && chosen.b !== null) submit({ a: chosen.a, b: chosen.b });
    });
    next.disabled = true;
    const rows = { a: [] as HTMLButtonElement[], b: [] as HTMLButtonElement[] };
    const row = (which: 'a' | 'b') => {
      const cells = values.map((value) => {
        const label = scale.labels?.[value - scale.min] ? `${value} ${scale.labels[value - scale.min]}` : String(value);
        const b = buttons.add(label, `rate-${which}-${value}`, () => {
          chosen[which] = value;
          for (const other of rows[which]) other.classList.toggle('selected', other === b);
          next.disabled = chosen.a === null || chosen.b === null;
        });
        rows[which].push(b);
        return b;
      });
      return el(d, 'div', { className: 'scale-row', testId: `scale-row-${which}` }, [el(d, 'strong', { text: which.toUpperCase() }), ...cells]);
    };
    const elements = [row('a'), row('b'), next];
    // ↑/↓ pick the row (A first), ←/→ or a digit choose its score (a digit in A moves on to B), Enter is Next.
    const keys = { a: new ScaleKeys(rows.a, values, true), b: new ScaleKeys(rows.b, values, true) };
    let active: 'a' | 'b' = 'a';
    const activate = (which: 'a' | 'b') => {
      active = which;
      for (const w of ['a', 'b'] as const) elements[w === 'a' ? 0 : 1].classList.toggle('active', w === which);
    };
    setKeys((event) => {
      if (event.key === 'ArrowUp') activate('a');
      else if (event.key === 'ArrowDown') activate('b');
      else if (event.key === 'Enter') next.click();
      else if (keys[active].key(event) && /^[0-9]$/.test(event.key) && active === 'a') activate('b');
    });
    return { elements, enable: () => {
      buttons.enable();
      activate('a');
    } };
  },
  score(trial, { a, b }) {
    const [reference, test] = trial.referenceSide === 'A' ? [a, b] : [b, a];
    return { ...UNSCORED, response: `A=${a};B=${b}`, scoreA: a, scoreB: b, scoreReference: reference, scoreTest: test, difference: reference - test };
  },
} satisfies TrialKind<DscqsResponse>;

/**
 * Two-alternative forced choice (the adaptive procedures, staircase and QUEST+): the original
 * and the compressed clip side by side, the original on a side drawn per trial; the
 * participant picks the one they think is the original (buttons or ←/→), which is correct or
 * not and steps the track.
 */
import { ADAPTIVE_TYPES } from '../protocol-schema.ts';
import { ResponseButtons, UNSCORED, wait, type TrialKind } from './trial-kind.ts';

export interface TwoAfcResponse {
  choice: 'left' | 'right';
}

export const twoAfc = {
  runs: (protocol) => ADAPTIVE_TYPES.includes(protocol.procedure.type),
  referenceSides: ['left', 'right'],
  outcomes: [true, false],
  view: 'figures',
  present(stage, trial, stimulus) {
    const pair = [stimulus.original, stimulus.test.motion];
    stage.showFigures(trial.referenceSide === 'left' ? pair : pair.reverse());
    return wait(stage.loopMs());
  },
  controls({ document, protocol, setKeys, strings }, _trial, submit) {
    const buttons = new ResponseButtons(document);
    const p = protocol.presentation;
    const left = buttons.add(p.leftLabel ?? strings.left, 'choose-left', () => submit({ choice: 'left' }));
    const right = buttons.add(p.rightLabel ?? strings.right, 'choose-right', () => submit({ choice: 'right' }));
    setKeys((event) => {
      if (event.key === 'ArrowLeft') left.click();
      if (event.key === 'ArrowRight') right.click();
    });
    return { elements: [left, right], enable: () => buttons.enable() };
  },
  score: (trial, { choice }) => ({ ...UNSCORED, response: choice, correct: choice === trial.referenceSide }),
} satisfies TrialKind<TwoAfcResponse>;

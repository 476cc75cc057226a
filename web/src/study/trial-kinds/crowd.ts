/**
 * The crowd layout of the distance study (thesis ch. 6.5), a rating procedure with
 * `presentation.layout: "crowd"`: the compressed clip in front, the case's other characters
 * behind it at their distances; rated, recorded and scored as a rating trial.
 */
import { rating, type RatingResponse } from './rating.ts';
import { wait, type TrialKind } from './trial-kind.ts';

export const crowd = {
  ...rating,
  runs: (protocol) => protocol.procedure.type === 'rating' && protocol.presentation.layout === 'crowd',
  view: 'crowd',
  present(stage, trial, stimulus) {
    const behind = trial.crowd.map((m, i) => ({ motion: stimulus.crowd[i].motion, distanceM: m.distanceM, offsetM: m.offsetM }));
    stage.showCrowd([{ motion: stimulus.test.motion, distanceM: 0, offsetM: 0 }, ...behind]);
    return wait(stage.loopMs());
  },
} satisfies TrialKind<RatingResponse>;

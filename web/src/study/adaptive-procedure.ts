/**
 * The common face of the adaptive procedures (staircase, QUEST+): a pure state machine over
 * JSON-serialisable states, used by the participant flow and by the simulator alike.
 */
import { questPlusStart, questPlusStep, questPlusThreshold, type QuestPlusParams, type QuestPlusState } from './quest-plus.ts';
import { staircaseStart, staircaseStep, staircaseThreshold, type StaircaseParams, type StaircaseState } from './staircase.ts';

export type AdaptiveState = StaircaseState | QuestPlusState;

export interface AdaptiveProcedure {
  readonly type: 'staircase' | 'quest-plus';
  start(): AdaptiveState;
  step(state: AdaptiveState, correct: boolean): AdaptiveState;
  /** The current estimate; null while there is none (a staircase before its first reversal). */
  threshold(state: AdaptiveState): number | null;
}

export function adaptiveProcedure(type: string, params: unknown): AdaptiveProcedure {
  if (type === 'staircase') {
    const p = params as StaircaseParams;
    return {
      type,
      start: () => staircaseStart(p),
      step: (state, correct) => staircaseStep(p, state as StaircaseState, correct),
      threshold: (state) => staircaseThreshold(p, state as StaircaseState),
    };
  }
  if (type === 'quest-plus') {
    const p = params as QuestPlusParams;
    return {
      type,
      start: () => questPlusStart(p),
      step: (state, correct) => questPlusStep(p, state as QuestPlusState, correct),
      threshold: (state) => questPlusThreshold(p, state as QuestPlusState),
    };
  }
  throw new Error(`procedure.type: "${type}" is not an adaptive procedure`);
}

import { describe, expect, it } from 'vitest';
import {
  nominalTarget,
  staircaseStart,
  staircaseStep,
  staircaseThreshold,
  withStaircaseDefaults,
  type StaircaseParams,
  type StaircaseState,
} from '../../web/src/study/staircase.ts';

const thesisRule = withStaircaseDefaults({ startVal: 0.024, stepSizes: [0.002], nDown: 2, nUp: 1, thresholdReversals: 3, stopReversals: 7 });

function run(params: StaircaseParams, answers: string): StaircaseState[] {
  const states = [staircaseStart(params)];
  for (const a of answers) states.push(staircaseStep(params, states[states.length - 1], a === 'c'));
  return states;
}

describe('transformed up-down staircase', () => {
  it('follows the thesis rule by hand: two correct → −0.002, one wrong → +0.002', () => {
    const states = run(thesisRule, 'ccccwccw');
    expect(states.map((s) => s.level)).toEqual([0.024, 0.024, 0.022, 0.022, 0.02, 0.022, 0.022, 0.02, 0.022]);
    const last = states[states.length - 1];
    // Reversals at the levels where the direction changed: 0.020 (down→up), 0.022 (up→down), 0.020.
    expect(last.reversalLevels).toEqual([0.02, 0.022, 0.02]);
    expect(staircaseThreshold(thesisRule, last)).toBeCloseTo((0.02 + 0.022 + 0.02) / 3, 12);
  });

  it('a wrong answer breaks a correct run', () => {
    const states = run(thesisRule, 'cwc');
    expect(states.map((s) => s.level)).toEqual([0.024, 0.024, 0.026, 0.026]);
  });

  it('uses the step for the number of reversals so far, the last one sticking', () => {
    const p = withStaircaseDefaults({ startVal: 10, stepSizes: [4, 2, 1], nDown: 1, nUp: 1, stopReversals: 10 });
    const levels = run(p, 'cwcwcw').map((s) => s.level);
    // 10 →c 6 →w (rev 1) 8 →c (rev 2) 7 →w (rev 3) 8 →c 7 →w 8
    expect(levels).toEqual([10, 6, 8, 7, 8, 7, 8]);
  });

  it('log and dB steps are multiplicative; the threshold is a geometric mean', () => {
    const log = withStaircaseDefaults({ startVal: 1, stepSizes: [1], stepType: 'log', nDown: 1, nUp: 1, stopReversals: 10, thresholdReversals: 2 });
    const states = run(log, 'cwc');
    expect(states.map((s) => s.level)).toEqual([1, 0.1, 1, 0.1]);
    expect(staircaseThreshold(log, states[3])).toBeCloseTo(Math.sqrt(0.1 * 1), 12);
    const db = withStaircaseDefaults({ startVal: 1, stepSizes: [20], stepType: 'db', nDown: 1, nUp: 1, stopReversals: 10 });
    expect(run(db, 'c')[1].level).toBeCloseTo(0.1, 12);
  });

  it('clamps to min/max and can run in the other direction', () => {
    const p = withStaircaseDefaults({ startVal: 0.5, stepSizes: [0.3], nDown: 1, nUp: 1, minVal: 0.1, maxVal: 0.9, harder: 'up', stopReversals: 10 });
    expect(run(p, 'ccww').map((s) => s.level)).toEqual([0.5, 0.8, 0.9, 0.6, 0.3]);
  });

  it('stops on reversals, on trials, on either or on both', () => {
    const both = withStaircaseDefaults({ startVal: 0, stepSizes: [1], nDown: 1, nUp: 1, stopReversals: 2, stopTrials: 6, stopRule: 'all' });
    const states = run(both, 'cwcccc');
    expect(states[3].reversalLevels).toHaveLength(2);
    expect(states.map((s) => s.finished)).toEqual([false, false, false, false, false, false, true]);
    const either = { ...both, stopRule: 'any' as const };
    expect(run(either, 'cwc')[3].finished).toBe(true);
    const cap = withStaircaseDefaults({ startVal: 0, stepSizes: [1], stopReversals: 50, maxTrials: 3 });
    expect(run(cap, 'ccc')[3].finished).toBe(true);
  });

  it('a finished staircase ignores further answers', () => {
    const p = withStaircaseDefaults({ startVal: 0, stepSizes: [1], stopTrials: 1, stopReversals: 0 });
    const done = run(p, 'c')[1];
    expect(staircaseStep(p, done, false)).toBe(done);
  });

  it('nominal targets (Levitt 1971)', () => {
    expect(nominalTarget({ nUp: 1, nDown: 2 })).toBeCloseTo(0.7071, 4);
    expect(nominalTarget({ nUp: 1, nDown: 3 })).toBeCloseTo(0.7937, 4);
    expect(nominalTarget({ nUp: 2, nDown: 1 })).toBeCloseTo(0.2929, 4);
  });

  it('its state survives JSON (what IndexedDB stores)', () => {
    const s = run(thesisRule, 'ccccw')[5];
    const restored = JSON.parse(JSON.stringify(s)) as StaircaseState;
    expect(staircaseStep(thesisRule, restored, true)).toEqual(staircaseStep(thesisRule, s, true));
  });
});

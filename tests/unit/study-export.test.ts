import { describe, expect, it } from 'vitest';
import { summariseFrameTimes } from '../../web/src/study/frame-timing.ts';
import { RESULT_COLUMNS } from '../../web/src/study/record-schema.ts';
import { parseCsv, parseResults, toCsv, toJson } from '../../web/src/study/results-export.ts';
import type { TrialRecord } from '../../web/src/study/study-records.ts';

const record = (over: Partial<TrialRecord>): TrialRecord =>
  Object.fromEntries(RESULT_COLUMNS.map((c) => [c, null])) as unknown as TrialRecord & typeof over;

const row: TrialRecord = {
  ...record({}),
  trialId: 'p/s1/test-0', sessionKey: 'p/s1', sequence: 0, participant: 's1', protocolId: 'p', protocolHash: 'ab', trial: 'test-0',
  block: 'test', index: 0, procedure: 'staircase', track: 'walk', clip: 'walk', clipFile: 'a.amc', codec: 'wavelet', knob: 'alpha',
  knobValue: 0.1, level: 0.9, params: '{"qp":9,"note":"a, \\"b\\""}', cr: 12.5, referenceSide: 'left', response: 'right', correct: false,
  rtMs: 812, levelAfter: 0.92, reversals: 1, thresholdAfter: null, refreshHz: 60, frames: 30, droppedFrames: 1, longestFrameMs: 33.4,
  presentationMs: 500, presentedAt: '2026-01-01T00:00:00Z', respondedAt: '2026-01-01T00:00:01Z', recruitment: '{"PROLIFIC_PID":"x"}',
  sessionId: '0b0e5f2c-1d2e-4f50-9a6b-7c8d9e0f1a2b', databaseSha256: null, viewportWidth: 1280, viewportHeight: 720,
  canvasWidthPx: 2464, canvasHeightPx: 892, fullscreen: false, fullscreenExits: 0, blurs: 1, hiddenCount: 0, awayMs: 240, pausedMs: 0,
  assignedCondition: 'high', assignment: 'hash', figureHeightPx: 400.5, pxPerCm: 40.05, part: 'thesis', partIndex: 0,
};

describe('export', () => {
  it('CSV has one header and one row per trial and reads back to the same records', () => {
    const csv = toCsv([row, { ...row, trialId: 'p/s1/test-1', sequence: 1, correct: true }]);
    const rows = parseCsv(csv);
    expect(rows[0]).toEqual([...RESULT_COLUMNS]);
    expect(rows).toHaveLength(3);
    expect(parseResults(csv)[0]).toEqual(row);
    expect(parseResults(csv)[1].correct).toBe(true);
    expect(parseResults(toJson([row]))).toEqual([row]);
  });

  it('fields with commas, quotes and line breaks survive the round trip', () => {
    const awkward = { ...row, condition: 'a,"b"\r\nc', recruitment: '{"note":"x, y"}' };
    expect(parseResults(toCsv([awkward]))).toEqual([awkward]);
  });

  it('a malformed CSV is an error naming its row, not silently shifted columns', () => {
    expect(() => parseCsv('a,b\r\n1,"2\r\n')).toThrow(/CSV row 2/);
  });
});

describe('frame timing', () => {
  it('refresh rate from the median interval; long frames count the refreshes they hid', () => {
    const stamps = [0, 16.7, 33.4, 50.1, 100.2, 116.9, 133.6];
    const t = summariseFrameTimes(stamps);
    expect(t.refreshHz).toBeCloseTo(59.9, 1);
    expect(t.droppedFrames).toBe(2);
    expect(t.longestFrameMs).toBeCloseTo(50.1, 1);
    expect(t.frames).toBe(7);
    expect(summariseFrameTimes([5]).refreshHz).toBeNull();
  });
});

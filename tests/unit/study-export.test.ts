import { describe, expect, it } from 'vitest';
import { summariseFrameTimes } from '../../web/src/study/frame-timing.ts';
import { parseCsv, parseResults, RESULT_COLUMNS, toCsv, toJson } from '../../web/src/study/results-export.ts';
import { uploadResults, type UploadEnvironment } from '../../web/src/study/results-upload.ts';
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
});

describe('upload', () => {
  const env = (fail: number, calls: unknown[]): UploadEnvironment => ({
    fetch: (async (_url: string, init: RequestInit) => {
      calls.push(init);
      return { ok: calls.length > fail, status: calls.length > fail ? 200 : 503 } as Response;
    }) as unknown as typeof fetch,
    sleep: async () => undefined,
  });
  const payload = { sessionKey: 'p/s1', protocolId: 'p', protocolHash: 'ab', records: [row] };

  it('retries until it succeeds, sending the session key as idempotency key', async () => {
    const calls: RequestInit[] = [];
    expect(await uploadResults({ kind: 'http', url: 'https://x/api', retries: 3 }, payload, env(2, calls))).toBe(3);
    expect((calls[0].headers as Record<string, string>)['idempotency-key']).toBe('p/s1');
    expect(JSON.parse(calls[0].body as string).records[0].trialId).toBe('p/s1/test-0');
  });

  it('gives up after the configured retries with the last error', async () => {
    const calls: RequestInit[] = [];
    await expect(uploadResults({ kind: 'http', url: 'https://x/api', retries: 1 }, payload, env(10, calls))).rejects.toThrow('HTTP 503');
    expect(calls).toHaveLength(2);
  });

  it('JATOS: appends one line per session, and says when jatos.js is missing', async () => {
    const lines: string[] = [];
    const jatos = { appendResultData: async (d: string) => lines.push(d) };
    await uploadResults({ kind: 'jatos' }, payload, { fetch, jatos, sleep: async () => undefined });
    expect(JSON.parse(lines[0]).sessionKey).toBe('p/s1');
    await expect(uploadResults({ kind: 'jatos', retries: 0 }, payload, { fetch, sleep: async () => undefined })).rejects.toThrow('jatos.js missing');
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

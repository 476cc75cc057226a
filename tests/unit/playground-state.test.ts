/**
 * Playground state that must survive round trips: the share URL, the playback clock's frame
 * arithmetic (seek, speed, loop), the sweep's knob sampling and the latency summary.
 */
import { afterEach, beforeEach, describe, expect, it, vi } from 'vitest';
import type { CodecDescription } from '../../web/src/codec/wasm-codec.ts';
import { LatencyMeter } from '../../web/src/playground/latency-meter.ts';
import { runSweep, sweepKnobValues } from '../../web/src/playground/rd-sweep.ts';
import { readShareState, shareUrl } from '../../web/src/playground/share-url.ts';
import { PlaybackClock } from '../../web/src/viewer/playback-clock.ts';
import type { CodecClient } from '../../web/src/codec/codec-client.ts';

const WAVELET: CodecDescription = {
  name: 'wavelet',
  description: '',
  knob: 'alpha',
  knobScale: 'log',
  capabilities: { embedded: false, needsDatabase: false, sequential: false, errorBound: false },
  params: [{ name: 'alpha', kind: 'number', default: 0.1, min: 0.001, max: 1, step: 0.001, integer: false, description: '' }],
};
const LOSSLESS: CodecDescription = {
  name: 'lossless',
  description: '',
  knob: 'segment',
  knobScale: 'log',
  capabilities: { embedded: false, needsDatabase: false, sequential: false, errorBound: false },
  params: [{ name: 'segment', kind: 'number', default: 1024, min: 1, max: 65536, step: 1, integer: true, description: '' }],
};

describe('share URL', () => {
  it('round-trips clip, codec and knob and keeps other parameters', () => {
    const url = shareUrl('http://host/?study=x&knob=9', { clip: 'data:asf-amc/02/02_01.amc', codec: 'wavelet', knob: 0.05 });
    expect(new URL(url).searchParams.get('study')).toBe('x');
    expect(readShareState(new URL(url).search)).toEqual({ clip: 'data:asf-amc/02/02_01.amc', codec: 'wavelet', knob: 0.05 });
  });

  it('leaves out dropped clips, which another browser cannot open', () => {
    const url = shareUrl('http://host/', { clip: 'drop:02_01.amc:123', codec: 'spiht', knob: 40 });
    expect(readShareState(new URL(url).search)).toEqual({ clip: undefined, codec: 'spiht', knob: 40 });
  });

  it('ignores a knob that is not a number', () => {
    expect(readShareState('?knob=abc').knob).toBeUndefined();
  });
});

describe('playback clock', () => {
  let now = 0;
  beforeEach(() => {
    now = 1000;
    vi.spyOn(performance, 'now').mockImplementation(() => now);
  });
  afterEach(() => vi.restoreAllMocks());

  it('shows exactly the frame it was sought to, paused or playing', () => {
    const clock = new PlaybackClock();
    clock.pause();
    for (const frame of [0, 1, 199, 341, 342]) {
      clock.seekFrame(frame, 120);
      expect(clock.frame(120, 343)).toBe(frame);
    }
    clock.play();
    clock.seekFrame(200, 120);
    expect(clock.frame(120, 343)).toBe(200);
    now += 1000 / 120;
    expect(clock.frame(120, 343)).toBe(201);
  });

  it('wraps when looping and holds the last frame otherwise', () => {
    const clock = new PlaybackClock();
    now += 4000; // 480 frames at 120 fps
    expect(clock.frame(120, 343)).toBe(480 - 343);
    clock.loop = false;
    expect(clock.frame(120, 343)).toBe(342);
  });

  it('changes speed without jumping', () => {
    const clock = new PlaybackClock();
    now += 1000;
    const before = clock.frame(120, 10_000);
    clock.speed = 0.25;
    expect(clock.frame(120, 10_000)).toBe(before);
    now += 1000;
    expect(clock.frame(120, 10_000)).toBe(before + 30);
  });
});

describe('R–D sweep', () => {
  it('samples a log knob per decade, ends included', () => {
    const values = sweepKnobValues(WAVELET, 4);
    expect(values).toEqual([0.001, 0.01, 0.1, 1]);
  });

  it('measures each codec at each point, reports progress, records a failing codec and stops on cancel', async () => {
    const calls: string[] = [];
    const client = {
      call: async (body: { kind: string; codec: string; params: Record<string, number> }) => {
        calls.push(`${body.codec}:${body.params[body.codec === 'wavelet' ? 'alpha' : 'segment']}`);
        if (body.codec === 'lossless') throw new Error('needs a database');
        const alpha = body.params.alpha;
        return { cr: 1 / alpha, kbps: alpha * 100, pos_err_mean_cm: 1 - alpha, pos_err_max_cm: 2 - alpha };
      },
    } as unknown as CodecClient;
    const progress: number[] = [];
    const sweeps = await runSweep(client, 'clip', [WAVELET, LOSSLESS], (done, total) => progress.push(done / total), new AbortController().signal);
    expect(sweeps[0].points.map((p) => p.cr)).toEqual(sweepKnobValues(WAVELET).map((a) => 1 / a));
    expect(sweeps[1]).toMatchObject({ codec: 'lossless', points: [], problem: 'needs a database' });
    expect(progress[progress.length - 1]).toBe(1);
    expect(calls.filter((c) => c.startsWith('lossless'))).toHaveLength(1);

    const abort = new AbortController();
    calls.length = 0;
    const partial = await runSweep(client, 'clip', [WAVELET], (done) => done === 3 && abort.abort(), abort.signal);
    expect(partial[0].points).toHaveLength(3);
    expect(calls).toHaveLength(3);
  });
});

describe('latency meter', () => {
  it('summarises the newest samples', () => {
    const meter = new LatencyMeter();
    expect(meter.summary()).toBeUndefined();
    for (const ms of [30, 10, 20, 90]) meter.record(ms);
    expect(meter.summary()).toEqual({ count: 4, lastMs: 90, medianMs: 30, maxMs: 90 });
  });
});

/**
 * The codec worker's handlers on the real WASM build and a real clip (CMU 05_02): a clip's
 * session frees everything derived from it when the clip is replaced or released, answers
 * carry only buffers of their own (so the worker can move them to the page), a slow codec is
 * answered with a window preview whose figures follow, and the crowd and streaming views
 * encode once per setting with the codec the descriptors call embedded or error-bounded.
 */
import { readFileSync } from 'node:fs';
import path from 'node:path';
import { beforeAll, describe, expect, it, vi } from 'vitest';
import * as wasm from '../../wasm/pkg/mocap_codec.js';
import type { ClipSource } from '../../web/src/codec/codec-protocol.ts';
import { codecWith, listCodecs, type CodecModule } from '../../web/src/codec/wasm-codec.ts';
import { boundLevel } from '../../web/src/codec/worker/crowd-scene.ts';
import { ClipSessions } from '../../web/src/codec/worker/clip-session.ts';
import { answerBuffers, handle, type WorkerState } from '../../web/src/codec/worker/handlers.ts';
import { LoadedDatabase } from '../../web/src/codec/worker/loaded-database.ts';
import type { LinkSettings } from '../../web/src/playground/link-simulation.ts';
import { hasMocapData, mocapFile, repoRoot } from '../data-dir.ts';

const module = wasm as unknown as CodecModule;
const LINK: LinkSettings = { kbps: 64, lossPercent: 0, latencyMs: 50, jitterMs: 20, startupMs: 500, seed: 1, mode: 'fit', minCutBytes: 48 };

beforeAll(() => {
  wasm.initSync({ module: readFileSync(path.join(repoRoot, 'wasm', 'pkg', 'mocap_codec_bg.wasm')) });
});

function freshWorker(codecModule: CodecModule = module): WorkerState {
  return { module: codecModule, clips: new ClipSessions(), database: new LoadedDatabase() };
}

/** What the worker's reply does to an answer: its buffers move to the page. */
function moveToPage<T>(answer: T): T {
  return structuredClone(answer, { transfer: answerBuffers(answer) });
}

describe.skipIf(!hasMocapData)("the codec worker's handlers on 05_02", () => {
  let source: ClipSource;
  beforeAll(() => {
    const asfText = readFileSync(mocapFile('asf-amc/05/05.asf'), 'utf8');
    source = { format: 'asf-amc', name: '05_02', asfText, amcText: readFileSync(mocapFile('asf-amc/05/05_02.amc'), 'utf8'), fps: 120 };
  });

  it('frees the clip and its decode when the clip is replaced or released', () => {
    const worker = freshWorker();
    handle({ kind: 'loadClip', clipKey: 'a', source }, worker);
    handle({ kind: 'decode', clipKey: 'a', codec: 'wavelet', params: {} }, worker);
    expect(handle({ kind: 'exportDecodedBvh', clipKey: 'a' }, worker)).toMatch(/^HIERARCHY/);
    const frees = vi.spyOn(wasm.Clip.prototype, 'free');
    try {
      handle({ kind: 'loadClip', clipKey: 'a', source }, worker);
      expect(frees).toHaveBeenCalledTimes(2);
      expect(() => handle({ kind: 'exportDecodedBvh', clipKey: 'a' }, worker)).toThrow('nothing decoded yet');
      frees.mockClear();
      handle({ kind: 'releaseClip', clipKey: 'a' }, worker);
      expect(frees).toHaveBeenCalledTimes(1);
      expect(() => handle({ kind: 'decode', clipKey: 'a', codec: 'wavelet', params: {} }, worker)).toThrow('clip a is not loaded');
      handle({ kind: 'releaseClip', clipKey: 'a' }, worker);
      expect(frees).toHaveBeenCalledTimes(1);
    } finally {
      frees.mockRestore();
    }
  });

  it('answers with buffers of their own: moving them to the page leaves the session intact', () => {
    const worker = freshWorker();
    const loaded = handle({ kind: 'loadClip', clipKey: 'a', source, rig: true }, worker);
    const drawn = moveToPage(loaded);
    expect(loaded.positionsCm.length).toBe(0); // moved, not copied
    expect(drawn.positionsCm.length).toBe(drawn.frameCount * drawn.jointCount * 3);
    expect(drawn.jointParents.length).toBe(drawn.jointCount);

    const params = { cr: 40 };
    const picture = moveToPage(handle({ kind: 'decode', clipKey: 'a', codec: 'spiht', params, embeddedCut: true }, worker));
    expect(picture.cut).toBe(true);
    // The figures come from the session's copy of the moved stream, the next cut from its kept encode.
    const figures = handle({ kind: 'measure', clipKey: 'a', codec: 'spiht', params, ofPicture: true }, worker);
    expect(figures.codec).toBe('spiht');
    expect(figures.payload_bytes).toBeGreaterThan(0);
    expect(figures.payload_bytes).toBeLessThan(picture.stream.length);
    const next = handle({ kind: 'decode', clipKey: 'a', codec: 'spiht', params: { cr: 80 }, embeddedCut: true }, worker);
    expect(next.cut).toBe(true);
    expect(next.stream.length).toBeLessThan(picture.stream.length);

    const crowd = moveToPage(handle({ kind: 'crowd', clipKey: 'a', distances: [1, 8], share: { by: 'rate', totalKbps: 32 } }, worker));
    expect(crowd.characters).toHaveLength(2);
    expect(handle({ kind: 'crowd', clipKey: 'a', distances: [1, 8], share: { by: 'rate', totalKbps: 32 } }, worker).characters[0].streamBytes).toBe(
      crowd.characters[0].streamBytes,
    );
    handle({ kind: 'releaseClip', clipKey: 'a' }, worker);
  });

  it('answers a slow codec with a window preview: its frames only, its figures asked after, dropped by the next whole-clip decode', () => {
    const worker = freshWorker();
    const clip = handle({ kind: 'loadClip', clipKey: 'a', source }, worker);
    // As if a whole-clip picture had taken a second: every knob move is previewed.
    worker.clips.get('a').notePicture('wavelet', clip.frameCount, 1000);
    const picture = moveToPage(handle({ kind: 'decode', clipKey: 'a', codec: 'wavelet', params: { alpha: 0.3 }, rig: true, previewFrame: 100 }, worker));
    expect(picture.window).toBeDefined();
    const { firstFrame, frameCount } = picture.window!;
    expect(firstFrame).toBeLessThanOrEqual(100);
    expect(firstFrame + frameCount).toBeGreaterThan(100);
    expect(picture.decoded.frameCount).toBe(frameCount);
    expect(picture.decoded.rig?.localRotations.length).toBe(frameCount * clip.jointCount * 4);
    // Measured from the session's own copies: the answer's stream was moved to the page.
    const figures = handle({ kind: 'windowFigures', clipKey: 'a' }, worker);
    expect(figures).toMatchObject({ firstFrame, frameCount });
    expect(figures.cr).toBeGreaterThan(1);
    expect(picture.stream.length).toBeGreaterThan(0);
    // The direct encode after the knob rests is a whole-clip decode: no window preview since.
    handle({ kind: 'evaluate', clipKey: 'a', codec: 'wavelet', params: { alpha: 0.3 } }, worker);
    expect(() => handle({ kind: 'windowFigures', clipKey: 'a' }, worker)).toThrow('no window preview');
    handle({ kind: 'releaseClip', clipKey: 'a' }, worker);
  });

  it('encodes the crowd and streaming sources once per setting, with the codec listed as embedded', () => {
    const encodeClip = vi.fn(module.encodeClip);
    const worker = freshWorker({ ...module, encodeClip });
    handle({ kind: 'loadClip', clipKey: 'a', source }, worker);
    for (let i = 0; i < 2; i++) {
      handle({ kind: 'crowd', clipKey: 'a', distances: [1, 4, 16], share: { by: 'rate', totalKbps: 32 } }, worker);
      handle({ kind: 'stream', clipKey: 'a', source: { by: 'rate', kbps: 16 }, window: 64, link: LINK }, worker);
    }
    const embedded = listCodecs(module).find((c) => c.capabilities.embedded)?.name;
    expect(encodeClip.mock.calls.map(([, codec, params]) => [codec, params])).toEqual([
      [embedded, '{"kbps":32}'],
      [embedded, '{"kbps":16,"window":64}'],
    ]);
    handle({ kind: 'crowd', clipKey: 'a', distances: [1], share: { by: 'rate', totalKbps: 24 } }, worker);
    expect(encodeClip).toHaveBeenCalledTimes(3);
    handle({ kind: 'releaseClip', clipKey: 'a' }, worker);

    // Without an embedded codec the views say so rather than guess a codec's name.
    const unembedded = listCodecs(module).map((c) => ({ ...c, capabilities: { ...c.capabilities, embedded: false } }));
    const plain = freshWorker({ ...module, codecList: () => JSON.stringify(unembedded) });
    handle({ kind: 'loadClip', clipKey: 'a', source }, plain);
    expect(() => handle({ kind: 'crowd', clipKey: 'a', distances: [1], share: { by: 'rate', totalKbps: 32 } }, plain)).toThrow('no registered codec is embedded');
    handle({ kind: 'releaseClip', clipKey: 'a' }, plain);
  });

  it('holds each crowd character within a bound in proportion to its distance, one encode per bound level', () => {
    const encodeClip = vi.fn(module.encodeClip);
    const worker = freshWorker({ ...module, encodeClip });
    handle({ kind: 'loadClip', clipKey: 'a', source }, worker);
    const share = { by: 'error', nearestCm: 0.5 } as const;
    const crowd = handle({ kind: 'crowd', clipKey: 'a', distances: [2, 4, 8, 6], share }, worker);
    const bounded = codecWith(module, 'errorBound');
    expect(crowd.codec).toBe(bounded.name);
    // 6 / 2 = 3 rounds down to the quarter octave 2^1.5: never looser than asked.
    expect(crowd.characters.map((c) => c.boundCm)).toEqual([0.5, 1, 2, 0.5 * 2 ** 1.5]);
    for (const c of crowd.characters) expect(c.errMaxCm).toBeLessThanOrEqual(c.boundCm!);
    const [near, mid, far] = crowd.characters;
    expect(near.kbps).toBeGreaterThan(mid.kbps);
    expect(mid.kbps).toBeGreaterThan(far.kbps);
    expect(far.errMeanCm).toBeGreaterThan(near.errMeanCm);
    expect(encodeClip.mock.calls.map(([, codec, params]) => [codec, JSON.parse(params)])).toEqual(
      [0.5, 1, 2, 0.5 * 2 ** 1.5].map((bound) => [bounded.name, { [bounded.knob]: bound }]),
    );
    // The camera stepping back (distances × 1.1, ratios kept) revisits every level: no encode.
    handle({ kind: 'crowd', clipKey: 'a', distances: [2.2, 4.4, 8.8, 6.6], share }, worker);
    expect(encodeClip).toHaveBeenCalledTimes(4);
    // Another level is one encode more.
    handle({ kind: 'crowd', clipKey: 'a', distances: [2, 4, 8, 5], share }, worker);
    expect(encodeClip).toHaveBeenCalledTimes(5);
    handle({ kind: 'releaseClip', clipKey: 'a' }, worker);

    // Levels stay inside the knob's range, and a nearest bound below it is refused.
    const knob = bounded.params.find((p) => p.name === bounded.knob)!;
    if (knob.kind !== 'number') throw new Error('the bound is a number');
    expect(boundLevel(bounded, 1, 1e6)).toBe(knob.max);
    expect(() => boundLevel(bounded, knob.min / 2, 1)).toThrow(`must be at least ${knob.min}`);
  });

  it('streams the error-bounded codec whole: its packets are never cut', () => {
    const worker = freshWorker();
    handle({ kind: 'loadClip', clipKey: 'a', source }, worker);
    const slow = { ...LINK, kbps: 2 };
    const answer = handle({ kind: 'stream', clipKey: 'a', source: { by: 'error', boundCm: 1 }, window: 120, link: slow }, worker);
    expect(answer.codec).toBe(codecWith(module, 'errorBound').name);
    expect(answer.segments.some((s) => s.status === 'late')).toBe(true);
    for (const s of answer.segments) expect(s.sentBytes === 0 || s.sentBytes === s.fullBytes).toBe(true);
    expect(answer.segments.every((s) => s.frameCount === 120 || s === answer.segments.at(-1))).toBe(true);
    const generous = handle({ kind: 'stream', clipKey: 'a', source: { by: 'error', boundCm: 1 }, window: 120, link: LINK }, worker);
    expect(generous.segments.every((s) => s.status === 'delivered')).toBe(true);
    expect(generous.errMaxCm).toBeLessThanOrEqual(1);
    handle({ kind: 'releaseClip', clipKey: 'a' }, worker);
  });
});

/**
 * The window preview of slow encodes (web/src/codec/window-preview.ts) on the real WASM build
 * and a real clip: `Clip.slice` / `Clip.spliceFrames` and their typed errors, a `primitives`
 * window spliced into the previous whole-clip decode (outside the window the previous decode,
 * inside a direct encode + decode of the window alone), and the measured-speed rule.
 */
import { execFileSync } from 'node:child_process';
import { existsSync, mkdtempSync, readFileSync, rmSync } from 'node:fs';
import { tmpdir } from 'node:os';
import path from 'node:path';
import { afterAll, beforeAll, describe, expect, it } from 'vitest';
import * as wasm from '../../wasm/pkg/mocap_codec.js';
import type { CodecModule } from '../../web/src/codec/wasm-codec.ts';
import {
  MAX_WINDOW_SECONDS,
  SLOW_ENCODE_MS,
  WINDOW_ENCODE_BUDGET_MS,
  WindowPreviews,
  decodeWindow,
  windowAround,
} from '../../web/src/codec/window-preview.ts';
import { hasMocapData, mocapFile, repoRoot } from '../data-dir.ts';

const CLI = path.join(repoRoot, 'wasm', 'target', 'release', 'mocap-codec');
const METADATA = path.join(repoRoot, 'public', 'cmu-clip-metadata.json');
const module = wasm as unknown as CodecModule;

beforeAll(() => {
  wasm.initSync({ module: readFileSync(path.join(repoRoot, 'wasm', 'pkg', 'mocap_codec_bg.wasm')) });
});

describe('the window rule', () => {
  it('previews only codecs measured slower than the budget, in a window sized by their speed', () => {
    const previews = new WindowPreviews();
    expect(previews.window('clip', 'primitives', 5000, 120, 2000)).toBeUndefined(); // not measured yet
    previews.noteEncode('clip', 'wavelet', 5000, 66);
    expect(previews.window('clip', 'wavelet', 5000, 120, 2000)).toBeUndefined();
    previews.noteEncode('clip', 'primitives', 5000, 4500);
    const slow = previews.window('clip', 'primitives', 5000, 120, 2000);
    expect(slow?.frameCount).toBe(Math.round(WINDOW_ENCODE_BUDGET_MS / 0.9));
    expect(slow!.firstFrame).toBeLessThanOrEqual(2000);
    expect(slow!.firstFrame + slow!.frameCount).toBeGreaterThan(2000);
    // Faster per frame (a larger Et): a longer window, up to MAX_WINDOW_SECONDS.
    previews.noteEncode('clip', 'primitives', 300, 18); // 0.06 ms per frame: 300 ms for the clip
    expect(0.06 * 5000).toBeGreaterThan(SLOW_ENCODE_MS);
    expect(previews.window('clip', 'primitives', 5000, 120, 2000)?.frameCount).toBe(MAX_WINDOW_SECONDS * 120);
    previews.release('clip');
    expect(previews.window('clip', 'primitives', 5000, 120, 2000)).toBeUndefined();
  });

  it('keeps the window inside the clip', () => {
    expect(windowAround(0, 300, 5000)).toEqual({ firstFrame: 0, frameCount: 300 });
    expect(windowAround(4990, 300, 5000)).toEqual({ firstFrame: 4700, frameCount: 300 });
    expect(windowAround(1000, 300, 5000)).toEqual({ firstFrame: 970, frameCount: 300 });
    expect(windowAround(10, 300, 120)).toEqual({ firstFrame: 0, frameCount: 120 });
  });
});

describe.skipIf(!hasMocapData)('slice, splice and a primitives window on 02_01', () => {
  let scratch: string;
  let clip: wasm.Clip;
  beforeAll(() => {
    expect(existsSync(CLI), `${CLI} (built by \`cargo build --release\`)`).toBe(true);
    scratch = mkdtempSync(path.join(tmpdir(), 'window-preview-'));
    const db = path.join(scratch, 'train.db');
    execFileSync(CLI, ['db', 'build', '--train', mocapFile('asf-amc/02/02_02.amc'), mocapFile('asf-amc/61/61_04.amc'), '--clip-metadata', METADATA, '-o', db], { stdio: 'pipe' });
    wasm.loadPrimitiveDatabase(new Uint8Array(readFileSync(db)));
    const asf = readFileSync(mocapFile('asf-amc/02/02.asf'), 'utf8');
    clip = wasm.Clip.fromAsfAmc('02_01', asf, readFileSync(mocapFile('asf-amc/02/02_01.amc'), 'utf8'), 120);
  });
  afterAll(() => {
    clip.free();
    rmSync(scratch, { recursive: true, force: true });
  });

  it('slices frames and splices them back, refusing windows that do not fit', () => {
    const perFrame = clip.jointCount * 3;
    const part = clip.slice(100, 50);
    try {
      expect(part.frameCount).toBe(50);
      expect(part.frameRate).toBe(clip.frameRate);
      expect(part.positionsCm()).toEqual(clip.positionsCm().slice(100 * perFrame, 150 * perFrame));
      const same = clip.spliceFrames(part, 100);
      expect(same.positionsCm()).toEqual(clip.positionsCm());
      same.free();
      // Frames 0–49 put at 200: 200–249 are frames 100–149, the rest unchanged.
      const moved = clip.spliceFrames(part, 200);
      const [a, b] = [clip.positionsCm(), moved.positionsCm()];
      expect(b.slice(200 * perFrame, 250 * perFrame)).toEqual(a.slice(100 * perFrame, 150 * perFrame));
      expect(b.slice(0, 200 * perFrame)).toEqual(a.slice(0, 200 * perFrame));
      expect(b.slice(250 * perFrame)).toEqual(a.slice(250 * perFrame));
      moved.free();
      expect(() => clip.spliceFrames(part, clip.frameCount - 49)).toThrow(/window of 50 frames from frame 294 does not fit a clip of 343 frames/);
    } finally {
      part.free();
    }
    expect(() => clip.slice(340, 10)).toThrow(/does not fit a clip of 343 frames/);
    expect(() => clip.slice(0, 0)).toThrow(/window of 0 frames/);
    expect(() => clip.slice(-1, 10)).toThrow(/does not fit/);
  });

  it('shows a primitives window inside the previous decode: outside it that decode, inside a direct encode of the window', () => {
    const perFrame = clip.jointCount * 3;
    const previous = wasm.decodeStream(wasm.encodeClip(clip, 'primitives', JSON.stringify({ et: 0.01 })));
    const window = { firstFrame: 150, frameCount: 100 };
    const params = { et: 0.2 };
    const preview = decodeWindow(module, clip, previous, 'primitives', params, window);
    const part = clip.slice(window.firstFrame, window.frameCount);
    const direct = wasm.decodeStream(wasm.encodeClip(part, 'primitives', JSON.stringify(params)));
    try {
      expect(preview.spliced.frameCount).toBe(clip.frameCount);
      const [shown, before, inside] = [preview.spliced.positionsCm(), previous.positionsCm(), direct.positionsCm()];
      const [from, to] = [window.firstFrame * perFrame, (window.firstFrame + window.frameCount) * perFrame];
      expect(shown.slice(0, from)).toEqual(before.slice(0, from));
      expect(shown.slice(to)).toEqual(before.slice(to));
      expect(shown.slice(from, to)).toEqual(inside);
      expect(inside).not.toEqual(before.slice(from, to)); // the new Et shows where the window is
      // The window's own figures, from its own stream.
      const report = JSON.parse(part.errorAgainst(direct)) as { pos_err_mean_cm: number };
      expect(preview.figures).toMatchObject(window);
      expect(preview.figures.errMeanCm).toBeCloseTo(report.pos_err_mean_cm, 9);
      expect(preview.stream).toEqual(wasm.encodeClip(part, 'primitives', JSON.stringify(params)));
      expect(preview.figures.cr).toBeGreaterThan(1);
    } finally {
      for (const c of [previous, preview.spliced, part, direct]) c.free();
    }
  });
});

/**
 * The window preview (web/src/codec/window-preview.ts) on the real WASM build and a real clip:
 * `Clip.slice` / `Clip.spliceFrames` and their typed errors, a `primitives` window encoded and
 * decoded alone, a `spiht` cut decoded only where the window is (exactly the cut's frames
 * there), and the measured-speed rule. The page's splice of a window is
 * tests/unit/playground-window-picture.test.ts.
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
  MIN_WINDOW_SECONDS,
  PICTURE_BUDGET_MS,
  WindowPreviews,
  decodeStreamWindow,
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
  it('previews only codecs whose measured whole-clip picture is over the budget, in a window sized by their speed', () => {
    const previews = new WindowPreviews();
    expect(previews.window('clip', 'primitives', 5000, 120, 2000)).toBeUndefined(); // not measured yet
    previews.notePicture('clip', 'wavelet', 500, PICTURE_BUDGET_MS * 0.9); // a short clip pictured whole in time
    expect(previews.window('clip', 'wavelet', 500, 120, 200)).toBeUndefined();
    previews.notePicture('clip', 'wavelet', 500, PICTURE_BUDGET_MS * 1.5); // over, but a window would be 2/3 of the clip
    expect(previews.window('clip', 'wavelet', 500, 120, 200)).toBeUndefined();
    previews.notePicture('clip', 'wavelet', 5000, 250); // 0.05 ms per frame: the window budget buys 400 frames, capped
    expect(previews.window('clip', 'wavelet', 5000, 120, 2000)?.frameCount).toBe(MAX_WINDOW_SECONDS * 120);
    previews.notePicture('clip', 'spiht', 5000, 100); // 0.02 ms per frame
    const spiht = previews.window('clip', 'spiht', 5000, 120, 2000);
    expect(spiht?.frameCount).toBe(MAX_WINDOW_SECONDS * 120);
    expect(spiht!.firstFrame).toBeLessThanOrEqual(2000);
    expect(spiht!.firstFrame + spiht!.frameCount).toBeGreaterThan(2000);
    // A window's own measurement sizes the next: 0.1 ms per frame buys budget / 0.1 frames.
    previews.notePicture('clip', 'spiht', 300, 30);
    expect(previews.window('clip', 'spiht', 5000, 120, 2000)?.frameCount).toBe(Math.round(PICTURE_BUDGET_MS / 0.1));
    // Slower than the budget allows even a short window: the shortest one.
    previews.notePicture('clip', 'primitives', 5000, 4500);
    expect(previews.window('clip', 'primitives', 5000, 120, 2000)?.frameCount).toBe(MIN_WINDOW_SECONDS * 120);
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

  it('encodes a primitives window alone: its decode and figures are those of a direct encode of the window', () => {
    const window = { firstFrame: 150, frameCount: 100 };
    const params = { et: 0.2 };
    const preview = decodeWindow(module, clip, 'primitives', params, window);
    const part = clip.slice(window.firstFrame, window.frameCount);
    const direct = wasm.decodeStream(wasm.encodeClip(part, 'primitives', JSON.stringify(params)));
    try {
      expect(preview.decoded.frameCount).toBe(window.frameCount);
      expect(preview.decoded.positionsCm()).toEqual(direct.positionsCm());
      const report = JSON.parse(part.errorAgainst(direct)) as { pos_err_mean_cm: number };
      expect(preview.figures()).toMatchObject(window);
      expect(preview.figures().errMeanCm).toBeCloseTo(report.pos_err_mean_cm, 9);
      expect(preview.stream).toEqual(wasm.encodeClip(part, 'primitives', JSON.stringify(params)));
      expect(preview.figures().cr).toBeGreaterThan(1);
    } finally {
      preview.free();
      for (const c of [part, direct]) c.free();
    }
  });

  it('decodes a spiht cut only where the window is: whole segments, exactly the frames of the cut there', () => {
    const perFrame = clip.jointCount * 3;
    const cut = wasm.truncateStreamToParams(wasm.encodeClip(clip, 'spiht', JSON.stringify({ cr: 4 })), JSON.stringify({ cr: 40 }));
    const whole = wasm.decodeStream(cut);
    const preview = decodeStreamWindow(module, clip, cut, { firstFrame: 140, frameCount: 20 });
    try {
      // 128-frame segments: frames 140–159 lie in the second, 128–255.
      expect(preview.figures()).toMatchObject({ firstFrame: 128, frameCount: 128, encodeMs: 0 });
      expect(preview.decoded.positionsCm()).toEqual(whole.positionsCm().slice(128 * perFrame, 256 * perFrame));
      expect(preview.stream).toBe(cut);
      const part = clip.slice(128, 128);
      const errors = JSON.parse(part.errorAgainst(preview.decoded)) as { pos_err_mean_cm: number; pos_err_max_cm: number };
      part.free();
      expect(preview.figures().errMeanCm).toBe(errors.pos_err_mean_cm);
      expect(preview.figures().errMaxCm).toBe(errors.pos_err_max_cm);
      expect(preview.figures().cr).toBeGreaterThan(20);
      expect(preview.figures().cr).toBeLessThan(80);
    } finally {
      whole.free();
      preview.free();
    }
  });
});

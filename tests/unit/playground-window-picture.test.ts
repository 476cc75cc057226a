/**
 * The page's splice of a window preview (web/src/playground/window-picture.ts, `copyFrames`)
 * against the worker's: the base with a window's bone data written in equals the bone data of
 * the clip spliced by the crate (`Clip.spliceFrames`), a later window shows the base plus that
 * window only, and neither base is changed (each is the base of later windows).
 */
import { readFileSync } from 'node:fs';
import path from 'node:path';
import { afterAll, beforeAll, describe, expect, it } from 'vitest';
import * as wasm from '../../wasm/pkg/mocap_codec.js';
import type { CodecModule } from '../../web/src/codec/wasm-codec.ts';
import { skeletonMotion } from '../../web/src/codec/worker/clip-conversion.ts';
import { asRigged, type PlaygroundMotion } from '../../web/src/playground/panel.ts';
import { WindowPicture } from '../../web/src/playground/window-picture.ts';
import { copyFrames } from '../../web/src/viewer/motion-animation.ts';
import { hasMocapData, mocapFile, repoRoot } from '../data-dir.ts';

const module = wasm as unknown as CodecModule;

beforeAll(() => {
  wasm.initSync({ module: readFileSync(path.join(repoRoot, 'wasm', 'pkg', 'mocap_codec_bg.wasm')) });
});

const motionOf = (clip: wasm.Clip): PlaygroundMotion => asRigged(skeletonMotion(clip, true));

/** The arrays a picture is drawn from, as plain copies. */
function boneData(motion: PlaygroundMotion) {
  return { positionsCm: [...motion.positionsCm], localRotations: [...motion.rig.localRotations], localPositionsCm: [...motion.rig.localPositionsCm] };
}

describe.skipIf(!hasMocapData)('a window preview spliced on the page (02_01)', () => {
  let clip: wasm.Clip;
  let decoded: wasm.Clip;
  beforeAll(() => {
    clip = wasm.Clip.fromAsfAmc('02_01', readFileSync(mocapFile('asf-amc/02/02.asf'), 'utf8'), readFileSync(mocapFile('asf-amc/02/02_01.amc'), 'utf8'), 120);
    decoded = module.decodeStream(module.encodeClip(clip, 'wavelet', JSON.stringify({ alpha: 0.5 })));
  });
  afterAll(() => {
    clip.free();
    decoded.free();
  });

  /** The bone data of `base` with `decoded`'s frames from `first` (`count` of them), spliced by the crate. */
  function crateSplice(base: wasm.Clip, first: number, count: number) {
    const part = decoded.slice(first, count);
    const spliced = base.spliceFrames(part, first);
    try {
      return { window: motionOf(part), expected: boneData(motionOf(spliced)) };
    } finally {
      part.free();
      spliced.free();
    }
  }

  it('equals the crate splice, for one window and then another, and leaves the base as it was', () => {
    const base = motionOf(clip);
    const before = boneData(base);
    const picture = new WindowPicture();
    const first = crateSplice(clip, 100, 50);
    expect(boneData(picture.show(base, first.window, 100))).toEqual(first.expected);
    // The next window: the base plus this window only (frames 100–149 are the base's again).
    const second = crateSplice(clip, 200, 80);
    const shown = picture.show(base, second.window, 200);
    expect(boneData(shown)).toEqual(second.expected);
    expect(boneData(base)).toEqual(before);
    expect(shown.frameCount).toBe(base.frameCount);
    expect(shown.info).toBe(base.info);
  });

  it('starts again from a new base (a newer whole-clip picture), leaving it as it was', () => {
    const picture = new WindowPicture();
    picture.show(motionOf(clip), crateSplice(clip, 100, 50).window, 100);
    const newer = motionOf(decoded);
    const before = boneData(newer);
    const { window, expected } = crateSplice(decoded, 250, 40);
    expect(boneData(picture.show(newer, window, 250))).toEqual(expected);
    expect(boneData(newer)).toEqual(before);
  });

  it('refuses a window that does not fit', () => {
    const base = motionOf(clip);
    const { window } = crateSplice(clip, 100, 50);
    expect(() => copyFrames(window, 0, base, base.frameCount - 49, 50)).toThrow(/cannot copy 50 frames .* to frame 294 of 343 frames/);
    expect(() => copyFrames(window, 10, base, 0, 50)).toThrow(/from frame 10 of 50/);
  });
});

/**
 * The motion a window preview shows: a whole-clip picture (the base) with the newest window's
 * frames written into one working copy of it. The worker sends only the window
 * (window-preview.ts); allocating and filling a whole new motion per picture cost 7–30 ms on the
 * page for 5 000 frames, so the copy is made once per base (into the same buffers when the clip
 * keeps its length) and each later window restores the previous window's frames from the base
 * and writes its own: the picture is the base plus the newest window only, never older windows.
 */
import { copyFrames } from '../viewer/motion-animation.ts';
import type { PlaygroundMotion } from './panel.ts';

export class WindowPicture {
  private base: PlaygroundMotion | undefined;
  private working: PlaygroundMotion | undefined;
  /** The frames of `working` that differ from `base`. */
  private written: { first: number; count: number } | undefined;

  /** `base` with `window`'s frames from `firstFrame`: the working copy, changed in place. */
  show(base: PlaygroundMotion, window: PlaygroundMotion, firstFrame: number): PlaygroundMotion {
    if (this.working === undefined || this.base !== base) {
      this.working = copyOf(base, this.working);
      this.base = base;
    } else if (this.written !== undefined) {
      copyFrames(base, this.written.first, this.working, this.written.first, this.written.count);
    }
    copyFrames(window, 0, this.working, firstFrame, window.frameCount);
    this.written = { first: firstFrame, count: window.frameCount };
    return this.working;
  }
}

/** A copy of `motion` with arrays of its own, reusing `spare`'s when they are the same size. */
function copyOf(motion: PlaygroundMotion, spare: PlaygroundMotion | undefined): PlaygroundMotion {
  const into = (data: Float32Array, buffer: Float32Array | undefined) => {
    if (buffer?.length !== data.length) return data.slice();
    buffer.set(data);
    return buffer;
  };
  return {
    ...motion,
    positionsCm: into(motion.positionsCm, spare?.positionsCm),
    rig: {
      ...motion.rig,
      localRotations: into(motion.rig.localRotations, spare?.rig.localRotations),
      localPositionsCm: into(motion.rig.localPositionsCm, spare?.rig.localPositionsCm),
    },
  };
}

/** Clips into the WASM module (from the page's sources) and out of it (as motion to draw). */
import { clipInfo, type CodecModule, type WasmClip } from '../wasm-codec.ts';
import type { ClipSource, SkeletonMotion } from '../codec-protocol.ts';

/** A new WASM clip from `source`; the caller frees it. */
export function parseClip(module: CodecModule, source: ClipSource): WasmClip {
  switch (source.format) {
    case 'bvh':
      return module.Clip.fromBvh(source.name, source.bvhText, source.unitCm, source.fps);
    case 'asf-amc':
      return module.Clip.fromAsfAmc(source.name, source.asfText, source.amcText, source.fps);
    case 'stream':
      return module.decodeStream(source.bytes, source.name);
  }
}

/** The clip as the page draws it; with `withRig`, also the bone data a three.js skeleton needs. */
export function skeletonMotion(clip: WasmClip, withRig: boolean): SkeletonMotion {
  // One forward-kinematics pass gives both the world positions and the bones' rotations.
  const bones = withRig ? clip.boneData() : undefined;
  const rig = bones
    ? {
        restOffsetsCm: clip.restOffsetsCm(),
        localPositionsCm: clip.localPositionsCm(),
        localRotations: bones.takeLocalRotations(),
        translatingJoints: clip.translatingJoints(),
      }
    : undefined;
  const positionsCm = bones?.takePositionsCm() ?? clip.positionsCm();
  bones?.free();
  return {
    rig,
    info: clipInfo(clip),
    jointNames: clip.jointNames(),
    jointParents: clip.jointParents(),
    frameCount: clip.frameCount,
    jointCount: clip.jointCount,
    frameRate: clip.frameRate,
    positionsCm,
  };
}

/**
 * A decoded or original motion as a three.js `AnimationClip`: one quaternion track per joint
 * (local rotations) and a position track for joints that translate (roots). Keys are frames;
 * tracks are discrete for playback so a frame shows exactly its samples, never a blend.
 */
import * as THREE from 'three';
import type { MotionRig } from '../codec/codec-protocol.ts';

export interface RiggedMotion {
  jointNames: string[];
  jointParents: Int32Array;
  jointCount: number;
  frameCount: number;
  frameRate: number;
  /** World joint positions, cm, frames × joints × 3 (what forward kinematics gives). */
  positionsCm: Float32Array;
  rig: MotionRig;
}

/** Bone names three.js can bind to (`PropertyBinding` reserves `.`, `:` and `/`), unique. */
export function boneNames(jointNames: readonly string[]): string[] {
  const seen = new Set<string>();
  return jointNames.map((name, j) => {
    let safe = THREE.PropertyBinding.sanitizeNodeName(name) || `joint${j}`;
    if (seen.has(safe)) safe = `${safe}_${j}`;
    seen.add(safe);
    return safe;
  });
}

export function motionAnimationClip(
  motion: RiggedMotion,
  names: readonly string[],
  fps: number,
  interpolation: THREE.InterpolationModes = THREE.InterpolateDiscrete,
): THREE.AnimationClip {
  const { frameCount: frames, jointCount: joints, rig } = motion;
  const times = new Float32Array(frames);
  for (let f = 0; f < frames; f++) times[f] = f / fps;
  // The rig is joint-major: each track's values are a view into it, not a copy.
  const track = (data: Float32Array, joint: number, width: number) => data.subarray(joint * frames * width, (joint + 1) * frames * width);
  const tracks: THREE.KeyframeTrack[] = [];
  for (let j = 0; j < joints; j++) {
    tracks.push(new THREE.QuaternionKeyframeTrack(`${names[j]}.quaternion`, times, track(rig.localRotations, j, 4), interpolation));
  }
  for (const j of rig.translatingJoints) {
    tracks.push(new THREE.VectorKeyframeTrack(`${names[j]}.position`, times, track(rig.localPositionsCm, j, 3), interpolation));
  }
  // Duration covers the last frame's whole period, so seeking into it does not wrap to frame 0.
  return new THREE.AnimationClip('motion', frames / fps, tracks);
}

/** Mixer time that shows `frame` exactly: the middle of its period. */
export function frameTime(frame: number, fps: number): number {
  return (frame + 0.5) / fps;
}

/**
 * Copies `count` frames of `source` from `sourceFirst` into `target` at `targetFirst` (same
 * skeleton, any lengths), in place: how a window preview's frames reach the motion on screen
 * without rebuilding the whole clip's bone data. Frames are independent in these arrays (forward
 * kinematics is per frame), so the result equals the bone data of the clip spliced in the worker
 * (`Clip.spliceFrames`).
 */
export function copyFrames(source: RiggedMotion, sourceFirst: number, target: RiggedMotion, targetFirst: number, count: number): void {
  const joints = target.jointCount;
  const fits = (motion: RiggedMotion, first: number) => first >= 0 && count >= 0 && first + count <= motion.frameCount;
  if (source.jointCount !== joints || !fits(source, sourceFirst) || !fits(target, targetFirst)) {
    throw new Error(
      `cannot copy ${count} frames of ${source.jointCount} joints from frame ${sourceFirst} of ${source.frameCount} ` +
        `to frame ${targetFirst} of ${target.frameCount} frames of ${joints} joints`,
    );
  }
  const size = joints * 3;
  target.positionsCm.set(source.positionsCm.subarray(sourceFirst * size, (sourceFirst + count) * size), targetFirst * size);
  // Joint-major: each joint's frames are one run inside that joint's run of the whole motion.
  const jointMajor = (from: Float32Array, into: Float32Array, width: number) => {
    for (let j = 0; j < joints; j++) {
      const start = (j * source.frameCount + sourceFirst) * width;
      into.set(from.subarray(start, start + count * width), (j * target.frameCount + targetFirst) * width);
    }
  };
  jointMajor(source.rig.localRotations, target.rig.localRotations, 4);
  jointMajor(source.rig.localPositionsCm, target.rig.localPositionsCm, 3);
}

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

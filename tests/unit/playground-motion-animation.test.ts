/**
 * The three.js bone path against forward kinematics: bones built from the WASM clip's rest
 * offsets, driven by an AnimationMixer playing `motionAnimationClip`, must put every joint
 * where `Clip.positionsCm()` says, at the exact frame asked for (ASF/AMC and BVH clips).
 */
import { readFileSync } from 'node:fs';
import path from 'node:path';
import * as THREE from 'three';
import { beforeAll, describe, expect, it } from 'vitest';
import { Clip, initSync } from '../../wasm/pkg/mocap_codec.js';
import { boneNames, frameTime, motionAnimationClip, type RiggedMotion } from '../../web/src/viewer/motion-animation.ts';
import { hasMocapData, mocapFile, repoRoot } from '../data-dir.ts';

beforeAll(() => {
  initSync({ module: readFileSync(path.join(repoRoot, 'wasm', 'pkg', 'mocap_codec_bg.wasm')) });
});

function rigged(clip: Clip): RiggedMotion {
  return {
    jointNames: clip.jointNames(),
    jointParents: clip.jointParents(),
    jointCount: clip.jointCount,
    frameCount: clip.frameCount,
    frameRate: clip.frameRate,
    positionsCm: clip.positionsCm(),
    rig: {
      restOffsetsCm: clip.restOffsetsCm(),
      localPositionsCm: clip.localPositionsCm(),
      localRotations: clip.localRotations(),
      translatingJoints: clip.translatingJoints(),
    },
  };
}

/** Largest distance (cm) between bone world positions and FK positions at each frame tried. */
function worstBoneError(motion: RiggedMotion, frames: number[]): number {
  const names = boneNames(motion.jointNames);
  const root = new THREE.Group();
  const bones = names.map((name, j) => {
    const bone = new THREE.Bone();
    bone.name = name;
    bone.position.fromArray(motion.rig.restOffsetsCm, j * 3);
    return bone;
  });
  bones.forEach((bone, j) => (motion.jointParents[j] >= 0 ? bones[motion.jointParents[j]] : root).add(bone));
  const mixer = new THREE.AnimationMixer(root);
  mixer.clipAction(motionAnimationClip(motion, names, motion.frameRate)).play();
  let worst = 0;
  const point = new THREE.Vector3();
  for (const frame of frames) {
    mixer.setTime(frameTime(frame, motion.frameRate));
    root.updateMatrixWorld(true);
    bones.forEach((bone, j) => {
      bone.getWorldPosition(point);
      const at = (frame * motion.jointCount + j) * 3;
      worst = Math.max(worst, point.distanceTo(new THREE.Vector3().fromArray(motion.positionsCm, at)));
    });
  }
  return worst;
}

describe.skipIf(!hasMocapData)('bones driven by the animation clip', () => {
  it('reproduce forward kinematics of an ASF/AMC walk at first, middle and last frame', () => {
    const clip = Clip.fromAsfAmc('02_01', readFileSync(mocapFile('asf-amc/02/02.asf'), 'utf8'), readFileSync(mocapFile('asf-amc/02/02_01.amc'), 'utf8'), 120);
    const motion = rigged(clip);
    expect(worstBoneError(motion, [0, 171, motion.frameCount - 1])).toBeLessThan(0.01);
    clip.free();
  });

  it('reproduce forward kinematics of a BVH clip, and show neighbouring frames distinctly', () => {
    const clip = Clip.fromBvh('131_01', readFileSync(mocapFile('bvh/131_01.bvh'), 'utf8'), 5.644444444444445);
    const motion = rigged(clip);
    expect(worstBoneError(motion, [0, 1, 500, motion.frameCount - 1])).toBeLessThan(0.01);
    // Frame-exact: asking for frame 500 must not show 499's or 501's pose.
    const at = (f: number) => motion.positionsCm.subarray(f * motion.jointCount * 3, (f + 1) * motion.jointCount * 3);
    expect([...at(500)]).not.toEqual([...at(501)]);
    clip.free();
  });
});

describe.skipIf(!hasMocapData)('bone data from the WASM clip', () => {
  it('only the joints it names as translating move away from their rest offset', () => {
    const clip = Clip.fromBvh('131_01', readFileSync(mocapFile('bvh/131_01.bvh'), 'utf8'), 5.644444444444445);
    const motion = rigged(clip);
    const { restOffsetsCm, localPositionsCm, translatingJoints } = motion.rig;
    expect([...translatingJoints]).toEqual([0]);
    const frames = motion.frameCount;
    for (let j = 1; j < motion.jointCount; j++) {
      const track = localPositionsCm.subarray(j * frames * 3, (j + 1) * frames * 3);
      for (let f = 0; f < frames; f += 97) expect([...track.subarray(f * 3, f * 3 + 3)]).toEqual([...restOffsetsCm.subarray(j * 3, j * 3 + 3)]);
    }
    const root = localPositionsCm.subarray(0, frames * 3);
    expect(root[0]).not.toBe(root[(frames - 1) * 3]);
    clip.free();
  });
});

describe('bone names', () => {
  it('are made bindable and unique', () => {
    expect(boneNames(['Hips', 'left.arm', 'left.arm', ''])).toEqual(['Hips', 'leftarm', 'leftarm_2', 'joint3']);
  });
});

/**
 * A humanoid drawn from its skeleton the three.js way: a `Bone` per joint in a `Skeleton`,
 * capsule limbs and joint spheres parented to the bones, driven by an `AnimationMixer`
 * playing the motion's `AnimationClip`, with contact shadows under the joints. Swapping the motion keeps the bones and meshes.
 */
import * as THREE from 'three';
import { ContactShadows } from './contact-shadows.ts';
import { heatColor } from './heat-colors.ts';
import { boneNames, frameTime, motionAnimationClip, type RiggedMotion } from './motion-animation.ts';

const LIMB_RADIUS_CM = 3.2;
const JOINT_RADIUS_CM = 3.8;
/** Offsets shorter than this (coincident joints) get no capsule. */
const MIN_LIMB_CM = 0.5;
const Y_AXIS = new THREE.Vector3(0, 1, 0);

export class RiggedCharacter {
  /** Placed in the scene; holds the root bones, so moving it moves the character. */
  readonly object = new THREE.Group();
  readonly bones: THREE.Bone[];
  readonly skeleton: THREE.Skeleton;
  readonly names: string[];
  private readonly mixer: THREE.AnimationMixer;
  private action: THREE.AnimationAction | undefined;
  private animation: THREE.AnimationClip | undefined;
  /** One capsule per limb, sized to its bone so the caps end at the joint centres. */
  private readonly limbGeometries: THREE.BufferGeometry[] = [];
  private readonly jointGeometry = new THREE.SphereGeometry(JOINT_RADIUS_CM, 14, 10);
  /** Material per joint: its sphere and the limb that ends at it share the joint's colour. */
  private readonly materials: THREE.MeshStandardMaterial[] = [];
  private readonly baseColor: THREE.Color;
  private readonly shadows: ContactShadows;
  private shownFrame = -1;
  /** Ground height in the character's frame, cm; contact shadows sit on it. */
  floorCm = 0;

  constructor(
    private motion: RiggedMotion,
    color: THREE.ColorRepresentation,
    private fps: number,
  ) {
    this.baseColor = new THREE.Color(color);
    this.names = boneNames(motion.jointNames);
    const offsets = motion.rig.restOffsetsCm;
    this.bones = this.names.map((name, j) => {
      const bone = new THREE.Bone();
      bone.name = name;
      bone.position.fromArray(offsets, j * 3);
      return bone;
    });
    for (let j = 0; j < motion.jointCount; j++) {
      const material = new THREE.MeshStandardMaterial({ color: this.baseColor, roughness: 0.6 });
      this.materials.push(material);
      const parent = motion.jointParents[j];
      const bone = this.bones[j];
      if (parent >= 0) this.bones[parent].add(bone);
      else this.object.add(bone);
      bone.add(this.mesh(this.jointGeometry, material));
      if (parent >= 0) this.addLimb(this.bones[parent], bone.position, material);
    }
    this.skeleton = new THREE.Skeleton(this.bones);
    this.shadows = new ContactShadows(motion.jointCount);
    this.object.add(this.shadows.mesh);
    this.mixer = new THREE.AnimationMixer(this.object);
    this.setMotion(motion);
  }

  get currentMotion(): RiggedMotion {
    return this.motion;
  }

  get frameRate(): number {
    return this.fps;
  }

  /** Play another motion of the same skeleton (e.g. a newly decoded version). */
  setMotion(motion: RiggedMotion, fps = this.fps): void {
    if (motion.jointCount !== this.bones.length) {
      throw new Error(`skeleton changed from ${this.bones.length} to ${motion.jointCount} joints`);
    }
    const previous = this.animation;
    this.motion = motion;
    this.fps = fps;
    this.animation = motionAnimationClip(motion, this.names, fps);
    this.action?.stop();
    this.action = this.mixer.clipAction(this.animation);
    this.action.play();
    if (previous !== undefined) this.mixer.uncacheClip(previous);
    const frame = Math.max(this.shownFrame, 0);
    this.shownFrame = -1;
    this.showFrame(frame);
  }

  showFrame(frame: number): void {
    const f = Math.min(Math.max(frame, 0), this.motion.frameCount - 1);
    if (f === this.shownFrame) return;
    this.shownFrame = f;
    this.mixer.setTime(frameTime(f, this.fps));
    const joints = this.motion.jointCount * 3;
    this.shadows.update(this.motion.positionsCm.subarray(f * joints, (f + 1) * joints), this.floorCm);
  }

  get frame(): number {
    return this.shownFrame;
  }

  /** Colour joints by error (cm, one per joint); `undefined` restores the plain colour. */
  setHeat(errorsCm: ArrayLike<number> | undefined, maxCm: number): void {
    this.materials.forEach((material, j) => {
      if (errorsCm === undefined) material.color.copy(this.baseColor);
      else heatColor(errorsCm[j], maxCm, material.color);
    });
  }

  /** 1 = solid; below 1 a translucent ghost that does not hide what is behind it. */
  setOpacity(opacity: number): void {
    for (const material of this.materials) {
      material.transparent = opacity < 1;
      material.opacity = opacity;
      material.depthWrite = opacity >= 1;
    }
  }

  /** Joint positions as the bones show them, cm, in the character's own (unplaced) frame. */
  jointPositionsCm(): Float32Array {
    this.object.updateMatrixWorld(true);
    const out = new Float32Array(this.bones.length * 3);
    const point = new THREE.Vector3();
    this.bones.forEach((bone, j) => {
      bone.getWorldPosition(point);
      this.object.worldToLocal(point);
      point.toArray(out, j * 3);
    });
    return out;
  }

  dispose(): void {
    this.mixer.stopAllAction();
    if (this.animation !== undefined) this.mixer.uncacheRoot(this.object);
    for (const geometry of this.limbGeometries) geometry.dispose();
    this.jointGeometry.dispose();
    for (const material of this.materials) material.dispose();
    this.shadows.dispose();
  }

  private addLimb(parentBone: THREE.Bone, offset: THREE.Vector3, material: THREE.Material): void {
    const length = offset.length();
    if (length < MIN_LIMB_CM) return;
    const radius = Math.min(LIMB_RADIUS_CM, length / 2);
    const geometry = new THREE.CapsuleGeometry(radius, Math.max(length - 2 * radius, 0.01), 4, 10);
    this.limbGeometries.push(geometry);
    const limb = this.mesh(geometry, material);
    limb.position.copy(offset).multiplyScalar(0.5);
    limb.quaternion.setFromUnitVectors(Y_AXIS, offset.clone().divideScalar(length));
    parentBone.add(limb);
  }

  private mesh(geometry: THREE.BufferGeometry, material: THREE.Material): THREE.Mesh {
    return new THREE.Mesh(geometry, material);
  }
}

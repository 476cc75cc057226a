/**
 * One stick figure: joints as spheres and bones as cylinders, drawn as two instanced meshes
 * whose matrices are rewritten from the world joint positions (cm) of the current frame.
 */
import * as THREE from 'three';

export interface SkeletonMotionData {
  positionsCm: Float32Array;
  jointParents: Int32Array;
  jointCount: number;
  frameCount: number;
}

/** Joint spheres' radius: a figure drawn is this much taller, at head and foot, than its joints. */
export const JOINT_RADIUS_CM = 2.2;
const BONE_RADIUS_CM = 1.1;
const UP = new THREE.Vector3(0, 1, 0);

export class SkeletonFigure {
  readonly group = new THREE.Group();
  private readonly joints: THREE.InstancedMesh;
  private readonly bones: THREE.InstancedMesh;
  /** Child joint index of each bone; its parent is `jointParents[child]`. */
  private readonly boneChildren: number[];
  private readonly scratch = {
    matrix: new THREE.Matrix4(),
    start: new THREE.Vector3(),
    end: new THREE.Vector3(),
    direction: new THREE.Vector3(),
    quaternion: new THREE.Quaternion(),
    scale: new THREE.Vector3(),
  };

  constructor(
    private motion: SkeletonMotionData,
    color: THREE.ColorRepresentation,
  ) {
    this.boneChildren = [];
    for (let j = 0; j < motion.jointCount; j++) if (motion.jointParents[j] >= 0) this.boneChildren.push(j);

    const boneMaterial = new THREE.MeshStandardMaterial({ color, roughness: 0.6 });
    const jointMaterial = new THREE.MeshStandardMaterial({
      color: new THREE.Color(color).lerp(new THREE.Color('#ffffff'), 0.35),
      roughness: 0.5,
    });
    this.joints = new THREE.InstancedMesh(
      new THREE.SphereGeometry(JOINT_RADIUS_CM, 16, 12),
      jointMaterial,
      motion.jointCount,
    );
    this.bones = new THREE.InstancedMesh(
      new THREE.CylinderGeometry(BONE_RADIUS_CM, BONE_RADIUS_CM, 1, 10),
      boneMaterial,
      Math.max(1, this.boneChildren.length),
    );
    this.bones.count = this.boneChildren.length;
    for (const mesh of [this.joints, this.bones]) {
      mesh.instanceMatrix.setUsage(THREE.DynamicDrawUsage);
      mesh.frustumCulled = false;
      this.group.add(mesh);
    }
  }

  /** Swap in another motion of the same skeleton (e.g. a newly decoded version). */
  replaceMotion(motion: SkeletonMotionData): void {
    if (motion.jointCount !== this.motion.jointCount) {
      throw new Error(`skeleton changed from ${this.motion.jointCount} to ${motion.jointCount} joints`);
    }
    this.motion = motion;
  }

  showFrame(frame: number): void {
    const { positionsCm, jointParents, jointCount, frameCount } = this.motion;
    const f = Math.min(Math.max(frame, 0), frameCount - 1);
    const base = f * jointCount * 3;
    const { matrix, start, end, direction, quaternion, scale } = this.scratch;

    for (let j = 0; j < jointCount; j++) {
      matrix.makeTranslation(positionsCm[base + 3 * j], positionsCm[base + 3 * j + 1], positionsCm[base + 3 * j + 2]);
      this.joints.setMatrixAt(j, matrix);
    }
    this.boneChildren.forEach((child, b) => {
      const parent = jointParents[child];
      start.fromArray(positionsCm, base + 3 * parent);
      end.fromArray(positionsCm, base + 3 * child);
      direction.subVectors(end, start);
      const length = direction.length();
      if (length > 1e-6) quaternion.setFromUnitVectors(UP, direction.divideScalar(length));
      else quaternion.identity();
      scale.set(1, length, 1);
      matrix.compose(start.add(end).multiplyScalar(0.5), quaternion, scale);
      this.bones.setMatrixAt(b, matrix);
    });
    this.joints.instanceMatrix.needsUpdate = true;
    this.bones.instanceMatrix.needsUpdate = true;
  }

  dispose(): void {
    for (const mesh of [this.joints, this.bones]) {
      mesh.geometry.dispose();
      (mesh.material as THREE.Material).dispose();
    }
  }
}

/** Bounding box of a motion over all frames, in cm. */
export function motionBounds(motion: SkeletonMotionData): THREE.Box3 {
  const box = new THREE.Box3();
  const point = new THREE.Vector3();
  for (let i = 0; i + 2 < motion.positionsCm.length; i += 3) box.expandByPoint(point.fromArray(motion.positionsCm, i));
  return box;
}

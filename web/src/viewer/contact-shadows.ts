/**
 * Contact shadows: a soft dark disc on the ground under every joint, darkest when the joint
 * touches the floor and fading as it rises. One instanced draw per character, so it costs
 * almost nothing even on a software renderer (shadow maps cost a second scene pass).
 */
import * as THREE from 'three';

const DISC_RADIUS_CM = 9;
/** Joints higher than this above the floor cast no contact shadow. */
const FADE_HEIGHT_CM = 40;
const MAX_OPACITY = 0.55;

let discTexture: THREE.Texture | undefined;

/** A radial gradient, black in the middle to transparent at the rim. */
function shadowTexture(): THREE.Texture {
  if (discTexture !== undefined) return discTexture;
  const size = 64;
  const canvas = document.createElement('canvas');
  canvas.width = canvas.height = size;
  const context = canvas.getContext('2d')!;
  const gradient = context.createRadialGradient(size / 2, size / 2, 0, size / 2, size / 2, size / 2);
  gradient.addColorStop(0, 'rgba(0,0,0,1)');
  gradient.addColorStop(1, 'rgba(0,0,0,0)');
  context.fillStyle = gradient;
  context.fillRect(0, 0, size, size);
  discTexture = new THREE.CanvasTexture(canvas);
  return discTexture;
}

export class ContactShadows {
  readonly mesh: THREE.InstancedMesh;
  private readonly matrix = new THREE.Matrix4();
  private readonly position = new THREE.Vector3();
  private readonly scale = new THREE.Vector3();
  private readonly flat = new THREE.Quaternion().setFromAxisAngle(new THREE.Vector3(1, 0, 0), -Math.PI / 2);
  private readonly shade = new THREE.Color();

  constructor(jointCount: number) {
    const material = new THREE.MeshBasicMaterial({ map: shadowTexture(), transparent: true, depthWrite: false });
    // The instance colour's red channel is the disc's opacity; the disc itself stays black.
    material.onBeforeCompile = (shader) => {
      shader.fragmentShader = shader.fragmentShader.replace(
        '#include <color_fragment>',
        '#include <color_fragment>\n  diffuseColor.a *= vColor.r;\n  diffuseColor.rgb = vec3(0.0);',
      );
    };
    this.mesh = new THREE.InstancedMesh(new THREE.PlaneGeometry(2 * DISC_RADIUS_CM, 2 * DISC_RADIUS_CM), material, jointCount);
    // Create the colour attribute before the first compile, so the shader has `vColor`.
    for (let j = 0; j < jointCount; j++) this.mesh.setColorAt(j, this.shade.setScalar(0));
    this.mesh.instanceMatrix.setUsage(THREE.DynamicDrawUsage);
    this.mesh.frustumCulled = false;
    this.mesh.renderOrder = -1;
  }

  /**
   * Places the discs under joints given in the character's frame (cm, joints × 3); `floorY`
   * is the ground height in that frame. Discs fade and shrink as the joint rises.
   */
  update(jointsCm: Float32Array, floorY: number): void {
    const count = jointsCm.length / 3;
    for (let j = 0; j < count; j++) {
      const height = jointsCm[j * 3 + 1] - floorY;
      const strength = Math.max(0, 1 - height / FADE_HEIGHT_CM);
      this.position.set(jointsCm[j * 3], floorY + 0.1, jointsCm[j * 3 + 2]);
      const size = strength > 0 ? 0.6 + 0.4 * strength : 0;
      this.scale.set(size, size, size);
      this.matrix.compose(this.position, this.flat, this.scale);
      this.mesh.setMatrixAt(j, this.matrix);
      this.mesh.setColorAt(j, this.shade.setScalar(strength * MAX_OPACITY));
    }
    this.mesh.instanceMatrix.needsUpdate = true;
    if (this.mesh.instanceColor) this.mesh.instanceColor.needsUpdate = true;
  }

  dispose(): void {
    this.mesh.geometry.dispose();
    (this.mesh.material as THREE.Material).dispose();
  }
}

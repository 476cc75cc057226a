/**
 * A crowd for the § 6.5 experiment: several characters doing the loaded motion, spread in
 * depth, one camera (OrbitControls) and one clock. It reports each character's distance to
 * the camera, which the page turns into bit budgets; moving the camera moves the budgets.
 */
import * as THREE from 'three';
import { OrbitControls } from 'three/addons/controls/OrbitControls.js';
import type { RiggedMotion } from './motion-animation.ts';
import { PlaybackClock } from './playback-clock.ts';
import { RiggedCharacter } from './rigged-character.ts';
import { motionBounds } from './skeleton-figure.ts';
import { Stage } from './stage.ts';

const CROWD_COLOR = '#f08a3c';
/** Each character stands this much farther back than the one before it, and a little aside. */
const ROW_STEP_CM = 250;
const SIDE_STEP_CM = 90;

export class CrowdView {
  readonly clock = new PlaybackClock();
  /** Called (at most every animation frame) when the camera has moved. */
  onCameraChange: (() => void) | undefined;
  private readonly stage: Stage;
  private readonly controls: OrbitControls;
  private characters: RiggedCharacter[] = [];
  private fps = 120;
  private cameraMoved = false;
  private animationHandle = 0;

  constructor(canvas: HTMLCanvasElement) {
    this.stage = new Stage(canvas, { gridCm: 6000, gridDivisions: 60, farCm: 100000 });
    this.controls = new OrbitControls(this.stage.camera, canvas);
    this.controls.addEventListener('change', () => (this.cameraMoved = true));
    this.animationHandle = requestAnimationFrame(this.tick);
  }

  /** `count` characters of `motion`, placed in depth; the camera looks at the nearest. */
  setCrowd(motion: RiggedMotion, count: number, fps: number): void {
    this.clear();
    this.fps = fps;
    const bounds = motionBounds(motion);
    const centre = bounds.getCenter(new THREE.Vector3());
    const floor = bounds.min.y - 3;
    for (let k = 0; k < count; k++) {
      const character = new RiggedCharacter(motion, CROWD_COLOR, fps);
      character.floorCm = floor;
      character.object.position.set((k % 2 === 0 ? -1 : 1) * SIDE_STEP_CM * Math.ceil(k / 2) - centre.x, 0, -k * ROW_STEP_CM - centre.z);
      this.stage.scene.add(character.object);
      this.characters.push(character);
    }
    this.stage.grid.position.y = floor;
    const height = bounds.max.y - bounds.min.y;
    this.controls.target.set(0, bounds.min.y + height / 2, -ROW_STEP_CM);
    this.stage.camera.position.set(0, this.controls.target.y + 60, 500);
    this.controls.update();
    this.clock.restart();
    this.cameraMoved = true;
  }

  /** Swap one character's motion (its newly decoded stream), keeping place and clock. */
  setMotion(index: number, motion: RiggedMotion): void {
    this.characters[index]?.setMotion(motion);
  }

  get count(): number {
    return this.characters.length;
  }

  /** Distance from the camera to each character's centre, cm. */
  distancesCm(): number[] {
    const point = new THREE.Vector3();
    return this.characters.map((character) => {
      character.object.updateMatrixWorld(true);
      const joints = character.jointPositionsCm();
      point.set(joints[0], joints[1], joints[2]);
      return character.object.localToWorld(point).distanceTo(this.stage.camera.position);
    });
  }

  dispose(): void {
    cancelAnimationFrame(this.animationHandle);
    this.clear();
    this.controls.dispose();
    this.stage.dispose();
  }

  private readonly tick = (): void => {
    this.animationHandle = requestAnimationFrame(this.tick);
    const frame = this.clock.frame(this.fps, this.characters[0]?.currentMotion.frameCount ?? 0);
    for (const character of this.characters) character.showFrame(frame);
    this.controls.update();
    this.stage.render();
    if (this.cameraMoved) {
      this.cameraMoved = false;
      this.onCameraChange?.();
    }
  };


  private clear(): void {
    for (const character of this.characters) {
      this.stage.scene.remove(character.object);
      character.dispose();
    }
    this.characters = [];
  }
}

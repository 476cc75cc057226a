/**
 * The 3-D view: characters side by side (original left, decoded right) on a ground grid, one
 * camera with orbit controls, one clock. Receives ready joint positions; never parses files.
 */
import * as THREE from 'three';
import { Stage } from './stage.ts';
import type { OrbitControls } from 'three/addons/controls/OrbitControls.js';
import { PlaybackClock } from './playback-clock.ts';
import { SkeletonFigure, motionBounds, type SkeletonMotionData } from './skeleton-figure.ts';

export interface CharacterSpec {
  motion: SkeletonMotionData;
  color: THREE.ColorRepresentation;
}

/** Gap between characters, added to the width the motion sweeps. */
const CHARACTER_GAP_CM = 60;

export class SkeletonView {
  readonly clock = new PlaybackClock();
  private readonly stage: Stage;
  private readonly controls: OrbitControls;
  private figures: SkeletonFigure[] = [];
  private fps = 120;
  private frameCount = 0;
  private animationHandle = 0;

  constructor(canvas: HTMLCanvasElement) {
    this.stage = new Stage(canvas, { gridCm: 2000, gridDivisions: 40, farCm: 50000 });
    this.controls = this.stage.orbitControls();

    this.animationHandle = requestAnimationFrame(this.tick);
  }

  /** Replace all characters; lays them out left to right and frames the camera on them. */
  show(characters: CharacterSpec[], fps: number): void {
    this.clearFigures();
    if (characters.length === 0) return;
    this.fps = fps;
    this.frameCount = characters[0].motion.frameCount;
    const bounds = motionBounds(characters[0].motion);
    const size = bounds.getSize(new THREE.Vector3());
    const centre = bounds.getCenter(new THREE.Vector3());
    const spacing = Math.max(size.x, 40) + CHARACTER_GAP_CM;

    characters.forEach((spec, i) => {
      const figure = new SkeletonFigure(spec.motion, spec.color);
      const offset = (i - (characters.length - 1) / 2) * spacing;
      figure.group.position.set(offset - centre.x, 0, -centre.z);
      this.stage.scene.add(figure.group);
      this.figures.push(figure);
    });

    // Frame the figures' width and height; a long walk may leave the view, the user can orbit.
    const span = Math.max(spacing * characters.length, size.y * 1.4, 150);
    this.controls.target.set(0, bounds.min.y + size.y / 2, 0);
    this.stage.camera.position.set(0, this.controls.target.y + span * 0.25, span * 1.25 + size.z / 2);
    this.controls.update();
    this.clock.restart();
  }

  /** Swap the motion of one character, keeping layout, camera and clock. */
  replaceMotion(index: number, motion: SkeletonMotionData): void {
    this.figures[index]?.replaceMotion(motion);
  }

  get characterCount(): number {
    return this.figures.length;
  }

  dispose(): void {
    cancelAnimationFrame(this.animationHandle);
    this.clearFigures();
    this.controls.dispose();
    this.stage.dispose();
  }

  private readonly tick = (): void => {
    this.animationHandle = requestAnimationFrame(this.tick);
    const frame = this.clock.frame(this.fps, this.frameCount);
    for (const figure of this.figures) figure.showFrame(frame);
    this.controls.update();
    this.stage.render();
  };


  private clearFigures(): void {
    for (const figure of this.figures) {
      this.stage.scene.remove(figure.group);
      figure.dispose();
    }
    this.figures = [];
  }
}

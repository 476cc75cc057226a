/**
 * The 3-D view: characters side by side (original left, decoded right) on a ground grid, one
 * camera with orbit controls, one clock. Receives ready joint positions; never parses files.
 */
import * as THREE from 'three';
import { Stage } from './stage.ts';
import type { OrbitControls } from 'three/addons/controls/OrbitControls.js';
import { PlaybackClock } from './playback-clock.ts';
import { JOINT_RADIUS_CM, SkeletonFigure, motionBounds, type SkeletonMotionData } from './skeleton-figure.ts';

export interface CharacterSpec {
  motion: SkeletonMotionData;
  color: THREE.ColorRepresentation;
}

/** Gap between characters, added to the width the motion sweeps. */
const CHARACTER_GAP_CM = 60;
/** A sized view keeps this share of the canvas free at each side. */
const SIZED_MARGIN = 0.05;
/**
 * A sized view looks from this many times the motion's depth (at least 50 m), through a
 * narrow field of view: a figure's size on screen then changes by at most ±1.25 % as it walks
 * towards or away from the camera, where 7 m would give ±20 %.
 */
const SIZED_DISTANCE_PER_DEPTH = 40;
const SIZED_MIN_DISTANCE_CM = 5000;
const FAR_CM = 50000;

/**
 * How a study shows its figures: the figure `figureHeightPx` CSS px tall (its height in a
 * typical frame: the median over frames of the joints' vertical extent, plus the joint
 * spheres), looked at straight from the front, every figure and every frame of the
 * trajectory inside the canvas; the camera does not move.
 */
export interface SizedFraming {
  figureHeightPx: number;
}

/** The layout a sized view frames: the characters' extent in cm over all frames, and the figure's height. */
interface Layout {
  centre: THREE.Vector3;
  widthCm: number;
  heightCm: number;
  depthCm: number;
  figureHeightCm: number;
}

/** Median over (up to 240 evenly spread) frames of the joints' vertical extent. */
function typicalFrameHeightCm(motion: SkeletonMotionData): number {
  const step = Math.max(1, Math.floor(motion.frameCount / 240));
  const heights: number[] = [];
  for (let f = 0; f < motion.frameCount; f += step) {
    let low = Infinity;
    let high = -Infinity;
    for (let j = 0; j < motion.jointCount; j++) {
      const y = motion.positionsCm[3 * (f * motion.jointCount + j) + 1];
      low = Math.min(low, y);
      high = Math.max(high, y);
    }
    heights.push(high - low);
  }
  heights.sort((a, b) => a - b);
  return heights[Math.floor(heights.length / 2)];
}

export class SkeletonView {
  readonly clock = new PlaybackClock();
  private readonly stage: Stage;
  private readonly controls: OrbitControls;
  private figures: SkeletonFigure[] = [];
  private fps = 120;
  private frameCount = 0;
  private animationHandle = 0;
  private sized: { framing: SizedFraming; layout: Layout } | null = null;
  /** What a sized view achieved: the figure's height in CSS px (less than asked when the canvas is too small). */
  achievedFigureHeightPx: number | null = null;

  constructor(canvas: HTMLCanvasElement) {
    this.stage = new Stage(canvas, { gridCm: 2000, gridDivisions: 40, farCm: FAR_CM });
    this.controls = this.stage.orbitControls();
    this.stage.onResize(() => {
      if (this.sized !== null) this.frameSized();
    });

    this.animationHandle = requestAnimationFrame(this.tick);
  }

  /**
   * Replace all characters; lays them out left to right and frames the camera on them: so that
   * the user can orbit, or (`framing`) at a set size on screen with the camera fixed.
   */
  show(characters: CharacterSpec[], fps: number, framing?: SizedFraming): void {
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

    if (framing !== undefined) {
      const pad = 2 * JOINT_RADIUS_CM;
      this.sized = {
        framing,
        layout: {
          centre: new THREE.Vector3(0, bounds.min.y + size.y / 2, 0),
          widthCm: spacing * (characters.length - 1) + size.x + pad,
          heightCm: size.y + pad,
          depthCm: size.z + pad,
          figureHeightCm: typicalFrameHeightCm(characters[0].motion) + pad,
        },
      };
      this.controls.enabled = false;
      this.frameSized();
    } else {
      this.sized = null;
      this.achievedFigureHeightPx = null;
      this.controls.enabled = true;
      Object.assign(this.stage.camera, { fov: 40, near: 1, far: FAR_CM });
      this.stage.camera.updateProjectionMatrix();
      // Frame the figures' width and height; a long walk may leave the view, the user can orbit.
      const span = Math.max(spacing * characters.length, size.y * 1.4, 150);
      this.controls.target.set(0, bounds.min.y + size.y / 2, 0);
      this.stage.camera.position.set(0, this.controls.target.y + span * 0.25, span * 1.25 + size.z / 2);
      this.controls.update();
    }
    this.clock.restart();
  }

  /** Places the camera of a sized view for the canvas's current size. */
  private frameSized(): void {
    const { framing, layout } = this.sized!;
    const canvas = this.stage.canvas;
    const width = Math.max(1, canvas.clientWidth);
    const height = Math.max(1, canvas.clientHeight);
    const usable = 1 - 2 * SIZED_MARGIN;
    // CSS px per cm at the layout's centre: the asked height, unless the whole trajectory would not fit.
    const scale = Math.min(framing.figureHeightPx / layout.figureHeightCm, (usable * width) / layout.widthCm, (usable * height) / layout.heightCm);
    this.achievedFigureHeightPx = scale * layout.figureHeightCm;
    const distance = Math.max(SIZED_MIN_DISTANCE_CM, SIZED_DISTANCE_PER_DEPTH * layout.depthCm);
    const camera = this.stage.camera;
    camera.fov = THREE.MathUtils.radToDeg(2 * Math.atan(height / scale / 2 / distance));
    camera.near = Math.max(1, distance - layout.depthCm - 1000);
    camera.far = distance + layout.depthCm + 1000;
    camera.updateProjectionMatrix();
    this.controls.target.copy(layout.centre);
    camera.position.set(layout.centre.x, layout.centre.y, layout.centre.z + distance);
    camera.lookAt(layout.centre);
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
    if (this.sized === null) this.controls.update();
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

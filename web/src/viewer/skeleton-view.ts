/**
 * The 3-D view: characters side by side (original left, decoded right) on a ground grid, one
 * camera with orbit controls, one clock. Receives ready joint positions; never parses files.
 */
import * as THREE from 'three';
import { OrbitControls } from 'three/addons/controls/OrbitControls.js';
import { PlaybackClock } from './playback-clock.ts';
import { SkeletonFigure, motionBounds, type SkeletonMotionData } from './skeleton-figure.ts';

export interface CharacterSpec {
  motion: SkeletonMotionData;
  color: THREE.ColorRepresentation;
}

export const BACKGROUND_COLOR = '#16181d';
/** Gap between characters, added to the width the motion sweeps. */
const CHARACTER_GAP_CM = 60;

export class SkeletonView {
  readonly clock = new PlaybackClock();
  private readonly renderer: THREE.WebGLRenderer;
  private readonly scene = new THREE.Scene();
  private readonly camera = new THREE.PerspectiveCamera(40, 1, 1, 50000);
  private readonly controls: OrbitControls;
  private figures: SkeletonFigure[] = [];
  private fps = 120;
  private frameCount = 0;
  private animationHandle = 0;
  private readonly resizeObserver: ResizeObserver;

  constructor(private readonly canvas: HTMLCanvasElement) {
    // preserveDrawingBuffer lets tests and screenshots read the pixels back.
    this.renderer = new THREE.WebGLRenderer({ canvas, antialias: true, preserveDrawingBuffer: true });
    this.renderer.setPixelRatio(Math.min(window.devicePixelRatio, 2));
    this.scene.background = new THREE.Color(BACKGROUND_COLOR);
    this.scene.add(new THREE.HemisphereLight('#dfe8ff', '#3a3226', 1.6));
    const sun = new THREE.DirectionalLight('#ffffff', 1.8);
    sun.position.set(300, 600, 400);
    this.scene.add(sun);
    this.scene.add(new THREE.GridHelper(2000, 40, '#4a505c', '#2b2f38'));

    this.camera.position.set(0, 180, 700);
    this.controls = new OrbitControls(this.camera, canvas);
    this.controls.target.set(0, 90, 0);
    this.controls.enableDamping = true;

    this.resizeObserver = new ResizeObserver(() => this.resize());
    this.resizeObserver.observe(canvas);
    this.resize();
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
      this.scene.add(figure.group);
      this.figures.push(figure);
    });

    // Frame the figures' width and height; a long walk may leave the view, the user can orbit.
    const span = Math.max(spacing * characters.length, size.y * 1.4, 150);
    this.controls.target.set(0, bounds.min.y + size.y / 2, 0);
    this.camera.position.set(0, this.controls.target.y + span * 0.25, span * 1.25 + size.z / 2);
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
    this.resizeObserver.disconnect();
    this.clearFigures();
    this.controls.dispose();
    this.renderer.dispose();
  }

  private readonly tick = (): void => {
    this.animationHandle = requestAnimationFrame(this.tick);
    const frame = this.clock.frame(this.fps, this.frameCount);
    for (const figure of this.figures) figure.showFrame(frame);
    this.controls.update();
    this.renderer.render(this.scene, this.camera);
  };

  private resize(): void {
    const width = Math.max(1, this.canvas.clientWidth);
    const height = Math.max(1, this.canvas.clientHeight);
    this.renderer.setSize(width, height, false);
    this.camera.aspect = width / height;
    this.camera.updateProjectionMatrix();
  }

  private clearFigures(): void {
    for (const figure of this.figures) {
      this.scene.remove(figure.group);
      figure.dispose();
    }
    this.figures = [];
  }
}

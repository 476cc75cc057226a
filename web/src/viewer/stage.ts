/**
 * The scene every view draws in: a WebGL renderer on a canvas, the thesis's viewing
 * conditions (plain background, regular lighting, an empty scene with a ground grid) and a
 * perspective camera whose aspect follows the canvas size. Views add characters and controls.
 */
import * as THREE from 'three';
import { OrbitControls } from 'three/addons/controls/OrbitControls.js';
import { isSoftwareRenderer } from './software-renderer.ts';

export const BACKGROUND_COLOR = '#16181d';

export interface StageOptions {
  /** Side of the ground grid in cm and its number of divisions. */
  gridCm: number;
  gridDivisions: number;
  /** Far clipping plane in cm. */
  farCm: number;
}

export class Stage {
  readonly renderer: THREE.WebGLRenderer;
  readonly scene = new THREE.Scene();
  readonly camera: THREE.PerspectiveCamera;
  readonly grid: THREE.GridHelper;
  private readonly resizeObserver: ResizeObserver;
  private readonly resizeListeners = new Set<() => void>();

  constructor(readonly canvas: HTMLCanvasElement, options: StageOptions) {
    // preserveDrawingBuffer lets tests and screenshots read the pixels back; antialiasing is
    // off on software renderers (headless SwiftShader), where it costs most of a frame.
    this.renderer = new THREE.WebGLRenderer({ canvas, antialias: !isSoftwareRenderer(), preserveDrawingBuffer: true });
    this.renderer.setPixelRatio(Math.min(window.devicePixelRatio, 2));
    this.camera = new THREE.PerspectiveCamera(40, 1, 1, options.farCm);
    this.scene.background = new THREE.Color(BACKGROUND_COLOR);
    this.scene.add(new THREE.HemisphereLight('#dfe8ff', '#3a3226', 1.6));
    const sun = new THREE.DirectionalLight('#ffffff', 1.8);
    sun.position.set(300, 600, 400);
    this.grid = new THREE.GridHelper(options.gridCm, options.gridDivisions, '#4a505c', '#2b2f38');
    this.scene.add(sun, this.grid);
    this.resizeObserver = new ResizeObserver(() => this.resize());
    this.resizeObserver.observe(canvas);
    this.resize();
  }

  /** Orbit controls looking at a standing person from the front, 7 m away. */
  orbitControls(): OrbitControls {
    this.camera.position.set(0, 180, 700);
    const controls = new OrbitControls(this.camera, this.canvas);
    controls.target.set(0, 90, 0);
    controls.enableDamping = true;
    return controls;
  }

  /** Called after the canvas changed size (the camera's aspect already follows). */
  onResize(listener: () => void): void {
    this.resizeListeners.add(listener);
  }

  render(): void {
    this.renderer.render(this.scene, this.camera);
  }

  dispose(): void {
    this.resizeObserver.disconnect();
    this.renderer.dispose();
  }

  private resize(): void {
    const width = Math.max(1, this.canvas.clientWidth);
    const height = Math.max(1, this.canvas.clientHeight);
    this.renderer.setSize(width, height, false);
    this.camera.aspect = width / height;
    this.camera.updateProjectionMatrix();
    for (const listener of this.resizeListeners) listener();
  }
}

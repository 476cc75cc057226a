/**
 * Original and decoded motion in one scene with one camera (OrbitControls) and one clock:
 * side by side, or overlaid with the original as a translucent ghost. Plain colours, regular
 * lighting, an empty scene with a ground grid and contact shadows (thesis ch. 5 viewing
 * conditions). Optional per-joint error heat computed from the frame on screen.
 */
import * as THREE from 'three';
import type { OrbitControls } from 'three/addons/controls/OrbitControls.js';
import { DEFAULT_HEAT_MAX_CM } from './heat-colors.ts';
import type { RiggedMotion } from './motion-animation.ts';
import { PlaybackClock } from './playback-clock.ts';
import { RiggedCharacter } from './rigged-character.ts';
import { motionBounds } from './skeleton-figure.ts';
import { Stage } from './stage.ts';

export type ViewMode = 'side-by-side' | 'overlay';

const ORIGINAL_COLOR = '#5b8def';
const DECODED_COLOR = '#f08a3c';
const GHOST_OPACITY = 0.4;
const CHARACTER_GAP_CM = 60;
const FLOOR_BELOW_LOWEST_JOINT_CM = 3;

export class ComparisonView {
  readonly clock = new PlaybackClock();
  original: RiggedCharacter | undefined;
  decoded: RiggedCharacter | undefined;
  /** Called after every render with the frame on screen. */
  onRender: ((frame: number) => void) | undefined;
  private readonly stage: Stage;
  private readonly controls: OrbitControls;
  private mode: ViewMode = 'side-by-side';
  private heat: { maxCm: number } | undefined;
  private spacingCm = 0;
  private centre = new THREE.Vector3();
  private errors = new Float32Array(0);
  private animationHandle = 0;
  /** Waiting for the end of the next render (see `replaceDecoded`). */
  private readonly afterNextRender: ((renderedAt: number) => void)[] = [];

  constructor(canvas: HTMLCanvasElement) {
    this.stage = new Stage(canvas, { gridCm: 2000, gridDivisions: 40, farCm: 50000 });
    this.controls = this.stage.orbitControls();

    this.animationHandle = requestAnimationFrame(this.tick);
  }

  /** Show a new clip: both characters start with `original` until a decoded motion arrives. */
  setMotions(original: RiggedMotion, decoded: RiggedMotion, fps: number): void {
    this.clearCharacters();
    this.original = new RiggedCharacter(original, ORIGINAL_COLOR, fps);
    this.decoded = new RiggedCharacter(decoded, DECODED_COLOR, fps);
    this.stage.scene.add(this.original.object, this.decoded.object);
    const bounds = motionBounds(original);
    const size = bounds.getSize(new THREE.Vector3());
    this.centre = bounds.getCenter(new THREE.Vector3());
    this.spacingCm = Math.max(size.x, 40) + CHARACTER_GAP_CM;
    this.layOut();

    const span = Math.max(this.spacingCm * 2, size.y * 1.4, 150);
    this.controls.target.set(0, bounds.min.y + size.y / 2, 0);
    this.stage.camera.position.set(0, this.controls.target.y + span * 0.2, span * 0.95 + size.z / 2);
    this.controls.update();
    // The lowest joint centre over the clip is a foot on the floor; the floor is a joint radius below.
    const floor = bounds.min.y - FLOOR_BELOW_LOWEST_JOINT_CM;
    this.stage.grid.position.y = floor;
    for (const character of this.characters) character.floorCm = floor;
    this.clock.restart();
  }

  /**
   * Swap in a newly decoded motion, keeping camera, clock and frame. Resolves with the time
   * the first render showing it ends (for slider-to-picture latency): the next animation
   * frame's, so the new motion costs no extra render outside the display's frames.
   */
  replaceDecoded(decoded: RiggedMotion): Promise<number> {
    this.decoded?.setMotion(decoded);
    return new Promise((resolve) => this.afterNextRender.push(resolve));
  }

  setMode(mode: ViewMode): void {
    this.mode = mode;
    this.layOut();
  }

  get viewMode(): ViewMode {
    return this.mode;
  }

  /** Per-joint heat on the decoded character (error against the original at this frame). */
  setHeat(maxCm: number | undefined): void {
    this.heat = maxCm === undefined ? undefined : { maxCm: maxCm > 0 ? maxCm : DEFAULT_HEAT_MAX_CM };
    if (this.heat === undefined) this.decoded?.setHeat(undefined, 0);
  }

  get frameCount(): number {
    return this.original?.currentMotion.frameCount ?? 0;
  }

  get fps(): number {
    return this.original?.frameRate ?? 120;
  }

  currentFrame(): number {
    return this.clock.frame(this.fps, this.frameCount);
  }

  /** The character objects, for exporters. */
  get characters(): RiggedCharacter[] {
    return [this.original, this.decoded].filter((c): c is RiggedCharacter => c !== undefined);
  }

  dispose(): void {
    cancelAnimationFrame(this.animationHandle);
    this.clearCharacters();
    this.controls.dispose();
    this.stage.dispose();
  }

  private readonly tick = (): void => {
    this.animationHandle = requestAnimationFrame(this.tick);
    this.draw();
    const rendered = performance.now();
    for (const resolve of this.afterNextRender.splice(0)) resolve(rendered);
  };

  private draw(): void {
    const frame = this.currentFrame();
    for (const character of this.characters) character.showFrame(frame);
    if (this.heat !== undefined && this.original && this.decoded) {
      const { currentMotion: a } = this.original;
      if (this.errors.length !== a.jointCount) this.errors = new Float32Array(a.jointCount);
      frameErrors(a, this.decoded.currentMotion, frame, this.errors);
      this.decoded.setHeat(this.errors, this.heat.maxCm);
    }
    this.controls.update();
    this.stage.render();
    this.onRender?.(frame);
  }

  private layOut(): void {
    if (!this.original || !this.decoded) return;
    const overlay = this.mode === 'overlay';
    const half = overlay ? 0 : this.spacingCm / 2;
    this.original.object.position.set(-half - this.centre.x, 0, -this.centre.z);
    this.decoded.object.position.set(half - this.centre.x, 0, -this.centre.z);
    this.original.setOpacity(overlay ? GHOST_OPACITY : 1);
  }


  private clearCharacters(): void {
    for (const character of this.characters) {
      this.stage.scene.remove(character.object);
      character.dispose();
    }
    this.original = this.decoded = undefined;
  }
}

/** Distance between the two motions' joints at one frame, cm, written into `out`. */
function frameErrors(a: RiggedMotion, b: RiggedMotion, frame: number, out: Float32Array): void {
  const joints = a.jointCount;
  const f = Math.min(Math.max(frame, 0), Math.min(a.frameCount, b.frameCount) - 1);
  const base = f * joints * 3;
  for (let j = 0; j < joints; j++) {
    const i = base + j * 3;
    out[j] = Math.hypot(a.positionsCm[i] - b.positionsCm[i], a.positionsCm[i + 1] - b.positionsCm[i + 1], a.positionsCm[i + 2] - b.positionsCm[i + 2]);
  }
}

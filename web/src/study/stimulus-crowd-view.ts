/**
 * The crowd layout of the distance study (thesis ch. 6.5): one character in front, the others
 * behind it at their own distance and sideways offset, seen from a fixed camera at eye height
 * so distance shrinks them as it would in a scene. Reuses the viewer's SkeletonFigure; the
 * viewer's SkeletonView lays characters out side by side, which this study cannot use.
 */
import * as THREE from 'three';
import { PlaybackClock } from '../viewer/playback-clock.ts';
import { Stage } from '../viewer/stage.ts';
import { SkeletonFigure, motionBounds, type SkeletonMotionData } from '../viewer/skeleton-figure.ts';

export interface CrowdMember {
  motion: SkeletonMotionData;
  /** Distance behind the front character, in metres (0 for the front one). */
  distanceM: number;
  /** Sideways offset in metres. */
  offsetM: number;
}

const CAMERA_DISTANCE_CM = 450;

export class CrowdView {
  private readonly clock = new PlaybackClock();
  private readonly stage: Stage;
  private figures: SkeletonFigure[] = [];
  private fps = 120;
  private frameCount = 0;
  private handle = 0;

  constructor(
    canvas: HTMLCanvasElement,
    private readonly color: THREE.ColorRepresentation,
  ) {
    this.stage = new Stage(canvas, { gridCm: 6000, gridDivisions: 60, farCm: 100000 });
    this.handle = requestAnimationFrame(this.tick);
  }

  show(members: CrowdMember[], fps: number): void {
    for (const f of this.figures) {
      this.stage.scene.remove(f.group);
      f.dispose();
    }
    this.figures = [];
    if (members.length === 0) return;
    this.fps = fps;
    this.frameCount = members[0].motion.frameCount;
    const bounds = motionBounds(members[0].motion);
    const centre = bounds.getCenter(new THREE.Vector3());
    for (const member of members) {
      const figure = new SkeletonFigure(member.motion, this.color);
      figure.group.position.set(member.offsetM * 100 - centre.x, 0, -member.distanceM * 100 - centre.z);
      this.stage.scene.add(figure.group);
      this.figures.push(figure);
    }
    const height = bounds.max.y - bounds.min.y;
    this.stage.camera.position.set(0, height * 0.9, CAMERA_DISTANCE_CM);
    this.stage.camera.lookAt(0, height * 0.5, -500);
    this.clock.restart();
  }

  dispose(): void {
    cancelAnimationFrame(this.handle);
    this.stage.dispose();
  }

  private readonly tick = (): void => {
    this.handle = requestAnimationFrame(this.tick);
    const frame = this.clock.frame(this.fps, this.frameCount);
    for (const f of this.figures) f.showFrame(frame);
    this.stage.render();
  };

}

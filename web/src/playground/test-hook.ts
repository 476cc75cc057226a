/**
 * Dev/test-only window hook (`window.__playground`): what each character shows, read from
 * its bones, next to what forward kinematics says that frame should be. Lets end-to-end tests
 * and the benchmark check frame-exact sync and latency without timing pixels.
 */
import type { ComparisonView } from '../viewer/comparison-view.ts';
import type { KnobSession } from './knob-session.ts';
import type { LatencySummary } from './latency-meter.ts';

export interface CharacterFrameState {
  role: 'original' | 'decoded';
  frame: number;
  /** Joint positions from the bones on screen, cm, joints × 3. */
  bonesCm: number[];
  /** The motion's forward-kinematics positions at that frame, cm, joints × 3. */
  expectedCm: number[];
}

export interface PlaygroundTestHook {
  clockFrame(): number;
  characters(): CharacterFrameState[];
  latency(): LatencySummary | undefined;
  /** The worker round trip inside each latency sample (request → decoded motion back). */
  roundTrip(): LatencySummary | undefined;
  /** Slider → the direct encode's picture, for knob positions first shown as a cut (spiht). */
  exactLatency(): LatencySummary | undefined;
  /**
   * The floor under every latency sample: ms from handing the viewer a decoded motion (the one
   * it shows, so no codec work at all) to the end of the first render showing it.
   */
  pictureFloorMs(): Promise<number>;
}

declare global {
  interface Window {
    __playground?: PlaygroundTestHook;
  }
}

export function exposeTestHook(view: ComparisonView, session: Pick<KnobSession, 'latency' | 'roundTrip' | 'exactLatency'>): void {
  if (!import.meta.env.DEV) return;
  window.__playground = {
    clockFrame: () => view.currentFrame(),
    latency: () => session.latency.summary(),
    roundTrip: () => session.roundTrip.summary(),
    exactLatency: () => session.exactLatency.summary(),
    pictureFloorMs: async () => {
      const motion = view.decoded?.currentMotion;
      if (motion === undefined) return Number.NaN;
      const started = performance.now();
      return (await view.replaceDecoded(motion)) - started;
    },
    characters: () =>
      (['original', 'decoded'] as const).flatMap((role) => {
        const character = view[role];
        if (character === undefined) return [];
        const motion = character.currentMotion;
        const at = character.frame * motion.jointCount * 3;
        return [
          {
            role,
            frame: character.frame,
            bonesCm: [...character.jointPositionsCm()],
            expectedCm: [...motion.positionsCm.subarray(at, at + motion.jointCount * 3)],
          },
        ];
      }),
  };
}

/**
 * What every playground panel receives: the clip on screen. The page keeps a list of panels
 * and tells each one the same three things — a new clip, a new size, the end — so adding a
 * panel is one entry in that list, not new wiring.
 */
import type { BlendTransition, SkeletonMotion } from '../codec/codec-protocol.ts';
import type { RiggedMotion } from '../viewer/motion-animation.ts';

/** The clip on screen: loaded in the worker under `key`, with the bone data the viewers need. */
export interface PlaygroundClip {
  key: string;
  name: string;
  /** The ASF an AMC clip is read with (clips sharing it share a skeleton); none for BVH. */
  skeleton?: string;
  fps: number;
  motion: PlaygroundMotion;
  /** Set when the clip is a join of clips (blend-panel.ts) rather than a pick. */
  join?: { transition: BlendTransition; summary: string };
}

export interface Panel {
  /** The clip on screen changed (`undefined`: none); what the panel showed of the last one goes. */
  setClip(clip: PlaygroundClip | undefined): void;
  /** The window changed size: charts and canvases follow. */
  resize(): void;
  dispose(): void;
}

/** What the viewer draws, with the crate's summary of the clip (unit, rest height, warning). */
export type PlaygroundMotion = RiggedMotion & Pick<SkeletonMotion, 'info'>;

/** A motion the worker sent with bone data (every request the playground makes asks for it). */
export function asRigged(motion: SkeletonMotion): PlaygroundMotion {
  if (motion.rig === undefined) throw new Error('the codec worker sent a motion without bone data');
  return { ...motion, rig: motion.rig };
}

/**
 * Keeps visible only the inputs of `select`'s row marked `data-<key>="<the select's value>"`
 * (the settings of the chosen kind), now and on every change.
 */
export function showInputsOfChoice(select: HTMLSelectElement, key: string): void {
  const show = () => {
    for (const element of select.parentElement!.querySelectorAll<HTMLElement>(`[data-${key}]`)) element.hidden = element.dataset[key] !== select.value;
  };
  select.addEventListener('change', show);
  show();
}

/**
 * A panel that renders a second scene of the clip (crowd, streaming): started by its button,
 * stopped when its section closes, the clip changes or it is disposed, since a second scene
 * costs as much as the first.
 */
export abstract class ScenePanel implements Panel {
  protected clip: PlaygroundClip | undefined;

  constructor(
    section: HTMLDetailsElement,
    private readonly startButton: HTMLButtonElement,
  ) {
    startButton.addEventListener('click', () => this.start());
    section.addEventListener('toggle', () => {
      if (!section.open) this.stop();
    });
  }

  setClip(clip: PlaygroundClip | undefined): void {
    this.clip = clip;
    this.startButton.disabled = clip === undefined;
    this.stop();
  }

  dispose(): void {
    this.stop();
  }

  abstract resize(): void;
  protected abstract start(): void;
  protected abstract stop(): void;
}

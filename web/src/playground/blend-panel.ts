/**
 * The join panel (thesis ch. 4): the current clip, a SLERP transition at the two clips' most
 * similar frames (eq. 4.3 distance map; `blendClips` in the worker), then another clip — or
 * the clip itself, a loop. The joined clip becomes the playground's clip, so it is coded,
 * viewed and exported like any loaded one; the scrubber marks its transition frames.
 */
import type { CodecClient } from '../codec/codec-client.ts';
import type { BlendAnswer, BlendTransition, SkeletonMotion } from '../codec/codec-protocol.ts';
import type { CodecDescription } from '../codec/wasm-codec.ts';
import type { LibraryClip } from '../library/clip-library.ts';
import type { BusyIndicator } from './busy-indicator.ts';
import type { KnobSession } from './knob-session.ts';
import type { PlaygroundElements } from './page-elements.ts';
import { asRigged, type Panel, type PlaygroundClip } from './panel.ts';

/** What a join needs of the session: a join gives way to a clip picked after Join was pressed. */
export type JoinHost = Pick<KnobSession, 'now' | 'clipStillWanted' | 'showJoined'>;

/** The thesis blends over about a quarter of a segment: a quarter of `primitives`' `max_segment`. */
export function defaultTransitionFrames(codecs: readonly CodecDescription[]): number | undefined {
  const segment = codecs.find((c) => c.name === 'primitives')?.params.find((p) => p.name === 'max_segment')?.default;
  return typeof segment === 'number' && segment >= 4 ? Math.round(segment / 4) : undefined;
}

/** Shows the transition frames of a `frameCount`-frame clip over the scrubber, or hides the mark. */
export function markTransition(mark: HTMLElement, transition: BlendTransition | undefined, frameCount: number): void {
  mark.hidden = transition === undefined || frameCount < 2;
  if (transition === undefined || frameCount < 2) return;
  const last = frameCount - 1;
  // The scrubber's thumb centre runs from half a thumb in to half a thumb from the end.
  const at = (frame: number) => `calc(8px + (100% - 16px) * ${frame / last})`;
  mark.style.left = at(transition.from_frame);
  mark.style.width = `calc((100% - 16px) * ${Math.max(transition.frames - 1, 1) / last})`;
  mark.dataset.fromFrame = String(transition.from_frame);
  mark.dataset.frames = String(transition.frames);
}

export class BlendPanel implements Panel {
  private current: PlaygroundClip | undefined;
  private candidates: LibraryClip[] = [];
  private joins = 0;
  private joining = false;
  /** The key of the joined clip whose summary the panel shows. */
  private shownJoin: string | undefined;
  private readonly help: string;

  constructor(
    private readonly ui: PlaygroundElements['blend'],
    private readonly client: CodecClient,
    private readonly busy: BusyIndicator,
    private readonly session: JoinHost,
    private readonly showError: (error: unknown) => void,
  ) {
    this.help = ui.summary.textContent ?? '';
    ui.join.addEventListener('click', () => void this.join());
  }

  /** Every clip the page can open (library and dropped), the candidates for "then". */
  setCandidates(candidates: LibraryClip[]): void {
    this.candidates = candidates;
    this.fillThen();
  }

  setDefaultFrames(codecs: readonly CodecDescription[]): void {
    const frames = defaultTransitionFrames(codecs);
    if (frames !== undefined) this.ui.frames.value = String(frames);
  }

  /** The clip a join starts from; a joined clip's transition is marked over the scrubber. */
  setClip(current: PlaygroundClip | undefined): void {
    // Another clip's join summary or refusal no longer applies.
    if (current?.key !== this.current?.key && current?.key !== this.shownJoin) this.ui.summary.textContent = this.help;
    this.current = current;
    markTransition(this.ui.mark, current?.join?.transition, current?.motion.frameCount ?? 0);
    this.fillThen();
  }

  /** The panel has no canvas or chart. */
  resize(): void {}

  dispose(): void {}

  /**
   * Fills "then" for the current clip. Another clip picked there stays picked; the loop stays
   * the loop when the clip changes (the previous clip "itself" would otherwise silently become
   * a join with that clip).
   */
  private fillThen(): void {
    const { then } = this.ui;
    const previous = then.selectedIndex > 0 ? then.value : undefined;
    const current = this.current;
    then.replaceChildren();
    if (current !== undefined) {
      then.append(new Option(`${current.name} itself (loop)`, current.key));
      const others = this.candidates.filter((c) => c.key !== current.key);
      const same = others.filter((c) => current.skeleton !== undefined && c.skeleton === current.skeleton);
      const rest = others.filter((c) => !same.includes(c));
      this.addGroup(same, `Same skeleton (${current.skeleton?.split('/').pop() ?? ''})`);
      this.addGroup(rest, 'Other clips (joined only if the joints match)');
      if (previous !== undefined && [...then.options].some((o) => o.value === previous)) then.value = previous;
    }
    then.disabled = current === undefined;
    this.ui.join.disabled = current === undefined || this.joining;
  }

  private addGroup(clips: LibraryClip[], label: string): void {
    if (clips.length === 0) return;
    const group = document.createElement('optgroup');
    group.label = label;
    group.append(...clips.map((c) => new Option(c.label, c.key)));
    this.ui.then.append(group);
  }

  private async join(): Promise<void> {
    const current = this.current;
    if (current === undefined || this.joining) return;
    const frames = Number(this.ui.frames.value);
    if (!Number.isInteger(frames) || frames < 1) {
      this.fail(new Error(`Transition frames must be a whole number of at least 1 (not "${this.ui.frames.value}").`));
      return;
    }
    const thenKey = this.ui.then.value;
    const loop = thenKey === current.key;
    const then = loop ? undefined : this.candidates.find((c) => c.key === thenKey);
    if (!loop && then === undefined) return;
    const boneWeighted = this.ui.boneWeighted.checked;
    const resultKey = `joined:${++this.joins}`;
    const pressedAt = this.session.now;
    this.joining = true;
    this.ui.join.disabled = true;
    this.ui.summary.textContent = 'Joining…';
    const started = performance.now();
    // A clip picked meanwhile makes this join unwanted: it ends quietly.
    const superseded = () => !this.session.clipStillWanted(pressedAt);
    let joined: { clip: PlaygroundClip; text: string } | undefined;
    try {
      // B is loaded into the worker under a key of its own for the join only.
      const thenLoadedKey = loop ? current.key : `join-then:${thenKey}`;
      let thenName = current.name;
      let answer: BlendAnswer;
      try {
        if (then !== undefined) {
          const source = await this.busy.track(`Reading ${then.label}…`, then.load());
          if (superseded()) return;
          const motion = await this.busy.track(`Parsing ${then.label}…`, this.client.call({ kind: 'loadClip', clipKey: thenLoadedKey, source }));
          thenName = motion.info.clip;
        }
        if (superseded()) return;
        answer = await this.busy.track(
          'Joining…',
          this.client.call({ kind: 'blend', clipKey: current.key, thenKey: thenLoadedKey, resultKey, frames, boneWeighted, rig: true }),
        );
      } finally {
        if (!loop) void this.client.call({ kind: 'releaseClip', clipKey: thenLoadedKey });
      }
      const roundTripMs = performance.now() - started;
      if (superseded()) {
        void this.client.call({ kind: 'releaseClip', clipKey: resultKey });
        return;
      }
      const name = loop ? `${current.name} loop` : `${current.name} → ${thenName}`;
      const { short: summary, long } = describeJoin(answer.transition, answer.motion, boneWeighted, loop);
      const text = `${name}: ${long}; joined in ${Math.round(roundTripMs)} ms (blendClips ${Math.round(answer.blendMs)} ms in the worker).`;
      const clip = { key: resultKey, name, skeleton: current.skeleton, fps: current.fps, motion: asRigged(answer.motion), join: { transition: answer.transition, summary } };
      joined = { clip, text };
    } catch (error) {
      if (!superseded()) this.fail(error);
    } finally {
      this.joining = false;
      this.ui.join.disabled = this.current === undefined;
    }
    if (joined === undefined) return;
    // The join is done; what follows (coding the joined clip) reports its own errors.
    this.shownJoin = joined.clip.key;
    this.ui.summary.textContent = joined.text;
    await this.session.showJoined(joined.clip, pressedAt).catch(this.showError);
  }

  private fail(error: unknown): void {
    this.ui.summary.textContent = `Could not join: ${error instanceof Error ? error.message : String(error)}`;
    this.showError(error);
  }
}

/**
 * Where the transition is: `short` for the status ("A frame 250 → B frame 60 over 8 transition
 * frames, eq. 4.3 distance 52.3 cm"), `long` for the panel (which frames of the joined clip).
 */
function describeJoin(transition: BlendTransition, motion: SkeletonMotion, boneWeighted: boolean, loop: boolean): { short: string; long: string } {
  const unitCm = motion.info.unit_cm;
  // Σ_k w_k ‖Δp_k‖ in skeleton units; bone-length weights are lengths too.
  const distance = boneWeighted
    ? `bone-weighted eq. 4.3 distance ${Math.round(transition.distance * unitCm * unitCm)} cm²`
    : `eq. 4.3 distance ${(transition.distance * unitCm).toFixed(1)} cm`;
  const short =
    `A frame ${transition.from_frame} → ${loop ? 'back to ' : ''}B frame ${transition.to_frame} ` +
    `over ${transition.frames} transition frames, ${distance}`;
  const last = transition.from_frame + transition.frames - 1;
  return { short, long: `${short} (summed over ${motion.jointCount} joints; frames ${transition.from_frame}–${last} of ${motion.frameCount} blended)` };
}

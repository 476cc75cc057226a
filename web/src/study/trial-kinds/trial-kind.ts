/**
 * What a trial kind is: how its trials are presented, which response controls they show, and
 * what an answer records and scores. One module per kind (2afc.ts, dscqs.ts, rating.ts,
 * crowd.ts) registered in index.ts; study-app.ts renders the phases and hands the trial to its
 * kind, study-session.ts asks the kind to score. Kinds reach the WebGL views only through the
 * `TrialStage` the app gives them, so these modules also load in Node (the protocol schema
 * imports their parameter schemas).
 */
import type { SkeletonMotion } from '../../codec/codec-protocol.ts';
import { button } from '../dom.ts';
import type { Protocol } from '../protocol.ts';
import type { ProcedureParams, ProcedureType } from '../protocol-schema.ts';
import type { CrowdMember } from '../stimulus-crowd-view.ts';
import type { Stimulus } from '../stimulus-preparer.ts';
import type { StudyStrings } from '../strings.ts';
import type { TrialRecord } from '../study-records.ts';
import type { TrialSpec } from '../trial-plan.ts';

/** The stage of one trial, as the app lends it to the kind's presentation. */
export interface TrialStage {
  /** Plays these motions side by side (a single one centred), in the one figure colour. */
  showFigures(motions: SkeletonMotion[]): void;
  /** Plays the crowd layout (needs `view: 'crowd'`). */
  showCrowd(members: CrowdMember[]): void;
  /** The mid-grey card over the stage. */
  grey(shown: boolean): void;
  /** The caption over the stage ('' for none). */
  label(text: string): void;
  /** How long the protocol's `presentation.loops` plays of the clip take, in ms. */
  loopMs(): number;
  /** False once the screen has moved on (an answer, an error), so a long presentation stops. */
  current(): boolean;
  /** The app's strings with the protocol's overrides. */
  strings: StudyStrings;
}

/** What a kind's controls may use of the page. */
export interface ControlsContext {
  document: Document;
  protocol: Protocol;
  /** This trial's key handler; the app removes it when the screen changes. */
  setKeys(handler: (event: KeyboardEvent) => void): void;
  /** The app's strings with the protocol's overrides (strings.ts). */
  strings: StudyStrings;
}

export interface TrialControls {
  elements: HTMLElement[];
  /** Called when the presentation has ended (at once with `&fast=1`). */
  enable(): void;
}

/** The record's columns an answer decides (study-records.ts `TrialRecord`). */
export type ResponseColumns = Pick<TrialRecord, 'response' | 'correct' | 'scoreA' | 'scoreB' | 'scoreReference' | 'scoreTest' | 'difference' | 'score'>;

/** In the record's column order, so `{ ...UNSCORED, … }` keeps the stored JSON's key order. */
export const UNSCORED: Readonly<ResponseColumns> = {
  response: '',
  correct: null,
  scoreA: null,
  scoreB: null,
  scoreReference: null,
  scoreTest: null,
  difference: null,
  score: null,
};

/** A trial kind whose answers are `R` (without the `kind` tag the registry adds). */
export interface TrialKind<R extends object> {
  /** Whether this kind runs the protocol's trials; exactly one registered kind may say yes. */
  runs(protocol: Protocol): boolean;
  /** Where the original may be, one drawn per trial (trial-plan.ts); null: it is shown as such. */
  referenceSides: readonly [string, string] | null;
  /** The `correct` values its answers can score: the session prepares the trial after each. */
  outcomes: readonly (boolean | null)[];
  /** Which view the stage needs (created before the first stimulus is ready). */
  view: 'figures' | 'crowd';
  /** Plays the stimulus; resolves when the responses may be enabled. */
  present(stage: TrialStage, trial: TrialSpec, stimulus: Stimulus, protocol: Protocol): Promise<void>;
  /** Builds the response controls disabled; `submit` records an answer. */
  controls(ctx: ControlsContext, trial: TrialSpec, submit: (response: R) => void): TrialControls;
  /** The record's response and score columns for an answer (`correct` steps adaptive tracks). */
  score(trial: TrialSpec, response: R): ResponseColumns;
}

/** Response buttons that start disabled and are enabled together when the presentation ends. */
export class ResponseButtons {
  private readonly buttons: HTMLButtonElement[] = [];

  constructor(private readonly document: Document) {}

  add(label: string, testId: string, onClick: () => void): HTMLButtonElement {
    const b = button(this.document, label, testId, onClick);
    b.disabled = true;
    this.buttons.push(b);
    return b;
  }

  enable(): void {
    for (const b of this.buttons) b.disabled = false;
  }
}

/**
 * The protocol's procedure params as that procedure's schema types them. validateProtocol
 * checked them against the schema of `procedure.type`; this checks the type is the one asked for.
 */
export function procedureParams<T extends ProcedureType>(protocol: Protocol, type: T): ProcedureParams<T> {
  if (protocol.procedure.type !== type) throw new Error(`${protocol.id}: the procedure is "${protocol.procedure.type}", not "${type}"`);
  return protocol.procedure.params as ProcedureParams<T>;
}

export function wait(ms: number): Promise<void> {
  return new Promise((resolve) => setTimeout(resolve, ms));
}

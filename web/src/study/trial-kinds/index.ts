/**
 * The trial kinds, looked up by name. A new kind is its own module (see trial-kind.ts and
 * README "How to add a trial kind") plus one line in `KINDS`; the answer types, the kind
 * names and the lookups below follow from that table.
 */
import type { Protocol } from '../protocol.ts';
import type { TrialSpec } from '../trial-plan.ts';
import { twoAfc } from './2afc.ts';
import { crowd } from './crowd.ts';
import { dscqs } from './dscqs.ts';
import { rating } from './rating.ts';
import type { ControlsContext, ResponseColumns, TrialControls, TrialKind } from './trial-kind.ts';

const KINDS = {
  '2afc': twoAfc,
  dscqs,
  rating,
  crowd,
};

export type TrialKindName = keyof typeof KINDS;
type ResponseOf<K extends TrialKindName> = (typeof KINDS)[K] extends TrialKind<infer R extends object> ? R : never;

/** The table with each kind's answer type spelled out, so a lookup by a generic name stays typed. */
const TRIAL_KINDS: { [K in TrialKindName]: TrialKind<ResponseOf<K>> } = KINDS;

/** An answer as the session takes it: the kind that asked, and that kind's response. */
export type TrialResponse<K extends TrialKindName = TrialKindName> = { [P in K]: { kind: P } & ResponseOf<P> }[K];

export function trialKind<K extends TrialKindName>(name: K): TrialKind<ResponseOf<K>> {
  return TRIAL_KINDS[name];
}

/** The kind that runs this protocol's trials. */
export function kindOf(protocol: Protocol): TrialKindName {
  const names = (Object.keys(TRIAL_KINDS) as TrialKindName[]).filter((name) => TRIAL_KINDS[name].runs(protocol));
  if (names.length !== 1) {
    const which = names.length === 0 ? 'no trial kind runs' : `trial kinds ${names.join(', ')} all run`;
    throw new Error(`${protocol.id}: ${which} procedure "${protocol.procedure.type}" with layout "${protocol.presentation.layout}"`);
  }
  return names[0];
}

/** Builds the trial's controls; their answers reach `submit` tagged with the trial's kind. */
export function trialControls<K extends TrialKindName>(
  kind: K,
  ctx: ControlsContext,
  trial: TrialSpec,
  submit: (response: TrialResponse<K>) => void,
): TrialControls {
  return trialKind(kind).controls(ctx, trial, (response) => submit({ kind, ...response }));
}

/** The record's response and score columns for an answer to `trial`. */
export function scoreAnswer<K extends TrialKindName>(trial: TrialSpec, response: TrialResponse<K>): ResponseColumns {
  if (response.kind !== trial.kind) throw new Error(`trial ${trial.id} is ${trial.kind}, the answer is ${response.kind}`);
  return trialKind(response.kind).score(trial, response);
}

/**
 * Protocol files: their TypeScript shape, validation (Ajv against protocol-schema.ts, then the
 * cross-references a schema cannot express), and the hash stored with every result.
 */
import Ajv, { type ErrorObject } from 'ajv';
import { sha256Hex } from '../site/sha256.ts';
import { protocolSchema, type ProcedureParams, type ProcedureType } from './protocol-schema.ts';
import { MAX_ALL_ORDERS_PARTS, withOverrides, type Conditions, type Parts } from './conditions.ts';
import type { EnvironmentRequirements } from './environment.ts';
import type { StaircaseParams } from './staircase.ts';
import { placeholderMismatches, type StringKey } from './strings.ts';

export interface Page {
  title: string;
  paragraphs: string[];
}

export interface StimulusClip {
  id: string;
  file: string;
  label?: string;
}

export type CodecParamValues = Record<string, number | string>;

export interface RatingCase {
  id: string;
  clip: string;
  level: number;
  params?: CodecParamValues;
  condition?: string;
  method?: string;
  crowd?: { level: number; distanceM: number; offsetM?: number }[];
}

export interface Protocol {
  id: string;
  title: string;
  version: number;
  description?: string;
  source?: string;
  seed: string;
  consent: Page & { acceptLabel: string };
  instructions: Page[];
  stimuli: { clips: StimulusClip[]; codec: string; knob: string; params?: CodecParamValues; knobFromLevel?: { scale: number; offset: number };
    /** Training clips (library ids) of the primitive database; see the schema. */
    primitiveDatabase?: { training: string[] };
  };
  procedure: {
    type: ProcedureType;
    /** As the schema of `type` describes them; `procedureParams` (trial-kinds) reads them typed. */
    params: ProcedureParams<ProcedureType>;
    tracks?: { id: string; clip: string }[];
    interleave?: 'alternate' | 'random';
    cases?: RatingCase[];
    repeat?: string[];
    runs?: { id: string; question: string; instructions?: Page }[];
    order?: 'shuffle' | 'fixed';
  };
  training?: { feedback?: boolean; trials: { clip: string; level: number; label?: string }[] };
  presentation: {
    layout: 'side-by-side' | 'sequential' | 'crowd';
    question: string;
    loops?: number;
    leftLabel?: string;
    rightLabel?: string;
    /** The figure's size on screen; see the schema. */
    figureHeight?: { value: number; unit: 'px' | 'cm' | 'deg'; viewingDistanceCm?: number };
  };
  catchTrials?: { everyTrials: number; level: number };
  breaks?: { everyTrials: number; message?: string };
  debrief?: Page;
  completion: {
    message: string;
    redirectUrl?: string;
  };
  /** The results receiver; see the schema. */
  upload?: { url: string };
  recruitment?: { params?: string[] };
  /** What the participant's machine must offer (environment.ts); checked before consent. */
  environment?: EnvironmentRequirements;
  /** Overrides of the app's own strings (strings.ts). */
  strings?: Partial<Record<StringKey, string>>;
  /** Between-subject conditions (conditions.ts). */
  conditions?: Conditions;
  /** Within-subject parts in a counterbalanced order (conditions.ts). */
  parts?: Parts;
  /** Exclusion rules declared before data collection (analysis/exclusion-rules.ts). */
  exclusion?: import('../analysis/exclusion-rules.ts').ExclusionSpec;
}

export type ValidationResult = { ok: true; protocol: Protocol } | { ok: false; errors: string[] };

let compiled: ReturnType<Ajv['compile']> | undefined;
function validator(): ReturnType<Ajv['compile']> {
  // useDefaults fills declared parameter defaults, so procedures see complete params.
  compiled ??= new Ajv({ allErrors: true, useDefaults: true, strict: false }).compile(protocolSchema());
  return compiled;
}

/** One readable line per problem, naming the field, e.g. `procedure.params.nDown: must be integer`. */
function describe(error: ErrorObject): string | null {
  if (error.keyword === 'if') return null; // the failing `then` branch says what is wrong
  const field = error.instancePath === '' ? '(protocol)' : error.instancePath.slice(1).replace(/\//g, '.');
  const p = error.params as Record<string, unknown>;
  if (error.keyword === 'required') return `${field}: missing required field "${String(p.missingProperty)}"`;
  if (error.keyword === 'additionalProperties') return `${field}: unknown field "${String(p.additionalProperty)}"`;
  if (error.keyword === 'enum') return `${field}: must be one of ${(p.allowedValues as unknown[]).map((v) => JSON.stringify(v)).join(', ')}`;
  return `${field}: ${error.message ?? error.keyword}`;
}

/** Validates a parsed protocol file; the returned protocol has the schema defaults filled in. */
export function validateProtocol(input: unknown): ValidationResult {
  const copy: unknown = structuredClone(input);
  const validate = validator();
  if (!validate(copy)) {
    const errors = [...new Set((validate.errors ?? []).map(describe).filter((e): e is string => e !== null))];
    return { ok: false, errors };
  }
  const protocol = copy as Protocol;
  const errors = crossReferenceErrors(protocol);
  return errors.length > 0 ? { ok: false, errors } : { ok: true, protocol };
}

function crossReferenceErrors(protocol: Protocol): string[] {
  const errors: string[] = [];
  const clips = new Set(protocol.stimuli.clips.map((c) => c.id));
  const unique = (ids: string[], field: string) => {
    const seen = new Set<string>();
    ids.forEach((value, i) => {
      if (seen.has(value)) errors.push(`${field}.${i}.id: duplicate id "${value}"`);
      seen.add(value);
    });
  };
  unique(protocol.stimuli.clips.map((c) => c.id), 'stimuli.clips');
  const { procedure } = protocol;
  procedure.tracks?.forEach((t, i) => {
    if (!clips.has(t.clip)) errors.push(`procedure.tracks.${i}.clip: no clip "${t.clip}" in stimuli.clips`);
  });
  if (procedure.tracks) unique(procedure.tracks.map((t) => t.id), 'procedure.tracks');
  procedure.cases?.forEach((c, i) => {
    if (!clips.has(c.clip)) errors.push(`procedure.cases.${i}.clip: no clip "${c.clip}" in stimuli.clips`);
  });
  if (procedure.cases) unique(procedure.cases.map((c) => c.id), 'procedure.cases');
  const caseIds = new Set(procedure.cases?.map((c) => c.id) ?? []);
  procedure.repeat?.forEach((id, i) => {
    if (!caseIds.has(id)) errors.push(`procedure.repeat.${i}: no case "${id}" in procedure.cases`);
  });
  protocol.training?.trials.forEach((t, i) => {
    if (!clips.has(t.clip)) errors.push(`training.trials.${i}.clip: no clip "${t.clip}" in stimuli.clips`);
  });
  errors.push(...placeholderMismatches(protocol.strings ?? {}));
  const groups = protocol.conditions?.groups ?? [];
  unique(groups.map((g) => g.id), 'conditions.groups');
  groups.forEach((group, i) => {
    // Each group must make a valid protocol of its own; its problems are named under the group.
    const result = validateProtocol(withOverrides(protocol, group.id));
    if (!result.ok) errors.push(...result.errors.map((e) => `conditions.groups.${i} (${group.id}) → ${e}`));
  });
  const parts = protocol.parts?.items ?? [];
  if (protocol.conditions !== undefined && protocol.parts !== undefined) errors.push('parts: a protocol has conditions or parts, not both');
  else {
    unique(parts.map((p) => p.id), 'parts.items');
    if (protocol.parts?.order === 'all-orders' && parts.length > MAX_ALL_ORDERS_PARTS) {
      errors.push(`parts.order: all-orders takes at most ${MAX_ALL_ORDERS_PARTS} parts (${parts.length} have ${factorial(parts.length)} orders); use latin-square`);
    }
    const order = parts.map((p) => p.id).join('>');
    parts.forEach((part, i) => {
      const result = validateProtocol(withOverrides(protocol, order, i));
      if (!result.ok) errors.push(...result.errors.map((e) => `parts.items.${i} (${part.id}) → ${e}`));
    });
  }
  const height = protocol.presentation.figureHeight;
  if (height?.unit === 'deg' && height.viewingDistanceCm === undefined) errors.push('presentation.figureHeight.viewingDistanceCm: needed for a height in degrees');
  const hz = protocol.environment?.refreshHz;
  if (hz !== undefined && hz.min > hz.max) errors.push('environment.refreshHz.min: must not exceed max');
  if (procedure.type === 'staircase') {
    const p = procedure.params as StaircaseParams;
    if (p.minVal > p.maxVal) errors.push('procedure.params.minVal: must not exceed maxVal');
    if (p.stopReversals === 0 && p.stopTrials === 0) errors.push('procedure.params.stopReversals: set stopReversals or stopTrials');
    if (p.stepType !== 'lin' && !(p.startVal > 0)) errors.push('procedure.params.startVal: log/dB steps need a positive start');
  }
  return errors;
}

/** Keys sorted at every level, so formatting and key order do not change the hash. */
export function canonicalJson(value: unknown): string {
  if (Array.isArray(value)) return `[${value.map(canonicalJson).join(',')}]`;
  if (value !== null && typeof value === 'object') {
    const entries = Object.entries(value as Record<string, unknown>).sort(([a], [b]) => (a < b ? -1 : a > b ? 1 : 0));
    return `{${entries.map(([k, v]) => `${JSON.stringify(k)}:${canonicalJson(v)}`).join(',')}}`;
  }
  return JSON.stringify(value);
}

/** SHA-256 (hex) of the canonical JSON of the file as written (before defaults are filled). */
export async function protocolHash(raw: unknown): Promise<string> {
  return sha256Hex(new TextEncoder().encode(canonicalJson(raw)));
}

function factorial(n: number): number {
  return n <= 1 ? 1 : n * factorial(n - 1);
}

/**
 * The protocol as condition group `condition` runs it (for parts: part `partIndex` of the
 * order `condition`), defaults filled; validateProtocol checked every group and part already.
 */
export function protocolForCondition(protocol: Protocol, condition: string, partIndex = 0): Protocol {
  const result = validateProtocol(withOverrides(protocol, condition, partIndex));
  if (!result.ok) throw new Error(`${protocol.id}, condition ${condition}: ${result.errors.join('; ')}`);
  return result.protocol;
}

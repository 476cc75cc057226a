/**
 * Between-subject conditions and within-subject parts. A protocol's `conditions` block names
 * groups, each a set of overrides of the protocol (codec params, the tracks or cases that pick
 * clips from the shared clip list, procedure params, training, catch trials), and how a
 * participant is put in one. A `parts` block instead runs every part (the same kind of
 * overrides) for each participant, one after the other under one consent and one completion,
 * in an order counterbalanced across participants (all orders, or a Williams Latin square):
 * the orders are then the groups assignment chooses between.
 *
 * `balanced` asks the self-hosted receiver (`POST api/assign`: the group with the fewest
 * started-and-not-abandoned sessions) or, inside JATOS, the batch session (jatos.ts); without
 * either a hash of the participant id stands in, deterministic so a reload or a second
 * browser gets the same group. `random` draws once per session. Which method decided is on
 * every trial record (`assignment`), beside the group (`assignedCondition`).
 *
 * The clip list, codec and knob are shared by every group, so one download serves them all.
 */
import type { Protocol } from './protocol.ts';
import { rngFor } from './random.ts';
import type { SchemaType } from './schema-type.ts';

const id = { type: 'string', pattern: '^[A-Za-z0-9_.-]+$', minLength: 1, maxLength: 64 } as const;

/** What a group or a part may change: merged into the protocol, objects field by field, arrays replaced whole. */
const OVERRIDES_SCHEMA = {
  type: 'object',
  additionalProperties: false,
  description: 'Merged into the protocol: objects field by field, arrays replaced whole.',
  properties: {
    stimuli: {
      type: 'object',
      additionalProperties: false,
      properties: { params: { type: 'object' }, knobFromLevel: { type: 'object' } },
    },
    procedure: {
      type: 'object',
      additionalProperties: false,
      properties: { params: { type: 'object' }, tracks: { type: 'array' }, cases: { type: 'array' }, repeat: { type: 'array' } },
    },
    training: { type: 'object' },
    catchTrials: { type: 'object' },
  },
} as const;

/** A condition group or a part: its id, a label for the results, and its overrides. */
const VARIANT_SCHEMA = {
  type: 'object',
  additionalProperties: false,
  required: ['id', 'overrides'],
  properties: { id, label: { type: 'string', maxLength: 200 }, overrides: OVERRIDES_SCHEMA },
} as const;

const ASSIGNMENT_PROPERTIES = {
  assignment: { enum: ['balanced', 'random'], default: 'balanced' },
  abandonAfterMinutes: {
    type: 'number',
    minimum: 1,
    default: 120,
    description: 'balanced: a session that sent nothing for this long and did not finish frees its slot.',
  },
} as const;

export const CONDITIONS_SCHEMA = {
  type: 'object',
  additionalProperties: false,
  required: ['groups'],
  description: 'Between-subject conditions (README "Conditions"): each participant runs the protocol with one group\'s overrides.',
  properties: {
    ...ASSIGNMENT_PROPERTIES,
    groups: {
      type: 'array',
      minItems: 2,
      maxItems: 64,
      items: VARIANT_SCHEMA,
    },
  },
} as const;

export const PARTS_SCHEMA = {
  type: 'object',
  additionalProperties: false,
  required: ['items'],
  description: 'Within-subject parts (README "Parts"): every participant runs every part, in a counterbalanced order.',
  properties: {
    ...ASSIGNMENT_PROPERTIES,
    order: { enum: ['all-orders', 'latin-square'], default: 'all-orders', description: 'all-orders: every permutation (up to 4 parts); latin-square: a Williams design (each part in each position, and after each other part, equally often).' },
    message: { type: 'string', maxLength: 4000, description: 'Shown between parts.' },
    items: {
      type: 'array',
      minItems: 2,
      maxItems: 8,
      items: VARIANT_SCHEMA,
    },
  },
} as const;

/** The most parts `all-orders` accepts: 4! = 24 orders to balance. */
export const MAX_ALL_ORDERS_PARTS = 4;

export type Conditions = SchemaType<typeof CONDITIONS_SCHEMA>;
export type Parts = SchemaType<typeof PARTS_SCHEMA>;
export type AssignmentMethod = 'balanced' | 'hash' | 'random';

/** The group a session runs and who decided it. */
export interface Assignment {
  condition: string;
  method: AssignmentMethod;
}

/** Objects merged key by key, anything else (arrays included) replaced. */
export function mergeOverrides<T>(base: T, overrides: unknown): T {
  if (!isObject(base) || !isObject(overrides)) return structuredClone(overrides) as T;
  const out: Record<string, unknown> = { ...base };
  for (const [key, value] of Object.entries(overrides)) out[key] = key in out ? mergeOverrides(out[key], value) : structuredClone(value);
  return out as T;
}

function isObject(value: unknown): value is Record<string, unknown> {
  return value !== null && typeof value === 'object' && !Array.isArray(value);
}

/** The groups a participant is assigned between: the conditions, or the orders of the parts (`a>b>c`); null without either. */
export function assignmentGroups(protocol: Protocol): { groups: string[]; assignment: 'balanced' | 'random'; abandonAfterMinutes: number } | null {
  const { conditions, parts } = protocol;
  if (conditions !== undefined) return { groups: conditions.groups.map((g) => g.id), assignment: conditions.assignment, abandonAfterMinutes: conditions.abandonAfterMinutes };
  if (parts !== undefined) return { groups: partOrders(parts).map((o) => o.join('>')), assignment: parts.assignment, abandonAfterMinutes: parts.abandonAfterMinutes };
  return null;
}

/** Every order of the parts, or the rows of a Williams Latin square (2n rows for an odd n). */
export function partOrders(parts: Parts): string[][] {
  const ids = parts.items.map((p) => p.id);
  if (parts.order === 'all-orders') return permutations(ids);
  const n = ids.length;
  // Williams: row r is r, r+1, r−1, r+2, r−2, … (mod n); an odd n adds the rows reversed.
  const rows = Array.from({ length: n }, (_, r) => Array.from({ length: n }, (_, k) => ids[(r + (k % 2 === 1 ? (k + 1) / 2 : n - k / 2)) % n]));
  return n % 2 === 0 ? rows : [...rows, ...rows.map((row) => [...row].reverse())];
}

function permutations(ids: readonly string[]): string[][] {
  if (ids.length <= 1) return [[...ids]];
  return ids.flatMap((first, i) => permutations([...ids.slice(0, i), ...ids.slice(i + 1)]).map((rest) => [first, ...rest]));
}

/**
 * The protocol as a session runs it (without its `conditions` or `parts` block): group
 * `condition`'s overrides, or, for parts, the overrides of part `partIndex` of the order
 * `condition`; parts after the first skip the training. The caller validates it.
 */
export function withOverrides(protocol: Protocol, condition: string, partIndex = 0): Protocol {
  const { conditions, parts, ...rest } = protocol;
  if (conditions !== undefined) {
    const group = conditions.groups.find((g) => g.id === condition);
    if (group === undefined) throw new Error(`${protocol.id}: no condition "${condition}" in conditions.groups`);
    return mergeOverrides(rest as Protocol, group.overrides);
  }
  const partId = condition.split('>')[partIndex];
  const part = parts?.items.find((p) => p.id === partId);
  if (part === undefined) throw new Error(`${protocol.id}: no part ${partIndex + 1} in the order "${condition}"`);
  const merged = mergeOverrides(rest as Protocol, part.overrides);
  if (partIndex > 0) delete merged.training;
  return merged;
}

/** The stand-in for a balancing server: the participant id's own group, the same on every device. */
export function hashAssignment(protocol: Protocol, participant: string): Assignment {
  const { groups } = assignmentGroups(protocol)!;
  const index = Math.floor(rngFor(protocol.seed, participant, 'condition')() * groups.length);
  return { condition: groups[index], method: 'hash' };
}

export function randomAssignment(protocol: Protocol): Assignment {
  const { groups } = assignmentGroups(protocol)!;
  return { condition: groups[Math.floor(Math.random() * groups.length)], method: 'random' };
}

/**
 * The balanced choice, given how many live sessions each group has: the fewest, ties to the
 * group declared first, so assignment fills the groups in turn.
 */
export function balancedChoice(groups: readonly string[], live: ReadonlyMap<string, number>): string {
  let best = groups[0];
  for (const group of groups) if ((live.get(group) ?? 0) < (live.get(best) ?? 0)) best = group;
  return best;
}

/**
 * Between-subject conditions: a protocol's `conditions` block names groups, each a set of
 * overrides of the protocol (codec params, the tracks or cases that pick clips from the
 * shared clip list, procedure params, training, catch trials), and how a participant is put in
 * one. `balanced` asks the self-hosted receiver (`POST api/assign`: the group with the fewest
 * started-and-not-abandoned sessions); without one a hash of the participant id stands in,
 * deterministic so a reload or a second browser gets the same group. `random` draws once per
 * session. Which method decided is on every trial record (`assignment`), beside the group
 * (`assignedCondition`).
 *
 * The clip list, codec and knob are shared by every group, so one download serves them all.
 */
import type { Protocol } from './protocol.ts';
import { rngFor } from './random.ts';
import type { SchemaType } from './schema-type.ts';

const id = { type: 'string', pattern: '^[A-Za-z0-9_.-]+$', minLength: 1, maxLength: 64 } as const;

export const CONDITIONS_SCHEMA = {
  type: 'object',
  additionalProperties: false,
  required: ['groups'],
  description: 'Between-subject conditions (README "Conditions"): each participant runs the protocol with one group\'s overrides.',
  properties: {
    assignment: { enum: ['balanced', 'random'], default: 'balanced' },
    abandonAfterMinutes: {
      type: 'number',
      minimum: 1,
      default: 120,
      description: 'balanced: a session that sent nothing for this long and did not finish frees its slot.',
    },
    groups: {
      type: 'array',
      minItems: 2,
      maxItems: 64,
      items: {
        type: 'object',
        additionalProperties: false,
        required: ['id', 'overrides'],
        properties: {
          id,
          label: { type: 'string', maxLength: 200 },
          overrides: {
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
          },
        },
      },
    },
  },
} as const;

export type Conditions = SchemaType<typeof CONDITIONS_SCHEMA>;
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

/** The protocol as group `condition` runs it (without its `conditions` block); the caller validates it. */
export function withOverrides(protocol: Protocol, condition: string): Protocol {
  const group = protocol.conditions?.groups.find((g) => g.id === condition);
  if (group === undefined) throw new Error(`${protocol.id}: no condition "${condition}" in conditions.groups`);
  const { conditions: _dropped, ...rest } = protocol;
  void _dropped;
  return mergeOverrides(rest as Protocol, group.overrides);
}

/** The stand-in for a balancing server: the participant id's own group, the same on every device. */
export function hashAssignment(protocol: Protocol, participant: string): Assignment {
  const groups = protocol.conditions!.groups;
  const index = Math.floor(rngFor(protocol.seed, participant, 'condition')() * groups.length);
  return { condition: groups[index].id, method: 'hash' };
}

export function randomAssignment(protocol: Protocol): Assignment {
  const groups = protocol.conditions!.groups;
  return { condition: groups[Math.floor(Math.random() * groups.length)].id, method: 'random' };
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

/**
 * Exclusion rules a protocol declares before data collection (its `exclusion` block), and
 * their evaluation on the trial records of that protocol. Each rule gives, per participant
 * (session), a verdict with the measured value it was judged on, so the results page can
 * list every excluded participant with the rule and the number that excluded them. A rule
 * whose data are absent (no catch trials, no `fullscreenExits` column, no refresh rate) is
 * skipped with the reason rather than passing or failing silently.
 */
import type { Protocol } from '../study/protocol.ts';
import type { SchemaType } from '../study/schema-type.ts';
import type { TrialRecord } from '../study/study-records.ts';
import { differenceScores, groupBy, screenObservers } from './dscqs-analysis.ts';
import { median } from './statistics.ts';

const reason = { type: 'string', maxLength: 2000, description: 'Why the rule is there (shown with its exclusions).' } as const;

/**
 * One rule kind's schema: its `kind`, its parameters (`required` of them needed) and the
 * optional `reason`, written once so each kind below is only its parameters.
 */
function ruleSchema<const K extends string, const R extends readonly string[], const P extends Record<string, unknown>>(kind: K, required: R, params: P) {
  return {
    type: 'object',
    additionalProperties: false,
    required: ['kind', ...required] as ['kind', ...R],
    properties: { kind: { enum: [kind] as [K] }, ...params, reason } as { kind: { enum: [K] } } & P & { reason: typeof reason },
  } as const;
}

const CATCH_ACCURACY = ruleSchema('catch-accuracy', ['below'], {
  below: { type: 'number', minimum: 0, maximum: 1, description: 'Exclude a participant whose fraction of correct catch trials is below this.' },
  minCatchTrials: { type: 'integer', minimum: 1, default: 1, description: 'Fewer catch trials than this: the rule is skipped for that participant.' },
});

/** ITU-R BT.500-14 Annex 1 §2.3.1; the defaults are the Recommendation's. */
const BT500_SCREENING = ruleSchema('bt500-screening', [], {
  outlierFraction: { type: 'number', minimum: 0, maximum: 1, default: 0.05, description: 'Reject when (P + Q) / scores exceeds this …' },
  asymmetry: { type: 'number', minimum: 0, maximum: 1, default: 0.3, description: '… and |P − Q| / (P + Q) is below this.' },
});

const FULLSCREEN_EXITS = ruleSchema('fullscreen-exits', ['above'], {
  above: { type: 'integer', minimum: 0, description: 'Exclude a participant who left fullscreen more than this many times (sum of the trials\' `fullscreenExits`).' },
});

const REFRESH_RATE = ruleSchema('refresh-rate', ['minHz', 'maxHz'], {
  minHz: { type: 'number', minimum: 0, description: 'Exclude when the median of the trials\' `refreshHz` is below this …' },
  maxHz: { type: 'number', minimum: 0, description: '… or above this.' },
});

const MIN_TEST_TRIALS = ruleSchema('min-test-trials', ['min'], {
  min: { type: 'integer', minimum: 1, description: 'Exclude a participant with fewer answered test trials (drop-outs).' },
});

const RULE_SCHEMAS = [CATCH_ACCURACY, BT500_SCREENING, FULLSCREEN_EXITS, REFRESH_RATE, MIN_TEST_TRIALS] as const;

export type ExclusionRule = SchemaType<(typeof RULE_SCHEMAS)[number]>;
export type RuleKind = ExclusionRule['kind'];

/** The protocol's `exclusion` property (protocol-schema.ts). */
export const EXCLUSION_SCHEMA = {
  type: 'object',
  additionalProperties: false,
  required: ['rules'],
  description: 'Exclusion rules declared before data collection; the results page applies them and shows every analysis with and without the excluded participants.',
  properties: {
    rules: {
      type: 'array',
      minItems: 1,
      items: {
        type: 'object',
        required: ['kind'],
        properties: { kind: { enum: RULE_SCHEMAS.map((s) => s.properties.kind.enum[0]) } },
        // Same pattern as the procedure params: the failing `then` names the wrong field.
        allOf: RULE_SCHEMAS.map((schema) => ({ if: { properties: { kind: { const: schema.properties.kind.enum[0] } } }, then: schema })),
      },
    },
  },
} as const;

export interface ExclusionSpec {
  rules: ExclusionRule[];
}

export function declaredExclusion(protocol: Protocol): ExclusionSpec | null {
  return protocol.exclusion ?? null;
}

export function ruleLabel(rule: ExclusionRule): string {
  switch (rule.kind) {
    case 'catch-accuracy': return `catch-trial accuracy below ${rule.below}`;
    case 'bt500-screening': return 'BT.500 observer screening';
    case 'fullscreen-exits': return `more than ${rule.above} fullscreen exits`;
    case 'refresh-rate': return `refresh rate outside ${rule.minHz}–${rule.maxHz} Hz`;
    case 'min-test-trials': return `fewer than ${rule.min} test trials`;
  }
}

export interface RuleOutcome {
  rule: ExclusionRule;
  label: string;
  verdict: 'exclude' | 'keep' | 'skip';
  /** What the rule measured (accuracy, outlier fraction, exits, median Hz, trials); null when skipped. */
  value: number | null;
  detail: string;
}

export interface ParticipantVerdict {
  sessionKey: string;
  participant: string;
  outcomes: RuleOutcome[];
  excluded: boolean;
}

export interface ExclusionReport {
  participants: ParticipantVerdict[];
  /** Session keys of the excluded participants. */
  excluded: Set<string>;
}

type Judge = (list: TrialRecord[]) => Omit<RuleOutcome, 'rule' | 'label'>;
const skip = (detail: string) => ({ verdict: 'skip' as const, value: null, detail });

function catchAccuracy(rule: SchemaType<typeof CATCH_ACCURACY>): Judge {
  return (list) => {
    const catches = list.filter((r) => r.block === 'catch' && r.correct !== null);
    if (catches.length < rule.minCatchTrials) return skip(`${catches.length} catch trials, fewer than ${rule.minCatchTrials}`);
    const correct = catches.filter((r) => r.correct).length;
    const accuracy = correct / catches.length;
    return { verdict: accuracy < rule.below ? 'exclude' : 'keep', value: accuracy, detail: `${correct}/${catches.length} catch trials correct` };
  };
}

/**
 * Screening compares each observer with the others, so it is computed once, over the panel the
 * rules declared before it left (e.g. without drop-outs: BT.500 assumes complete data).
 */
function bt500(rule: SchemaType<typeof BT500_SCREENING>, panel: readonly TrialRecord[]): Judge {
  const screening = new Map(screenObservers(differenceScores(panel), rule).map((s) => [s.participant, s]));
  return (list) => {
    const s = screening.get(list[0].sessionKey);
    if (s === undefined) return skip(differenceScores(list).length > 0 ? 'excluded by an earlier rule, so not in the screened panel' : 'no DSCQS difference scores');
    const outliers = s.above + s.below;
    const asymmetry = outliers > 0 ? Math.abs(s.above - s.below) / outliers : 0;
    return {
      verdict: s.rejected ? 'exclude' : 'keep',
      value: outliers / s.scores,
      detail: `P = ${s.above} above, Q = ${s.below} below of ${s.scores} scores; |P − Q|/(P + Q) = ${asymmetry.toFixed(2)}`,
    };
  };
}

/** `fullscreenExits` is a newer column: absent from older records and exports, null where unmeasured. */
function fullscreenExitsOf(r: TrialRecord): number | null {
  const value: unknown = (r as unknown as Record<string, unknown>).fullscreenExits;
  return typeof value === 'number' && Number.isFinite(value) ? value : null;
}

function fullscreenExits(rule: SchemaType<typeof FULLSCREEN_EXITS>): Judge {
  return (list) => {
    const counts = list.map(fullscreenExitsOf).filter((n): n is number => n !== null);
    if (counts.length === 0) return skip('no fullscreenExits recorded for this participant');
    const exits = counts.reduce((a, b) => a + b, 0);
    return { verdict: exits > rule.above ? 'exclude' : 'keep', value: exits, detail: `${exits} exits over ${counts.length} trials` };
  };
}

function refreshRate(rule: SchemaType<typeof REFRESH_RATE>): Judge {
  return (list) => {
    const rates = list.map((r) => r.refreshHz).filter((hz): hz is number => hz !== null && Number.isFinite(hz));
    if (rates.length === 0) return skip('no refresh rate measured');
    // The median: one trial's rate is disturbed by a background tab or a GC pause.
    const hz = median(rates);
    return { verdict: hz < rule.minHz || hz > rule.maxHz ? 'exclude' : 'keep', value: hz, detail: `median of ${rates.length} trials` };
  };
}

function minTestTrials(rule: SchemaType<typeof MIN_TEST_TRIALS>): Judge {
  return (list) => {
    const n = list.filter((r) => r.block === 'test').length;
    return { verdict: n < rule.min ? 'exclude' : 'keep', value: n, detail: `${n} test trials answered` };
  };
}

/** `panel`: the records of the participants no earlier rule excluded. */
function judgeOf(rule: ExclusionRule, panel: readonly TrialRecord[]): Judge {
  switch (rule.kind) {
    case 'catch-accuracy': return catchAccuracy(rule);
    case 'bt500-screening': return bt500(rule, panel);
    case 'fullscreen-exits': return fullscreenExits(rule);
    case 'refresh-rate': return refreshRate(rule);
    case 'min-test-trials': return minTestTrials(rule);
  }
}

/**
 * Applies one protocol's rules to its records, in the order declared; a participant is
 * excluded if any rule excludes them. Every rule judges every participant (the page lists
 * each measured value); only the panel-relative BT.500 screening depends on the order.
 */
export function evaluateExclusion(rules: readonly ExclusionRule[], records: readonly TrialRecord[]): ExclusionReport {
  const sessions = [...groupBy(records, (r) => r.sessionKey)];
  const outcomes = new Map(sessions.map(([key]) => [key, [] as RuleOutcome[]]));
  const excluded = new Set<string>();
  for (const rule of rules) {
    const judge = judgeOf(rule, records.filter((r) => !excluded.has(r.sessionKey)));
    const label = ruleLabel(rule);
    const judged = sessions.map(([key, list]) => [key, { rule, label, ...judge(list) }] as const);
    for (const [key, outcome] of judged) {
      outcomes.get(key)!.push(outcome);
      if (outcome.verdict === 'exclude') excluded.add(key);
    }
  }
  const participants = sessions.map(([sessionKey, list]) => ({ sessionKey, participant: list[0].participant, outcomes: outcomes.get(sessionKey)!, excluded: excluded.has(sessionKey) }));
  return { participants, excluded };
}

/** One protocol's rules as the results page found them; `note` says why there are none or what to doubt. */
export interface DeclaredExclusion {
  protocolId: string;
  rules: ExclusionRule[] | null;
  note: string | null;
}

export interface ProtocolExclusion extends DeclaredExclusion {
  report: ExclusionReport;
}

/** Each protocol's rules on its own records (records of several protocols may be loaded together). */
export function excludeByProtocol(records: readonly TrialRecord[], declared: readonly DeclaredExclusion[]): { protocols: ProtocolExclusion[]; excluded: Set<string> } {
  const byProtocol = groupBy(records, (r) => r.protocolId);
  const protocols = declared.map((d) => ({ ...d, report: evaluateExclusion(d.rules ?? [], byProtocol.get(d.protocolId) ?? []) }));
  return { protocols, excluded: new Set(protocols.flatMap((p) => [...p.report.excluded])) };
}

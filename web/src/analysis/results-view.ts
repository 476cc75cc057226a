/**
 * The results page's sections, drawn from the computations in this folder: the protocols'
 * declared exclusions first (who was excluded, by which rule, on which measured value), the
 * assignment to condition groups or part orders, then every analysis twice, side by side —
 * with all participants and after exclusion; thresholds and fits per part or group.
 */
import { probabilityCorrect } from '../study/psychometric.ts';
import { el } from '../study/dom.ts';
import type { TrialRecord } from '../study/study-records.ts';
import { ruleLabel, type ProtocolExclusion } from './exclusion-rules.ts';
import type { PsychometricFit } from './psychometric-fit.ts';
import {
  armOf, assignmentSummary, assignmentWarnings, compareMethods, dscqsTables, FIT_OPTIONS, groupThresholds, orderEffects, participantFits, participantThresholds, partDifferences, pooledFits, ratingTable,
  type ArmFit, type Design, type PairedDifference, type ParticipantThreshold,
} from './results-analysis.ts';
import { ALL, KEPT, plot, range, sideBySide, table, type Cell } from './results-tables.ts';

export interface AppliedExclusion {
  protocols: ProtocolExclusion[];
  /** Session keys excluded by any protocol's rules. */
  excluded: ReadonlySet<string>;
}

interface Context {
  document: Document;
  output: HTMLElement;
  all: readonly TrialRecord[];
  kept: readonly TrialRecord[];
  /** The labels of the rules that excluded a session ('' when kept). */
  excludedBy: (sessionKey: string) => string;
  designs: ReadonlyMap<string, Design>;
}

export function renderAnalysis(document: Document, output: HTMLElement, records: readonly TrialRecord[], exclusion: AppliedExclusion, designs: ReadonlyMap<string, Design> = new Map()): void {
  output.replaceChildren();
  const reasons = new Map(exclusion.protocols.flatMap((p) => p.report.participants.map((v) => [v.sessionKey, v.outcomes.filter((o) => o.verdict === 'exclude').map((o) => o.label).join('; ')] as const)));
  const ctx: Context = {
    document,
    output,
    all: records,
    kept: records.filter((r) => !exclusion.excluded.has(r.sessionKey)),
    excludedBy: (key) => reasons.get(key) ?? '',
    designs,
  };
  if (records.some((r) => r.block === 'test')) exclusionSection(ctx, exclusion);
  assignmentSection(ctx);
  adaptiveSection(ctx);
  partsSection(ctx);
  dscqsSection(ctx);
  ratingSection(ctx);
  if (output.childElementCount === 0) output.append(el(document, 'p', { className: 'muted', text: 'No test trials in what was loaded.' }));
}

function exclusionSection({ document, output, all }: Context, exclusion: AppliedExclusion): void {
  const sessions = new Set(all.map((r) => r.sessionKey)).size;
  output.append(el(document, 'p', { testId: 'exclusion-summary', text: `${exclusion.excluded.size} of ${sessions} participants excluded by the rules their protocol declares; each analysis below is shown with all participants (${ALL}) and without the excluded (${KEPT}).` }));
  for (const p of exclusion.protocols) if (p.note !== null) output.append(el(document, 'p', { className: 'muted', testId: 'exclusion-note', text: `${p.protocolId}: ${p.note}` }));
  const declared = exclusion.protocols.filter((p) => p.rules !== null && p.rules.length > 0);
  if (declared.length === 0) return;
  output.append(table(document, 'Exclusion rules (declared in the protocol)', 'table-exclusion-rules', ['protocol', 'rule', 'reason', 'excluded', 'kept', 'skipped', 'skipped because'],
    declared.flatMap((p) => p.rules!.map((rule, i) => {
      const outcomes = p.report.participants.map((v) => v.outcomes[i]);
      const count = (verdict: string) => outcomes.filter((o) => o.verdict === verdict).length;
      const skipped = [...new Set(outcomes.filter((o) => o.verdict === 'skip').map((o) => o.detail))].join('; ');
      return [p.protocolId, ruleLabel(rule), rule.reason ?? '', count('exclude'), count('keep'), count('skip'), skipped];
    }))));
  output.append(table(document, 'Excluded participants', 'table-excluded', ['participant', 'protocol', 'rule', 'measured', 'detail'],
    declared.flatMap((p) => p.report.participants.flatMap((v) => v.outcomes.filter((o) => o.verdict === 'exclude').map((o) => [v.participant, p.protocolId, o.label, o.value, o.detail])))));
}

function fitCells(fit: PsychometricFit | null): Cell[] {
  return fit === null ? [null, null, null, null, null] : [fit.fit.threshold, range(fit.thresholdCi), fit.fit.slope, fit.targetLevel, range(fit.targetLevelCi)];
}

const METHODS = [['balanced', 'balanced (receiver or JATOS)'], ['hash', 'hash stand-in'], ['random', 'random']] as const;

/** Which assignment was active: participants per condition group or part order, by the method that put them there. */
function assignmentSection({ document, output, all, designs }: Context): void {
  const rows = assignmentSummary(all);
  if (rows.length === 0) return;
  output.append(table(document, 'Assignment to condition groups and part orders', 'table-assignment', ['protocol', 'group / order', 'participants', ...METHODS.map(([, label]) => label)],
    rows.map((r) => [r.protocolId, r.group, r.participants, ...METHODS.map(([m]) => r.byMethod[m] ?? 0)])));
  for (const warning of assignmentWarnings(rows, designs)) output.append(el(document, 'p', { className: 'warning', testId: 'assignment-warning', text: warning }));
}

/** The column naming a row's part or condition group, when any record has one. */
function armColumn(thresholds: readonly ParticipantThreshold[]): string[] {
  if (thresholds.every((t) => t.arm === '')) return [];
  return [thresholds.some((t) => t.partIndex !== null) ? 'part' : 'condition group'];
}

function adaptiveSection({ document, output, all, kept, excludedBy }: Context): void {
  const thresholds = participantThresholds(all);
  if (thresholds.length === 0) return;
  const armHeader = armColumn(thresholds);
  const armCells = (r: { arm: string }) => (armHeader.length > 0 ? [r.arm] : []);
  const parts = thresholds.some((t) => t.partIndex !== null);
  const tracks = [...new Set(thresholds.flatMap((t) => Object.keys(t.tracks)))].sort();
  output.append(table(document, 'Thresholds per participant', 'table-thresholds', ['participant', 'protocol', ...armHeader, ...(parts ? ['position'] : []), ...tracks, 'mean', 'catch correct', 'excluded by'],
    thresholds.map((t) => [t.participant, t.protocolId, ...armCells(t), ...(parts ? [t.partIndex === null ? null : t.partIndex + 1] : []), ...tracks.map((k) => t.tracks[k] ?? null), t.mean, t.catchTotal > 0 ? `${t.catchCorrect}/${t.catchTotal}` : '', excludedBy(t.sessionKey)])));
  const groups = sideBySide(groupThresholds(thresholds), groupThresholds(participantThresholds(kept)), (g) => `${g.arm}|${g.track}`, (g) => [...armCells(g), g.track], {
    header: ['n', 'mean', 'SD', '95 % CI ±'],
    cells: (g) => [g.summary.n, g.summary.mean, g.summary.sd, g.summary.ci95],
  });
  output.append(table(document, 'Group thresholds', 'table-group-thresholds', groups.header([...armHeader, 'track']), groups.rows));

  const p = `${(100 * FIT_OPTIONS.targetProbability).toFixed(1)} %`;
  const fitHeader = ['threshold α', 'α 95 % CI', 'slope β', `level at ${p}`, '95 % CI'];
  const apart = armHeader.length > 0 ? `, each ${armHeader[0]} apart` : '';
  output.append(table(document, `Psychometric fit per participant (tracks pooled${apart}; Weibull, γ ${FIT_OPTIONS.guess}, λ ${FIT_OPTIONS.lapse})`, 'table-participant-fits', ['participant', ...armHeader, 'trials', ...fitHeader, 'excluded by'],
    participantFits(all).map((f) => [f.participant, ...armCells(f), f.trials, ...fitCells(f.fit), excludedBy(f.sessionKey)])));
  // Parts and groups differ in their stimuli: each is fitted on its own.
  const pooled: Record<string, ArmFit[]> = { [ALL]: pooledFits(all), [KEPT]: pooledFits(kept) };
  const arms = [...new Set(pooled[ALL].map((f) => f.arm))];
  output.append(table(document, `Psychometric fit, pooled over participants${apart} (Weibull, γ ${FIT_OPTIONS.guess}, λ ${FIT_OPTIONS.lapse})`, 'table-psychometric', [...armHeader, 'analysis', 'participants', 'trials', ...fitHeader],
    arms.flatMap((arm) => [ALL, KEPT].map((analysis) => {
      const f = pooled[analysis].find((x) => x.arm === arm);
      return [...armCells({ arm }), analysis, f?.participants ?? 0, f?.trials ?? 0, ...fitCells(f?.fit ?? null)];
    }))));

  const adaptive = all.filter((r) => r.block === 'test' && r.track !== null);
  const levels = [...new Set(adaptive.map((r) => r.level))].sort((a, b) => a - b);
  const curve = levels.length > 1 ? Array.from({ length: 60 }, (_, i) => levels[0] + ((levels.at(-1)! - levels[0]) * i) / 59) : levels;
  const named = (label: string, arm: string) => (arm === '' ? label : `${label}, ${arm}`);
  const plots = el(document, 'div');
  output.append(plots);
  plot(plots, 'Proportion correct vs level', [
    ...arms.map((arm) => {
      const ofArm = adaptive.filter((r) => armOf(r) === arm);
      const at = levels.filter((l) => ofArm.some((r) => r.level === l));
      return { label: named('observed (all)', arm), x: at, y: at.map((l) => { const rows = ofArm.filter((r) => r.level === l); return rows.filter((r) => r.correct).length / rows.length; }) };
    }),
    ...Object.entries(pooled).flatMap(([label, fits]) => fits.map((f) => ({ label: named(`fit (${label})`, f.arm), x: curve, y: curve.map((l) => probabilityCorrect(f.fit.fit, l)), points: false }))),
  ], 'level', 'P(correct)');
  const tracksPlot = el(document, 'div');
  output.append(tracksPlot);
  const trackOf = (r: TrialRecord) => [r.participant, armOf(r), r.track].filter((x) => x !== '').join('/');
  const series = [...new Set(adaptive.map(trackOf))].slice(0, 12).map((key) => {
    const rows = adaptive.filter((r) => trackOf(r) === key);
    return { label: key, x: rows.map((_, i) => i + 1), y: rows.map((r) => r.level) };
  });
  plot(tracksPlot, 'Staircase tracks', series, 'trial of the track', 'level');
}

const TEST_HEADER = ['participants', 'mean difference', 't', 'df', 'p (two-tailed)', 'p (one-tailed, b > a)'];
const testCells = (d: PairedDifference): Cell[] => [d.participants.length, d.test?.meanDifference ?? null, d.test?.t ?? null, d.test?.df ?? null, d.pTwoTailed, d.test?.pGreater ?? null];

/** The within-subject comparison of a protocol with parts, and the order-effect check, both ways. */
function partsSection({ document, output, all, kept, excludedBy, designs }: Context): void {
  const [thresholdsAll, thresholdsKept] = [participantThresholds(all), participantThresholds(kept)];
  const differences = partDifferences(thresholdsAll, designs);
  if (differences.length === 0) return;
  const label = (d: PairedDifference) => `${d.b} − ${d.a}`;
  const key = (d: PairedDifference) => `${d.protocolId}|${label(d)}`;
  const tests = sideBySide(differences, partDifferences(thresholdsKept, designs), key, (d) => [d.protocolId, label(d)], { header: TEST_HEADER, cells: testCells });
  output.append(table(document, 'Parts compared within participants: paired t-test on each participant\'s mean threshold (b − a)', 'table-part-differences', tests.header(['protocol', 'b − a']), tests.rows));
  output.append(table(document, 'Per participant: mean threshold in each part and the difference', 'table-part-participants', ['participant', 'order', 'b − a', 'a', 'b', 'difference', 'excluded by'],
    differences.flatMap((d) => d.participants.map((p) => [p.participant, p.order, label(d), p.a, p.b, p.difference, excludedBy(p.sessionKey)]))));
  const order = sideBySide(orderEffects(thresholdsAll), orderEffects(thresholdsKept), key, (d) => [d.protocolId, label(d)], { header: TEST_HEADER, cells: testCells });
  output.append(table(document, 'Order effect: per participant the mean threshold in the part run second minus the part run first (paired t-test)', 'table-order-effect', order.header(['protocol', 'b − a']), order.rows));
}

function dscqsSection({ document, output, all, kept, excludedBy }: Context): void {
  const dscqs = dscqsTables(all);
  if (dscqs.dmos.length === 0) return;
  const dmosKept = dscqsTables(kept).dmos;
  const dmos = sideBySide(dscqs.dmos, dmosKept, (d) => d.condition, (d) => [d.condition, d.cr], { header: ['n', 'DMOS', 'SD', '95 % CI ±'], cells: (d) => [d.n, d.mean, d.sd, d.ci95] });
  output.append(table(document, 'DMOS per condition', 'table-dmos', dmos.header(['condition', 'CR']), dmos.rows));
  const sessions = new Map(all.map((r) => [r.sessionKey, r.participant]));
  output.append(table(document, 'Observer screening (BT.500 A1-2.3.1; it excludes only where the protocol declares it)', 'table-screening', ['session', 'scores', 'above (P)', 'below (Q)', 'rejected', 'excluded by'],
    dscqs.screening.map((s) => [sessions.get(s.participant) ?? s.participant, s.scores, s.above, s.below, s.rejected ? 'yes' : 'no', excludedBy(s.participant)])));
  const withCr = dmosKept.filter((d) => d.cr !== null);
  if (withCr.length === 0) return;
  const dmosPlot = el(document, 'div');
  output.append(dmosPlot);
  const clips = [...new Set(kept.filter((r) => r.procedure === 'dscqs' && r.block === 'test').map((r) => r.clip))];
  plot(dmosPlot, `DMOS vs compression ratio, ${KEPT} (cf. thesis Fig. 6.7)`, clips.map((clip) => {
    const conditions = new Set(kept.filter((r) => r.clip === clip).map((r) => r.condition));
    const rows = withCr.filter((d) => conditions.has(d.condition)).sort((a, b) => a.cr! - b.cr!);
    return { label: clip, x: rows.map((d) => d.cr!), y: rows.map((d) => d.mean) };
  }), 'CR', 'DMOS');
}

function ratingSection({ document, output, all, kept }: Context): void {
  const ratings = ratingTable(all);
  if (ratings.length === 0) return;
  const means = sideBySide(ratings, ratingTable(kept), (r) => r.condition, (r) => [r.condition, r.method, r.cr], { header: ['n', 'mean', 'SD', '95 % CI ±'], cells: (r) => [r.n, r.mean, r.sd, r.ci95] });
  output.append(table(document, 'Mean score per condition', 'table-ratings', means.header(['condition', 'method', 'CR']), means.rows));
  const methods = [...new Set(ratings.map((r) => r.method).filter((m): m is string => m !== null))];
  const baseline = methods.includes('uniform') ? 'uniform' : methods[0];
  if (baseline === undefined) return;
  const tests = sideBySide(compareMethods(all, baseline), compareMethods(kept, baseline), (c) => `${c.crBand}|${c.method}`, (c) => [c.crBand, c.method], {
    header: ['test', 'participants', 'mean difference', 't', 'df', 'p (one-tailed)'],
    cells: (c) => [c.kind, `${c.n[0]} vs ${c.n[1]}`, c.test.meanDifference, c.test.t, c.test.df, c.test.pGreater],
  });
  output.append(table(document, `One-tailed t-tests on participants' mean scores against "${baseline}" (cf. Tables 3.2–3.3)`, 'table-ttests', tests.header(['CR band', 'method']), tests.rows));
}

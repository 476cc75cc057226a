import { readFileSync } from 'node:fs';
import path from 'node:path';
import { describe, expect, it } from 'vitest';
import { declaredExclusion, evaluateExclusion, excludeByProtocol, type ExclusionRule } from '../../web/src/analysis/exclusion-rules.ts';
import { dscqsTables, groupThresholds, participantFits, participantThresholds, pooledFit } from '../../web/src/analysis/results-analysis.ts';
import { protocolHash, validateProtocol, type Protocol } from '../../web/src/study/protocol.ts';
import { levelAt, type PsychometricFunction } from '../../web/src/study/psychometric.ts';
import { simulateStudyRecords, type SimulatedParticipant } from '../../web/src/study/simulator.ts';
import type { TrialSpec } from '../../web/src/study/trial-plan.ts';

const dir = path.resolve(__dirname, '../../study-protocols');

async function load(file: string): Promise<{ protocol: Protocol; hash: string }> {
  const raw = JSON.parse(readFileSync(path.join(dir, file), 'utf8'));
  const result = validateProtocol(raw);
  if (!result.ok) throw new Error(result.errors.join('\n'));
  return { protocol: result.protocol, hash: await protocolHash(raw) };
}

const observer = (threshold: number): PsychometricFunction => ({ shape: 'weibull', threshold, slope: 3, guess: 0.5, lapse: 0.02 });
const excludedKeys = (report: ReturnType<typeof evaluateExclusion>) => [...report.excluded].map((k) => k.split('/')[1]).sort();

describe('exclusion rules on a simulated 2AFC study (thesis staircase protocol)', async () => {
  const { protocol, hash } = await load('2afc-staircase-et.json');
  const good = ['p01', 'p02', 'p03', 'p04', 'p05', 'p06'].map((id, i): SimulatedParticipant => ({ id, observer: observer(0.011 + 0.0005 * i) }));
  const bad: SimulatedParticipant[] = [
    { id: 'random-responder', observer: null },
    { id: 'slow-screen', observer: observer(0.012), refreshHz: 30 },
    { id: 'tab-switcher', observer: observer(0.012), fullscreenExits: 6 },
  ];
  const unmeasured: SimulatedParticipant = { id: 'old-export', observer: observer(0.012), fullscreenExits: null };
  const records = [...good, ...bad, unmeasured].flatMap((p) => simulateStudyRecords(protocol, hash, p));
  const rules: ExclusionRule[] = [
    { kind: 'catch-accuracy', below: 0.8, minCatchTrials: 5 },
    { kind: 'refresh-rate', minHz: 50, maxHz: 250 },
    { kind: 'fullscreen-exits', above: 3 },
  ];
  const report = evaluateExclusion(rules, records);
  const verdict = (id: string) => report.participants.find((p) => p.participant === id)!;

  it('the simulated data set is the study the app would record (catch trials, every track run out)', () => {
    const catches = records.filter((r) => r.participant === 'p01' && r.block === 'catch');
    expect(catches.length).toBeGreaterThanOrEqual(5);
    expect(catches.every((r) => r.level === 0.06)).toBe(true);
    expect(participantThresholds(records).find((t) => t.participant === 'p01')!.tracks).toSatisfy((tracks: Record<string, number | null>) => Object.values(tracks).length === 5 && Object.values(tracks).every((v) => v !== null));
  });

  it('excludes exactly the known bad participants, each by its own rule with the measured value', () => {
    expect(excludedKeys(report)).toEqual(['random-responder', 'slow-screen', 'tab-switcher']);
    const failing = (id: string) => verdict(id).outcomes.filter((o) => o.verdict === 'exclude').map((o) => o.rule.kind);
    expect(failing('random-responder')).toEqual(['catch-accuracy']);
    expect(failing('slow-screen')).toEqual(['refresh-rate']);
    expect(failing('tab-switcher')).toEqual(['fullscreen-exits']);
    const catchOutcome = verdict('random-responder').outcomes[0];
    expect(catchOutcome.value).toBeLessThan(0.8);
    expect(catchOutcome.detail).toMatch(/^\d+\/\d+ catch trials correct$/);
    expect(verdict('slow-screen').outcomes[1]).toMatchObject({ value: 30, label: 'refresh rate outside 50–250 Hz' });
    expect(verdict('tab-switcher').outcomes[2]).toMatchObject({ value: 6, label: 'more than 3 fullscreen exits' });
    for (const p of good) expect(verdict(p.id).outcomes.map((o) => o.verdict)).toEqual(['keep', 'keep', 'keep']);
  });

  it('a participant whose records have no fullscreenExits is not judged by that rule, and says why', () => {
    const outcome = verdict('old-export').outcomes[2];
    expect(outcome).toMatchObject({ verdict: 'skip', value: null });
    expect(outcome.detail).toContain('no fullscreenExits');
    expect(verdict('old-export').excluded).toBe(false);
  });

  it('thresholds and the pooled fit move towards the truth once the random responder is out', () => {
    const kept = records.filter((r) => !report.excluded.has(r.sessionKey));
    const all = groupThresholds(participantThresholds(records)).at(-1)!.summary;
    const after = groupThresholds(participantThresholds(kept)).at(-1)!.summary;
    expect([all.n, after.n]).toEqual([10, 7]);
    // A random responder drives the staircases up to the easy end.
    const randomMean = participantThresholds(records).find((t) => t.participant === 'random-responder')!.mean!;
    expect(randomMean).toBeGreaterThan(2 * after.mean);
    expect(all.mean).toBeGreaterThan(after.mean);
    expect(all.sd).toBeGreaterThan(2 * after.sd);

    const truth = levelAt(observer(0.012), 0.7071);
    const fitAll = pooledFit(records, 20)!;
    const fitKept = pooledFit(kept, 20)!;
    expect(Math.abs(fitKept.targetLevel - truth) / truth).toBeLessThan(0.15);
    // Chance answers at every level flatten the pooled function.
    expect(fitAll.fit.slope).toBeLessThan(fitKept.fit.slope);
  });

  it('per-participant fits: one per session; the random responder has no threshold in range', () => {
    const fits = participantFits(records, 10);
    expect(fits.map((f) => f.participant).sort()).toEqual([...good, ...bad, unmeasured].map((p) => p.id).sort());
    const p01 = fits.find((f) => f.participant === 'p01')!;
    expect(Math.abs(p01.fit.targetLevel - levelAt(observer(0.011), 0.7071)) / levelAt(observer(0.011), 0.7071)).toBeLessThan(0.35);
    // Chance at every level: the bounded fit puts the threshold at its edge, a decade above the highest level.
    const random = fits.find((f) => f.participant === 'random-responder')!.fit;
    expect(random.fit.threshold).toBeGreaterThan(0.06);
    expect(random.fit.threshold).toBeLessThanOrEqual(0.6 * (1 + 1e-9));
  });

  it('the shipped protocol declares these rules, and excludeByProtocol applies them to its records only', () => {
    const declared = declaredExclusion(protocol)!;
    expect(declared.rules.map((r) => r.kind)).toEqual(['catch-accuracy', 'refresh-rate', 'fullscreen-exits']);
    const other = records.filter((r) => r.participant === 'slow-screen').map((r) => ({ ...r, protocolId: 'other', sessionKey: `other/${r.participant}` }));
    const applied = excludeByProtocol([...records, ...other], [
      { protocolId: protocol.id, rules: declared.rules, note: null },
      { protocolId: 'other', rules: null, note: 'no rules' },
    ]);
    expect([...applied.excluded].sort()).toEqual(['2afc-staircase-et/random-responder', '2afc-staircase-et/slow-screen', '2afc-staircase-et/tab-switcher']);
  });
});

describe('exclusion rules on a simulated DSCQS study (thesis SPIHT protocol)', async () => {
  const { protocol, hash } = await load('dscqs-spiht.json');
  // Impairment grows with the compression ratio; the chain-weight cases sit at CR 60.
  const meant = (bias: number) => (trial: TrialSpec) => 0.5 + ((trial.level - 20) / 60) * 2.5 + bias;
  const good = Array.from({ length: 15 }, (_, i): SimulatedParticipant => ({ id: `r${String(i + 1).padStart(2, '0')}`, dscqsDifference: meant(((i % 5) - 2) * 0.1), ratingNoise: 0.8 }));
  // An erratic rater: right on average, three times the panel's spread. BT.500's rule misses
  // such a rater in about two panels of three of this size (the rater's own scores raise the
  // kurtosis, and β2 > 4 widens the limits to √20·SD), so this is a panel where it fires.
  const bad: SimulatedParticipant[] = [
    { id: 'outlier-5', dscqsDifference: meant(0), ratingNoise: 2.5 },
    { id: 'dropout', dscqsDifference: meant(0), ratingNoise: 0.8, testTrials: 9 },
  ];
  const records = [...good, ...bad].flatMap((p) => simulateStudyRecords(protocol, hash, p));
  const report = evaluateExclusion(declaredExclusion(protocol)!.rules, records);

  it('BT.500 screening rejects the erratic rater, the trial count the drop-out, nobody else', () => {
    expect(excludedKeys(report)).toEqual(['dropout', 'outlier-5']);
    const random = report.participants.find((p) => p.participant === 'outlier-5')!;
    const screening = random.outcomes.find((o) => o.rule.kind === 'bt500-screening')!;
    expect(screening.verdict).toBe('exclude');
    expect(screening.value).toBeGreaterThan(0.05);
    expect(screening.detail).toMatch(/^P = \d+ above, Q = \d+ below of 18 scores/);
    const dropout = report.participants.find((p) => p.participant === 'dropout')!;
    expect(dropout.outcomes.find((o) => o.rule.kind === 'min-test-trials')).toMatchObject({ verdict: 'exclude', value: 9 });
  });

  it('DMOS after exclusion has the panel\'s n and follows its impairment; the erratic rater widened it', () => {
    const kept = records.filter((r) => !report.excluded.has(r.sessionKey));
    const all = dscqsTables(records).dmos;
    const after = dscqsTables(kept).dmos;
    const at = (rows: typeof all, condition: string) => rows.find((d) => d.condition === condition)!;
    expect(at(after, 'walk CR 80').n).toBe(good.length);
    // Meant 3 and 0.5; the 1–5 scale clips the noisy scores at both ends, so DMOS spans less.
    expect(at(after, 'walk CR 80').mean - at(after, 'walk CR 20').mean).toBeGreaterThan(1.2);
    expect(at(all, 'walk CR 80').sd).toBeGreaterThan(at(after, 'walk CR 80').sd);
  });
});

describe('the exclusion block in protocol files', async () => {
  const { protocol } = await load('2afc-staircase-et.json');
  const withRules = (rules: unknown[]) => validateProtocol({ ...structuredClone(protocol), exclusion: { rules } });

  it('a broken rule is refused naming the field; defaults are filled in', () => {
    const errors = (rules: unknown[]) => { const r = withRules(rules); return r.ok ? [] : r.errors; };
    expect(errors([{ kind: 'catch-accuracy' }])).toEqual(['exclusion.rules.0: missing required field "below"']);
    expect(errors([{ kind: 'refresh-rate', minHz: 50, maxHz: 250, max: 3 }])).toEqual(['exclusion.rules.0: unknown field "max"']);
    expect(errors([{ kind: 'eye-tracking' }])[0]).toMatch(/^exclusion\.rules\.0\.kind: must be one of "catch-accuracy", "bt500-screening"/);
    const ok = withRules([{ kind: 'bt500-screening' }, { kind: 'catch-accuracy', below: 0.75 }]);
    if (!ok.ok) throw new Error(ok.errors.join());
    expect(declaredExclusion(ok.protocol)!.rules).toEqual([
      { kind: 'bt500-screening', outlierFraction: 0.05, asymmetry: 0.3 },
      { kind: 'catch-accuracy', below: 0.75, minCatchTrials: 1 },
    ]);
  });
});

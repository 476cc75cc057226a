/**
 * `npm run simulate -- …`: the simulator from the command line (run through Vite's module
 * runner by web/run-ts.mjs, since Node 20 cannot load TypeScript itself).
 *
 *   npm run simulate -- thesis-bias                 bias table of the thesis's 2AFC rule
 *   npm run simulate -- procedures [protocol.json…] [--threshold T --slope B --runs N]
 *                                                   spread of each procedure's estimate against trials
 *   npm run simulate -- run <protocol.json> [--threshold T --slope B --shape weibull|logistic --lapse L --runs N]
 *   npm run simulate -- schema                      rewrite study-protocols/protocol.schema.json
 */
import { readFileSync, writeFileSync } from 'node:fs';
import { adaptiveProcedure } from './adaptive-procedure.ts';
import { validateProtocol } from './protocol.ts';
import { protocolSchema } from './protocol-schema.ts';
import type { PsychometricFunction } from './psychometric.ts';
import { withQuestPlusDefaults, type QuestPlusParams } from './quest-plus.ts';
import { estimandOf, precisionByTrials, simulate, type PrecisionRow, type SimulationSummary } from './simulator.ts';
import { nominalTarget, type StaircaseParams } from './staircase.ts';

export interface BiasRow {
  observer: PsychometricFunction;
  summary: SimulationSummary;
}

/** Observers spanning shallow to steep functions around the thesis's Et range. */
export const THESIS_OBSERVERS: PsychometricFunction[] = [0.008, 0.012, 0.016].flatMap((threshold) =>
  [1.5, 3, 6].map((slope) => ({ shape: 'weibull' as const, threshold, slope, guess: 0.5, lapse: 0.02 })),
);

export function biasTable(params: StaircaseParams, observers: PsychometricFunction[], runs: number, seed: string): BiasRow[] {
  const procedure = adaptiveProcedure('staircase', params);
  const estimand = estimandOf('staircase', params);
  return observers.map((observer) => ({ observer, summary: simulate(procedure, observer, { runs, seed, estimand }) }));
}

export function formatBiasTable(rows: BiasRow[]): string {
  const header = '| observer threshold | slope β | level at 70.7 % | mean estimate | bias | bias % | P(correct) at estimate | SD | 95 % range | trials |';
  const lines = rows.map(({ observer: o, summary: s }) =>
    `| ${o.threshold} | ${o.slope} | ${s.truth.toFixed(4)} | ${s.mean.toFixed(4)} | ${s.bias >= 0 ? '+' : ''}${s.bias.toFixed(4)} | ${(100 * s.relativeBias).toFixed(1)} | ${s.convergedProbability.toFixed(3)} | ${s.sd.toFixed(4)} | ${s.p025.toFixed(4)}–${s.p975.toFixed(4)} | ${s.meanTrials.toFixed(1)} |`,
  );
  return [header, '|---|---|---|---|---|---|---|---|---|---|', ...lines].join('\n');
}

/** QUEST+ as a protocol would declare it over the thesis staircase's range of Et (0.002–0.06). */
export const THESIS_RANGE_QUEST_PLUS: QuestPlusParams = withQuestPlusDefaults({
  levels: { min: 0.002, max: 0.06, count: 30, spacing: 'log' },
  thresholds: { min: 0.002, max: 0.06, count: 30, spacing: 'log' },
  slopes: [1.5, 3, 6],
  stopTrials: 40,
});

export const PRECISION_TRIALS = [10, 20, 30, 40, 60, 80];

export interface ProcedureCandidate {
  name: string;
  type: string;
  params: unknown;
}

export interface PrecisionTable {
  observer: PsychometricFunction;
  probability: number;
  /** The thesis staircase as the protocol runs it, with its own stop rule. */
  thesis: SimulationSummary;
  rows: { candidate: ProcedureCandidate; precision: PrecisionRow[] }[];
}

/**
 * Trials-to-precision of each candidate on one observer, all estimating the level at the
 * thesis staircase's target, beside the thesis staircase with its stop rule.
 */
export function precisionTable(thesisParams: StaircaseParams, candidates: ProcedureCandidate[], observer: PsychometricFunction, runs: number, seed: string): PrecisionTable {
  const probability = nominalTarget(thesisParams);
  const thesis = simulate(adaptiveProcedure('staircase', thesisParams), observer, { runs, seed, estimand: estimandOf('staircase', thesisParams) });
  return { observer, probability, thesis, rows: candidates.map((candidate) => ({ candidate, precision: precisionByTrials(candidate.type, candidate.params, observer, { runs, seed, trials: PRECISION_TRIALS, probability }) })) };
}

export function formatPrecisionTable(t: PrecisionTable): string {
  const pct = (x: number) => `${x >= 0 ? '+' : ''}${(100 * x).toFixed(1)}`;
  const s = t.thesis;
  const lines = [
    `Observer: ${t.observer.shape}, α ${t.observer.threshold}, β ${t.observer.slope}, λ ${t.observer.lapse}; every estimate is of the level at ${(100 * t.probability).toFixed(1)} % correct = ${s.truth.toFixed(4)}.`,
    `Thesis staircase with its stop rule: ${s.meanTrials.toFixed(1)} trials on average, bias ${pct(s.relativeBias)} %, SD ${(100 * s.sd / s.truth).toFixed(1)} %.\n`,
    '| procedure | trials | mean estimate | bias % | SD % | RMSE % | no estimate |',
    '|---|---|---|---|---|---|---|',
  ];
  const warnings = t.rows.filter(({ candidate }) => {
    const [min, max] = levelRange(candidate);
    return !(s.truth >= min && s.truth <= max);
  }).map(({ candidate }) => `Note: ${candidate.name} presents levels ${levelRange(candidate).join('–')}, which do not contain the observer's ${s.truth.toFixed(4)}: pass --threshold on its scale.`);
  for (const { candidate, precision } of t.rows) {
    for (const r of precision) lines.push(`| ${candidate.name} | ${r.trials} | ${r.mean.toFixed(4)} | ${pct(r.relativeBias)} | ${(100 * r.relativeSd).toFixed(1)} | ${(100 * r.relativeRmse).toFixed(1)} | ${r.missing} |`);
  }
  return [...lines, ...warnings.map((w) => `\n${w}`)].join('\n');
}

/** The levels a procedure can present: an observer outside them measures nothing of it. */
function levelRange({ type, params }: ProcedureCandidate): [number, number] {
  if (type === 'staircase') return [(params as StaircaseParams).minVal, (params as StaircaseParams).maxVal];
  const { levels } = params as QuestPlusParams;
  return [levels.min, levels.max];
}

function loadProtocol(file: string) {
  const result = validateProtocol(JSON.parse(readFileSync(file, 'utf8')));
  if (!result.ok) throw new Error(`${file}:\n  ${result.errors.join('\n  ')}`);
  return result.protocol;
}

function option(args: string[], name: string, fallback: string): string {
  const i = args.indexOf(`--${name}`);
  return i >= 0 && i + 1 < args.length ? args[i + 1] : fallback;
}

export function main(args: string[], repoRoot: string): void {
  const [command, ...rest] = args;
  if (command === 'schema') {
    const file = `${repoRoot}/study-protocols/protocol.schema.json`;
    writeFileSync(file, `${JSON.stringify(protocolSchema(), null, 2)}\n`);
    console.log(`wrote ${file}`);
  } else if (command === 'thesis-bias') {
    const protocol = loadProtocol(`${repoRoot}/study-protocols/2afc-staircase-et.json`);
    const runs = Number(option(rest, 'runs', '2000'));
    const params = protocol.procedure.params as StaircaseParams;
    console.log(`Thesis rule: start ${params.startVal}, step ${params.stepSizes.join('/')}, ${params.nDown}-down-${params.nUp}-up, threshold = mean of last ${params.thresholdReversals} reversals, stop after ${params.stopReversals} reversals (max ${params.maxTrials} trials); ${runs} runs per observer (Weibull, γ 0.5, λ 0.02).\n`);
    console.log(formatBiasTable(biasTable(params, THESIS_OBSERVERS, runs, 'thesis-bias')));
  } else if (command === 'procedures') {
    const thesis = loadProtocol(`${repoRoot}/study-protocols/2afc-staircase-et.json`);
    const thesisParams = thesis.procedure.params as StaircaseParams;
    const files = rest.filter((a, i) => !a.startsWith('--') && !rest[i - 1]?.startsWith('--'));
    const candidates: ProcedureCandidate[] = [
      { name: 'thesis staircase (no stop rule)', type: 'staircase', params: thesisParams },
      { name: 'QUEST+ on the thesis range', type: 'quest-plus', params: THESIS_RANGE_QUEST_PLUS },
      ...files.map((file) => {
        const p = loadProtocol(file);
        return { name: `${p.id} (${p.procedure.type})`, type: p.procedure.type, params: p.procedure.params };
      }),
    ];
    const observer: PsychometricFunction = { shape: 'weibull', threshold: Number(option(rest, 'threshold', '0.012')), slope: Number(option(rest, 'slope', '3')), guess: 0.5, lapse: 0.02 };
    const runs = Number(option(rest, 'runs', '300'));
    console.log(`${runs} runs per procedure and trial count; run r draws from the same random stream for every procedure.\n`);
    console.log(formatPrecisionTable(precisionTable(thesisParams, candidates, observer, runs, 'procedures')));
  } else if (command === 'run' && rest[0] !== undefined) {
    const protocol = loadProtocol(rest[0]);
    const observer: PsychometricFunction = {
      shape: option(rest, 'shape', 'weibull') as PsychometricFunction['shape'],
      threshold: Number(option(rest, 'threshold', '0.012')),
      slope: Number(option(rest, 'slope', '3')),
      guess: 0.5,
      lapse: Number(option(rest, 'lapse', '0.02')),
    };
    const procedure = adaptiveProcedure(protocol.procedure.type, protocol.procedure.params);
    // Compared with what the procedure estimates: a staircase's target level, QUEST+'s α.
    const estimand = estimandOf(protocol.procedure.type, protocol.procedure.params);
    const summary = simulate(procedure, observer, { runs: Number(option(rest, 'runs', '2000')), seed: 'cli', estimand });
    console.log(JSON.stringify({ protocol: protocol.id, observer, ...summary }, null, 2));
  } else {
    console.log('usage: npm run simulate -- thesis-bias [--runs N] | procedures [protocol.json…] [--threshold T --slope B --runs N] | run <protocol.json> [--threshold T --slope B --shape weibull|logistic --lapse L --runs N] | schema');
    process.exitCode = command === undefined ? 0 : 1;
  }
}

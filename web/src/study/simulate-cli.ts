/**
 * `npm run simulate -- …`: the simulator from the command line (run through Vite's module
 * runner by web/run-ts.mjs, since Node 20 cannot load TypeScript itself).
 *
 *   npm run simulate -- thesis-bias                 bias table of the thesis's 2AFC rule
 *   npm run simulate -- run <protocol.json> [--threshold T --slope B --shape weibull|logistic --lapse L --runs N]
 *   npm run simulate -- schema                      rewrite study-protocols/protocol.schema.json
 */
import { readFileSync, writeFileSync } from 'node:fs';
import { adaptiveProcedure } from './adaptive-procedure.ts';
import { validateProtocol } from './protocol.ts';
import { protocolSchema } from './protocol-schema.ts';
import type { PsychometricFunction } from './psychometric.ts';
import { simulate, type SimulationSummary } from './simulator.ts';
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
  const targetProbability = nominalTarget(params);
  return observers.map((observer) => ({ observer, summary: simulate(procedure, observer, { runs, seed, targetProbability }) }));
}

export function formatBiasTable(rows: BiasRow[]): string {
  const header = '| observer threshold | slope β | level at 70.7 % | mean estimate | bias | bias % | P(correct) at estimate | SD | 95 % range | trials |';
  const lines = rows.map(({ observer: o, summary: s }) =>
    `| ${o.threshold} | ${o.slope} | ${s.targetLevel.toFixed(4)} | ${s.mean.toFixed(4)} | ${s.bias >= 0 ? '+' : ''}${s.bias.toFixed(4)} | ${(100 * s.relativeBias).toFixed(1)} | ${s.convergedProbability.toFixed(3)} | ${s.sd.toFixed(4)} | ${s.p025.toFixed(4)}–${s.p975.toFixed(4)} | ${s.meanTrials.toFixed(1)} |`,
  );
  return [header, '|---|---|---|---|---|---|---|---|---|---|', ...lines].join('\n');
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
    const target = protocol.procedure.type === 'staircase' ? nominalTarget(protocol.procedure.params as StaircaseParams) : 0.75;
    const summary = simulate(procedure, observer, { runs: Number(option(rest, 'runs', '2000')), seed: 'cli', targetProbability: target });
    console.log(JSON.stringify({ protocol: protocol.id, observer, targetProbability: target, ...summary }, null, 2));
  } else {
    console.log('usage: npm run simulate -- thesis-bias [--runs N] | run <protocol.json> [--threshold T --slope B --shape weibull|logistic --lapse L --runs N] | schema');
    process.exitCode = command === undefined ? 0 : 1;
  }
}

/**
 * `npm run data -- fetch [--out DIR] [--mirror URL] [--bvh-mirror URL] [CLIP…]`: gets the CMU
 * clips the protocols, tests and benchmarks use (web/server/cmu-fetch.ts) into the fetch cache,
 * which the data-folder resolution (web/server/mocap-data-dir.mjs) finds without settings.
 */
import { readFile } from 'node:fs/promises';
import path from 'node:path';
import { parseArgs } from 'node:util';
import type { ClipMetadataFile } from '../src/library/clip-metadata.ts';
import { CMU_TERMS, fetchInto, mirrorsFromEnv, planFetch, type FetchEvent, type FetchSummary } from './cmu-fetch.ts';
import { fetchCacheDir, resolveDataDir } from './mocap-data-dir.mjs';

const USAGE = `usage: npm run data -- fetch [--out DIR] [--mirror URL] [--bvh-mirror URL] [CLIP…]
  CLIP      a clip of public/cmu-clip-metadata.json (asf-amc/02/02_01.amc, bvh/94_01.bvh) or a
            CMU trial (02_01); none: every clip the project uses
  --out     data folder to fill (default: the fetch cache, ${fetchCacheDir()})
  --mirror  base URL in CMU's layout, subjects/SS/SS_TT.amc (default $MOCAP_CMU_MIRROR or http://mocap.cs.cmu.edu/)
  --bvh-mirror  base URL in raw.githubusercontent.com's layout, for the BVH conversions
            (default $MOCAP_BVH_MIRROR or https://raw.githubusercontent.com/)`;

export async function main(args: string[], repoRoot: string): Promise<void> {
  const [command, ...rest] = args;
  if (command === 'help' || command === '--help' || command === undefined) return void console.log(USAGE);
  if (command !== 'fetch') throw new Error(`unknown command ${command}\n${USAGE}`);
  let parsed;
  try {
    parsed = parseArgs({ args: rest, allowPositionals: true, options: { out: { type: 'string' }, mirror: { type: 'string' }, 'bvh-mirror': { type: 'string' } } });
  } catch (error) {
    throw new Error(`${error instanceof Error ? error.message : String(error)}\n${USAGE}`);
  }
  const { values, positionals } = parsed;
  const fromEnv = mirrorsFromEnv();
  const mirrors = { cmu: values.mirror ?? fromEnv.cmu, github: values['bvh-mirror'] ?? fromEnv.github };
  const table = JSON.parse(await readFile(path.join(repoRoot, 'public', 'cmu-clip-metadata.json'), 'utf8')) as ClipMetadataFile;
  const plan = planFetch(table, positionals, mirrors);
  const out = path.resolve(values.out ?? fetchCacheDir());

  console.log(`${CMU_TERMS}\n`);
  const progress = progressPrinter(plan.length);
  const summary = await fetchInto(out, plan, progress.onEvent);
  progress.end();
  console.log(describe(summary));
  if (summary.failed.length > 0) {
    throw new Error(`${summary.failed.length} of ${plan.length} files refused or missing:\n${summary.failed.map((f) => `  ${f.message}`).join('\n')}`);
  }
  const found = resolveDataDir(repoRoot);
  if (found.dir !== out) console.log(`The dev server and tests read ${found.dir} (${found.source}); use these clips with MOCAP_DATA_DIR=${out}`);
}

export function describe(summary: FetchSummary): string {
  const counts = [`${summary.fetched.length} fetched`, `${summary.present.length} already there`];
  if (summary.failed.length > 0) counts.push(`${summary.failed.length} failed`);
  return `${summary.dir}: ${counts.join(', ')}; ${megabytes(summary.bytes)} downloaded in ${summary.seconds.toFixed(1)} s`;
}

/** One rewritten line on a terminal; a line per finished file otherwise (CI logs, pipes). */
function progressPrinter(files: number): { onEvent: (event: FetchEvent) => void; end: () => void } {
  const tty = process.stderr.isTTY === true;
  let shown = false;
  return {
    onEvent(event) {
      if (event.kind === 'start') return;
      const position = `[${event.index + 1}/${files}] ${event.file}`;
      if (event.kind === 'progress') {
        if (!tty) return;
        const of = event.total === null ? '' : ` of ${megabytes(event.total)}`;
        process.stderr.write(`\r\x1b[K${position} ${megabytes(event.received)}${of} · ${megabytes(event.bytesSoFar)} this run`);
        shown = true;
        return;
      }
      if (tty && shown) process.stderr.write('\r\x1b[K');
      shown = false;
      const line = event.state === 'failed' ? `${position}: ${event.message}` : `${position} ${event.state === 'present' ? 'already there' : 'ok'} (${megabytes(event.bytes)})`;
      process.stderr.write(`${line}\n`);
    },
    end() {
      if (tty && shown) process.stderr.write('\n');
    },
  };
}

export function megabytes(bytes: number): string {
  return `${(bytes / 1e6).toFixed(bytes < 1e6 ? 2 : 1)} MB`;
}

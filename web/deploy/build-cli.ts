/**
 * `npm run build:study -- --out DIR [--mode test] PROTOCOL.json…` and
 * `npm run build -- [--out DIR] [--mode test] [--clips CLIP…]` (the playground, default
 * `dist/`): one site folder each, as web/deploy/DEPLOY.md describes.
 */
import path from 'node:path';
import { parseArgs } from 'node:util';
import { chooseDataDir } from '../server/data-dir.ts';
import { buildSite, type SiteSummary } from './build-site.ts';

const USAGE = `usage:
  npm run build:study -- --out DIR [--mode test] PROTOCOL.json…
  npm run build -- [--out DIR] [--mode test] [--clips CLIP…]   (CLIP: a data-folder path, e.g. asf-amc/02/02_01.amc)`;

export async function main(args: string[], repoRoot: string): Promise<void> {
  const [kind, ...rest] = args;
  if (kind !== 'study' && kind !== 'playground') throw new Error(USAGE);
  let parsed;
  try {
    parsed = parseArgs({
      args: rest,
      allowPositionals: true,
      options: { out: { type: 'string' }, mode: { type: 'string', default: 'production' }, clips: { type: 'string', multiple: true } },
    });
  } catch (error) {
    throw new Error(`${error instanceof Error ? error.message : String(error)}\n${USAGE}`);
  }
  const { values, positionals } = parsed;
  if (values.mode !== 'production' && values.mode !== 'test') throw new Error(`--mode must be production or test\n${USAGE}`);
  // `--clips a b` : parseArgs takes one value per flag; the rest of a playground build's positionals are clips too.
  const clips = [...(values.clips ?? []), ...(kind === 'playground' ? positionals : [])];
  if (kind === 'study' && (values.out === undefined || positionals.length === 0)) throw new Error(`build:study needs --out DIR and at least one protocol file\n${USAGE}`);
  const out = path.resolve(values.out ?? path.join(repoRoot, 'dist'));
  const data = chooseDataDir(repoRoot);
  const summary = await buildSite({
    repoRoot,
    out,
    mode: values.mode,
    protocolFiles: kind === 'study' ? positionals : [],
    clips,
    dataDir: data.dir,
    log: (line) => console.log(line),
  });
  report(summary);
}

function report(summary: SiteSummary): void {
  const mb = (bytes: number) => `${(bytes / 1e6).toFixed(2)} MB`;
  console.log(`wrote ${summary.out}: ${mb(summary.totalBytes)} in all, ${summary.clips} clip(s), ${summary.manifest.protocols.length} protocol(s), mode ${summary.manifest.mode}`);
  for (const [id, bytes] of Object.entries(summary.beforeFirstTrial)) {
    console.log(`  ${id}: ${mb(bytes)} before the first trial (app and codec, protocol, clips, database)`);
  }
  console.log('Serve the folder from any static host at any path, or: npm run serve:study -- ' + summary.out + ' --port 8080 --db results.sqlite');
}

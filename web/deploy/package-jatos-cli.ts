/**
 * `npm run package:jatos -- --out FILE.jzip [--mode test] PROTOCOL.json…`: a JATOS 3.x study
 * archive of the listed protocols, one component each (jatos-package.ts). Import it in JATOS
 * with "Import study".
 */
import path from 'node:path';
import { parseArgs } from 'node:util';
import { chooseDataDir } from '../server/data-dir.ts';
import { packageJatos } from './jatos-package.ts';

const USAGE = 'usage: npm run package:jatos -- --out FILE.jzip [--mode test] PROTOCOL.json…';

export async function main(args: string[], repoRoot: string): Promise<void> {
  let parsed;
  try {
    parsed = parseArgs({ args, allowPositionals: true, options: { out: { type: 'string' }, mode: { type: 'string', default: 'production' } } });
  } catch (error) {
    throw new Error(`${error instanceof Error ? error.message : String(error)}\n${USAGE}`);
  }
  const { values, positionals } = parsed;
  if (values.mode !== 'production' && values.mode !== 'test') throw new Error(`--mode must be production or test\n${USAGE}`);
  if (values.out === undefined || positionals.length === 0) throw new Error(`package:jatos needs --out FILE.jzip and at least one protocol file\n${USAGE}`);
  const summary = await packageJatos({
    repoRoot,
    out: path.resolve(values.out),
    mode: values.mode,
    protocolFiles: positionals,
    dataDir: chooseDataDir(repoRoot).dir,
    log: (line) => console.log(line),
  });
  console.log(`wrote ${summary.out}: ${(summary.bytes / 1e6).toFixed(2)} MB, study "${summary.study.title}" (uuid ${summary.study.uuid}, folder ${summary.study.dirName})`);
  for (const [i, c] of summary.study.componentList.entries()) console.log(`  component ${i + 1}: ${c.title} ${c.jsonData}`);
  console.log('In JATOS: Study → Import study → choose the file; then make a study link (e.g. "General Multiple") and add &PROLIFIC_PID=… etc. as needed.');
}

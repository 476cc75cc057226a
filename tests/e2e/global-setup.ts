/**
 * Builds the test-mode study folder the deployment specs serve, once per run, through the
 * same command a researcher types (`npm run build:study -- --out DIR --mode test …`).
 */
import { spawnSync } from 'node:child_process';
import path from 'node:path';
import { hasMocapData, repoRoot } from '../data-dir.ts';
import { STUDY_BUILD_DIR, STUDY_BUILD_PROTOCOLS } from './deploy-helpers.ts';

export default function globalSetup(): void {
  if (!hasMocapData) return;
  const started = Date.now();
  const result = spawnSync(
    process.execPath,
    [path.join(repoRoot, 'web', 'run-ts.mjs'), 'web/deploy/build-cli.ts', 'study', '--out', STUDY_BUILD_DIR, '--mode', 'test', ...STUDY_BUILD_PROTOCOLS],
    { cwd: repoRoot, encoding: 'utf8' },
  );
  if (result.status !== 0) throw new Error(`build:study failed:\n${result.stdout}\n${result.stderr}`);
  console.log(`${result.stdout.trim()}\n(build:study took ${((Date.now() - started) / 1000).toFixed(0)} s)`);
}

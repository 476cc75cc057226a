#!/usr/bin/env node
// `npm run soak [-- SESSIONS]`: the long run of the kill/resume/receiver-outage test
// (tests/e2e/study-kill-resume.spec.ts; the suite runs 7 sessions), default 120 sessions,
// then prints its counts from test-results/kill-resume-summary.json.
import { spawnSync } from 'node:child_process';
import { existsSync, readFileSync, rmSync } from 'node:fs';
import path from 'node:path';
import { fileURLToPath } from 'node:url';

const repoRoot = path.resolve(path.dirname(fileURLToPath(import.meta.url)), '..', '..');
const sessions = process.argv[2] ?? '120';
if (!/^\d+$/.test(sessions)) {
  console.error('usage: npm run soak [-- SESSIONS]');
  process.exit(2);
}
const summaryFile = path.join(repoRoot, 'test-results', 'kill-resume-summary.json');
rmSync(summaryFile, { force: true });
const started = Date.now();
const run = spawnSync(
  path.join(repoRoot, 'node_modules', '.bin', 'playwright'),
  ['test', '--config', 'tests/playwright.config.ts', 'tests/e2e/study-kill-resume.spec.ts', '--reporter=list'],
  { cwd: repoRoot, stdio: 'inherit', env: { ...process.env, KILL_RESUME_SESSIONS: sessions } },
);
console.log(`\nsoak: ${sessions} sessions in ${((Date.now() - started) / 60_000).toFixed(1)} min`);
console.log(existsSync(summaryFile) ? readFileSync(summaryFile, 'utf8') : 'no summary: the run stopped before its counts (see above)');
process.exit(run.status ?? 1);

#!/usr/bin/env node
// Runs every check in order — Rust tests, native CLI and WASM builds, type check, Vitest,
// Playwright — streaming each runner's output, then closes with one plain line
// `N passed, N failed` summed over all runners. Exits non-zero if anything failed.
import { spawn } from 'node:child_process';
import { mkdirSync, readFileSync, rmSync } from 'node:fs';
import path from 'node:path';
import { fileURLToPath } from 'node:url';
import { missingDataAdvice, resolveDataDir } from '../web/server/mocap-data-dir.mjs';

const repoRoot = path.resolve(path.dirname(fileURLToPath(import.meta.url)), '..');
const wasmDir = path.join(repoRoot, 'wasm');
const reportsDir = path.join(repoRoot, 'test-results');
const vitestReport = path.join(reportsDir, 'vitest.json');
const playwrightReport = path.join(reportsDir, 'playwright.json');
const bin = (name) => path.join(repoRoot, 'node_modules', '.bin', name);

// The one data-folder resolution (README "Data"); the Rust tests get its answer through MOCAP_DATA_DIR.
const data = resolveDataDir(repoRoot);
const dataDir = data.dir;
if (!data.exists) {
  const message = `run-all: ${missingDataAdvice(data)}`;
  if (process.env.CI) {
    console.error(`${message} CI needs the real clips.`);
    console.log('0 passed, 1 failed');
    process.exit(1);
  }
  console.warn(`${message}\nrun-all: without them the Rust tests fail and the tests that need real clips are skipped.`);
}
const env = { ...process.env, MOCAP_DATA_DIR: dataDir };

/** cargo prints one `test result:` line per test binary. */
function countCargo(output) {
  const counts = { passed: 0, failed: 0, skipped: 0 };
  for (const m of output.matchAll(/^test result: \w+\. (\d+) passed; (\d+) failed; (\d+) ignored/gm)) {
    counts.passed += Number(m[1]);
    counts.failed += Number(m[2]);
    counts.skipped += Number(m[3]);
  }
  return counts;
}

function countVitest() {
  const r = JSON.parse(readFileSync(vitestReport, 'utf8'));
  return { passed: r.numPassedTests, failed: r.numFailedTests, skipped: r.numPendingTests + (r.numTodoTests ?? 0) };
}

function countPlaywright() {
  const { stats } = JSON.parse(readFileSync(playwrightReport, 'utf8'));
  return { passed: stats.expected + stats.flaky, failed: stats.unexpected, skipped: stats.skipped };
}

const steps = [
  { name: 'cargo test', cmd: 'cargo', args: ['test', '--release'], cwd: wasmDir, captureStdout: true, count: countCargo },
  { name: 'native CLI', cmd: 'cargo', args: ['build', '--release'], cwd: wasmDir },
  { name: 'wasm build', cmd: 'bash', args: [path.join(wasmDir, 'build-wasm.sh')] },
  { name: 'tsc', cmd: bin('tsc'), args: ['--noEmit', '-p', 'tsconfig.json'], needs: ['wasm build'] },
  {
    name: 'vitest',
    cmd: bin('vitest'),
    args: ['run', '--config', 'tests/vitest.config.ts', '--reporter=default', '--reporter=json', `--outputFile.json=${vitestReport}`],
    needs: ['wasm build', 'native CLI'],
    report: vitestReport,
    count: countVitest,
  },
  {
    name: 'playwright',
    cmd: bin('playwright'),
    args: ['test', '--config', 'tests/playwright.config.ts'],
    needs: ['wasm build'],
    report: playwrightReport,
    count: countPlaywright,
  },
];

function run(step) {
  return new Promise((resolve) => {
    const child = spawn(step.cmd, step.args, {
      cwd: step.cwd ?? repoRoot,
      env,
      stdio: ['ignore', step.captureStdout ? 'pipe' : 'inherit', 'inherit'],
    });
    let stdout = '';
    child.stdout?.on('data', (chunk) => {
      process.stdout.write(chunk);
      stdout += chunk;
    });
    child.on('error', (error) => resolve({ code: 127, stdout, error }));
    child.on('close', (code, signal) => resolve({ code: code ?? (signal ? 128 : 1), stdout }));
  });
}

mkdirSync(reportsDir, { recursive: true });
const results = new Map();
const total = { passed: 0, failed: 0, skipped: 0 };

for (const step of steps) {
  const missing = (step.needs ?? []).filter((need) => results.get(need)?.ok !== true);
  if (missing.length > 0) {
    results.set(step.name, { ok: false, note: `not run: needs ${missing.join(', ')}` });
    continue;
  }
  console.log(`\n=== ${step.name}: ${[path.basename(step.cmd), ...step.args].join(' ')}`);
  if (step.report) rmSync(step.report, { force: true });
  const started = Date.now();
  const { code, stdout, error } = await run(step);
  let counts = { passed: 0, failed: 0, skipped: 0 };
  let note = '';
  if (error) note = `could not start: ${error.message}`;
  else if (step.count) {
    try {
      counts = step.count(stdout);
    } catch (parseError) {
      note = `no readable test report (${parseError.message})`;
    }
  }
  // A runner that failed without reporting a failed test (build error, crash) counts as one failure.
  if (code !== 0 && counts.failed === 0) counts.failed = 1;
  for (const key of Object.keys(total)) total[key] += counts[key];
  const seconds = ((Date.now() - started) / 1000).toFixed(1);
  results.set(step.name, { ok: code === 0, counts, note: note || `exit ${code}, ${seconds} s` });
}

console.log('\n=== summary');
for (const step of steps) {
  const r = results.get(step.name);
  const tally = r.counts && step.count ? ` ${r.counts.passed} passed, ${r.counts.failed} failed, ${r.counts.skipped} skipped;` : '';
  console.log(`${r.ok ? 'ok  ' : 'FAIL'} ${step.name}:${tally} ${r.note}`);
}
const allOk = [...results.values()].every((r) => r.ok) && total.failed === 0;
console.log(`${total.passed} passed, ${total.failed} failed${total.skipped > 0 ? `, ${total.skipped} skipped` : ''}`);
process.exit(allOk ? 0 : 1);

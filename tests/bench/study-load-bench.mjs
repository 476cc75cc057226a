#!/usr/bin/env node
/**
 * Study start-up benchmark (not a test): the time from opening the thesis 2AFC link to its
 * first stimulus, cold (a fresh browser context: empty HTTP cache, empty IndexedDB), and the
 * bytes the page downloaded by then — from a `build:study --mode test` folder served by
 * `serve:study` under a sub-path, against the same link on the Vite dev server (text clips,
 * the primitive database trained in the page), measured in turn in the same run. Consent and
 * instructions are clicked at once through the automation hook, so the figure is loading and
 * preparing, not reading.
 *
 *   npm run bench:study            # prints one JSON object
 *   RUNS=9 npm run bench:study
 */
import { spawn, spawnSync } from 'node:child_process';
import { mkdtempSync, rmSync } from 'node:fs';
import { tmpdir } from 'node:os';
import path from 'node:path';
import { fileURLToPath } from 'node:url';
import { chromium } from '@playwright/test';
import { createServer } from 'vite';
import { resolveDataDir } from '../../web/server/mocap-data-dir.mjs';

const repoRoot = path.resolve(path.dirname(fileURLToPath(import.meta.url)), '..', '..');
const RUNS = Number(process.env.RUNS || 5);
const DEV_PORT = Number(process.env.BENCH_PORT || 5192);
const PROTOCOL = '2afc-staircase-et';
const LAUNCH = {
  executablePath: '/usr/bin/chromium',
  args: ['--no-sandbox', '--disable-background-networking', '--disable-component-update', '--disable-sync', '--disable-quic', '--no-first-run', '--use-angle=swiftshader', '--enable-unsafe-swiftshader'],
};

const median = (values) => {
  const sorted = [...values].sort((a, b) => a - b);
  return sorted[Math.floor(sorted.length / 2)];
};

async function devServer() {
  process.env.MOCAP_DATA_DIR = resolveDataDir(repoRoot).dir;
  const server = await createServer({
    configFile: path.join(repoRoot, 'web', 'vite.config.ts'),
    logLevel: 'warn',
    server: { host: '127.0.0.1', port: DEV_PORT, strictPort: true, watch: null, hmr: false },
  });
  await server.listen();
  return { url: `http://127.0.0.1:${DEV_PORT}/`, close: () => server.close() };
}

function buildStudy(out) {
  const run = spawnSync(process.execPath, ['web/run-ts.mjs', 'web/deploy/build-cli.ts', 'study', '--out', out, '--mode', 'test', `study-protocols/${PROTOCOL}.json`], { cwd: repoRoot, encoding: 'utf8' });
  if (run.status !== 0) throw new Error(`build:study failed: ${run.stderr}`);
}

async function studyServer(dir, db) {
  const child = spawn(process.execPath, ['web/run-ts.mjs', 'web/server/serve-study-cli.ts', dir, '--port', '0', '--db', db, '--prefix', '/studies/et/', '--token', 'bench'], { cwd: repoRoot, stdio: ['ignore', 'pipe', 'inherit'] });
  const url = await new Promise((resolve, reject) => {
    let out = '';
    child.stdout.on('data', (chunk) => {
      out += chunk;
      const match = /^serving (\S+)$/m.exec(out);
      if (match) resolve(match[1]);
    });
    child.once('exit', (code) => reject(new Error(`serve:study exited ${code}`)));
  });
  return { url, close: () => child.kill('SIGTERM') };
}

/** One cold start: ms from goto to the first trial's controls, and the bytes downloaded by then. */
async function coldStart(browser, base, participant) {
  const context = await browser.newContext({ viewport: { width: 1280, height: 720 } });
  const page = await context.newPage();
  let bytes = 0;
  page.on('requestfinished', (request) => void request.sizes().then((s) => (bytes += s.responseBodySize + s.responseHeadersSize), () => undefined));
  const started = Date.now();
  await page.goto(`${base}?study=${PROTOCOL}&participant=${participant}&automation=1&fast=1`);
  for (;;) {
    const state = await page.waitForFunction(() => {
      const api = window.__studyAutomation;
      if (api === undefined) return null;
      const trial = api.currentTrial();
      if (trial !== null && trial.ready) return 'trial';
      const phase = api.state().phase;
      return phase === 'consent' || phase === 'instructions' ? phase : null;
    }, null, { timeout: 300_000, polling: 10 });
    const phase = await state.jsonValue();
    if (phase === 'trial') break;
    // A click can miss a page that reloads under it (Vite re-optimising its dependencies on a first visit): look again.
    await page.locator(phase === 'consent' ? '[data-testid="consent-accept"]' : '[data-testid="start"], [data-testid="next"]').first().click({ timeout: 5_000 }).catch(() => undefined);
  }
  const ms = Date.now() - started;
  await context.close();
  return { ms, bytes };
}

const work = mkdtempSync(path.join(tmpdir(), 'study-load-bench-'));
const browser = await chromium.launch(LAUNCH);
let dev;
let built;
try {
  buildStudy(path.join(work, 'build'));
  dev = await devServer();
  built = await studyServer(path.join(work, 'build'), path.join(work, 'results.sqlite'));
  await coldStart(browser, dev.url, 'warm-up'); // Vite transforms the modules once
  const runs = { build: [], dev: [] };
  for (let i = 0; i < RUNS; i++) {
    runs.build.push(await coldStart(browser, built.url, `b${i}`));
    runs.dev.push(await coldStart(browser, dev.url, `d${i}`));
  }
  const summary = (list) => ({ medianMs: median(list.map((r) => r.ms)), minMs: Math.min(...list.map((r) => r.ms)), maxMs: Math.max(...list.map((r) => r.ms)), medianBytes: median(list.map((r) => r.bytes)) });
  const result = {
    protocol: PROTOCOL,
    runs: RUNS,
    build: summary(runs.build),
    devServer: summary(runs.dev),
    // Per pair, so drift in the machine's speed cancels.
    buildOverDevMedian: median(runs.build.map((r, i) => r.ms / runs.dev[i].ms)),
  };
  console.log(JSON.stringify(result, null, 1));
} finally {
  await browser.close();
  built?.close();
  await dev?.close();
  rmSync(work, { recursive: true, force: true });
}

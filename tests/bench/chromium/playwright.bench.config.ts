/**
 * Playwright for the in-browser speed bench only: the test suite's Chromium and launch flags
 * (tests/playwright.config.ts), one Vite dev server on its own port so a bench can run beside
 * `npm test`, and no reports written over the suite's.
 */
import path from 'node:path';
import { defineConfig } from '@playwright/test';
import suite from '../../playwright.config.ts';

export const BENCH_PORT = 5190;
const repoRoot = path.resolve(import.meta.dirname, '..', '..', '..');
const dataDir = path.resolve(repoRoot, process.env.MOCAP_DATA_DIR || path.join('..', 'shared', 'mocap'));

export default defineConfig({
  testDir: '.',
  testMatch: 'wasm-chromium.bench.ts',
  outputDir: path.join(repoRoot, 'bench-results', 'tmp', 'playwright'),
  timeout: 600_000,
  workers: 1,
  retries: 0,
  reporter: [['line']],
  use: { ...suite.use, baseURL: `http://127.0.0.1:${BENCH_PORT}/` },
  webServer: {
    command: `node node_modules/vite/bin/vite.js --config web/vite.config.ts --host 127.0.0.1 --port ${BENCH_PORT} --strictPort --bypass-lock`,
    cwd: repoRoot,
    url: `http://127.0.0.1:${BENCH_PORT}/bench.html`,
    env: { MOCAP_DATA_DIR: dataDir },
    reuseExistingServer: false,
    timeout: 60_000,
    stdout: 'ignore',
    stderr: 'pipe',
  },
});

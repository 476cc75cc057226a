/**
 * Browser tests against the Vite dev server, which Playwright starts and stops itself (a Vite
 * killed by hand can leave its server running). Two servers: one on the real clips, one on an
 * empty folder for the no-data page.
 */
import { mkdirSync } from 'node:fs';
import { tmpdir } from 'node:os';
import path from 'node:path';
import { fileURLToPath } from 'node:url';
import { defineConfig } from '@playwright/test';
import { resolveDataDir } from '../web/server/mocap-data-dir.mjs';

const repoRoot = path.resolve(path.dirname(fileURLToPath(import.meta.url)), '..');
const dataDir = resolveDataDir(repoRoot).dir;
export const EMPTY_DATA_DIR = path.join(tmpdir(), 'mocap-lab-empty-data');
mkdirSync(EMPTY_DATA_DIR, { recursive: true });

export const PORTS = { withData: 5180, withoutData: 5181 };

/** `--bypass-lock`: Vite 8 refuses a second dev server per project, and we run two (plus `npm start`). */
function devServer(port: number, mocapDataDir: string) {
  return {
    command: `node node_modules/vite/bin/vite.js --config web/vite.config.ts --host 127.0.0.1 --port ${port} --strictPort --bypass-lock`,
    cwd: repoRoot,
    url: `http://127.0.0.1:${port}/`,
    env: { MOCAP_DATA_DIR: mocapDataDir },
    reuseExistingServer: false,
    timeout: 60_000,
    stdout: 'ignore' as const,
    stderr: 'pipe' as const,
  };
}

export default defineConfig({
  testDir: 'e2e',
  // The study build folder the deployment specs serve (tests/e2e/deploy-helpers.ts).
  globalSetup: './e2e/global-setup.ts',
  outputDir: path.join(repoRoot, 'test-results', 'playwright'),
  timeout: 90_000,
  expect: { timeout: 30_000 },
  workers: 1,
  retries: 0,
  forbidOnly: !!process.env.CI,
  reporter: [['list'], ['json', { outputFile: path.join(repoRoot, 'test-results', 'playwright.json') }]],
  use: {
    baseURL: `http://127.0.0.1:${PORTS.withData}/`,
    viewport: { width: 1280, height: 720 },
    launchOptions: {
      executablePath: '/usr/bin/chromium',
      args: [
        '--no-sandbox',
        '--disable-background-networking',
        '--disable-component-update',
        '--disable-sync',
        '--disable-quic',
        '--no-first-run',
        '--use-angle=swiftshader',
        '--enable-unsafe-swiftshader',
      ],
    },
  },
  webServer: [devServer(PORTS.withData, dataDir), devServer(PORTS.withoutData, EMPTY_DATA_DIR)],
});

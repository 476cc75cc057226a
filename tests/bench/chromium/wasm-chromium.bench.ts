/**
 * Drives web/bench.html in headless Chromium once per WASM flavour (plain and SIMD) and writes
 * what the page measured to `$BENCH_OUT_DIR/wasm-chromium-<flavour>.json`.
 */
import { existsSync, mkdirSync, readFileSync, writeFileSync } from 'node:fs';
import path from 'node:path';
import { expect, test } from '@playwright/test';

const repoRoot = path.resolve(import.meta.dirname, '..', '..', '..');
const outDir = process.env.BENCH_OUT_DIR ?? path.join(repoRoot, 'bench-results', 'tmp');
const measureMs = process.env.BENCH_MEASURE_MS ?? '300';

const FLAVOURS = [
  { name: 'baseline', pkg: path.join(repoRoot, 'wasm', 'pkg', 'mocap_codec.js') },
  { name: 'simd', pkg: path.join(repoRoot, 'wasm', 'pkg', 'simd', 'mocap_codec.js') },
];

for (const flavour of FLAVOURS) {
  test(`wasm speed in Chromium (${flavour.name})`, async ({ page }) => {
    test.skip(!existsSync(flavour.pkg), `${flavour.pkg} not built`);
    const errors: string[] = [];
    page.on('pageerror', (e) => errors.push(e.message));
    // The primitive database run-bench.mjs built, if any (primitives is skipped without one),
    // served to the page from the file wherever it is.
    const databaseFile = process.env.MOCAP_BENCH_DB;
    if (databaseFile) await page.route((url) => url.pathname === '/bench-primitives.mpdb', (route) => route.fulfill({ body: readFileSync(databaseFile) }));
    const database = databaseFile ? '&db=/bench-primitives.mpdb' : '';
    await page.goto(`/bench.html?pkg=${encodeURIComponent(`/@fs${flavour.pkg}`)}&ms=${measureMs}${database}`);
    const status = page.getByTestId('bench-status');
    await expect(status).not.toHaveText('Running…', { timeout: 540_000 });
    await expect(status).toHaveText('Done');
    expect(errors).toEqual([]);
    const result = JSON.parse((await page.getByTestId('bench-result').textContent()) ?? '{}');
    mkdirSync(outDir, { recursive: true });
    writeFileSync(path.join(outDir, `wasm-chromium-${flavour.name}.json`), JSON.stringify({ flavour: flavour.name, ...result }));
  });
}

/**
 * A fresh clone's first minute: a dev server that finds no clips (MOCAP_DATA_DIR unset,
 * MOCAP_SKIP_SHARED=1 hides ../shared/mocap, XDG_CACHE_HOME points the fetch cache at an empty
 * temp folder) offers "Get the CMU sample clips"; the fetch it runs comes from a local mirror
 * of CMU's and GitHub's layouts (tests/mocap-mirror.ts; MOCAP_CMU_MIRROR / MOCAP_BVH_MIRROR),
 * then the playground lists and plays the clips and the thesis 2AFC protocol reaches consent.
 */
import { spawn, type ChildProcess } from 'node:child_process';
import { mkdtempSync, readFileSync, rmSync } from 'node:fs';
import { tmpdir } from 'node:os';
import path from 'node:path';
import { expect, test } from '@playwright/test';
import type { ClipMetadataFile } from '../../web/src/library/clip-metadata.ts';
import { hasMocapData, mocapDataDir, repoRoot } from '../data-dir.ts';
import { startMirror, type Mirror } from '../mocap-mirror.ts';
import { openLibraryClip, watchForErrors } from './playground-helpers.ts';

test.skip(!hasMocapData, 'the local mirror serves the shared clips (MOCAP_DATA_DIR or ../shared/mocap)');

const PORT = 5182;
const BASE = `http://127.0.0.1:${PORT}/`;
const table = JSON.parse(readFileSync(path.join(repoRoot, 'public', 'cmu-clip-metadata.json'), 'utf8')) as ClipMetadataFile;
let mirror: Mirror;
let vite: ChildProcess;
let cacheHome: string;

test.beforeAll(async () => {
  mirror = await startMirror(mocapDataDir, table);
  cacheHome = mkdtempSync(path.join(tmpdir(), 'mocap-fresh-clone-'));
  const env: NodeJS.ProcessEnv = { ...process.env, MOCAP_SKIP_SHARED: '1', XDG_CACHE_HOME: cacheHome, MOCAP_CMU_MIRROR: mirror.cmu, MOCAP_BVH_MIRROR: mirror.github };
  delete env.MOCAP_DATA_DIR;
  vite = spawn(process.execPath, ['node_modules/vite/bin/vite.js', '--config', 'web/vite.config.ts', '--host', '127.0.0.1', '--port', String(PORT), '--strictPort', '--bypass-lock'], { cwd: repoRoot, env, stdio: 'ignore' });
  await expect.poll(() => fetch(BASE).then((r) => r.ok, () => false), { timeout: 30_000, message: `vite on ${BASE}` }).toBe(true);
});

test.afterAll(async () => {
  vite?.kill();
  await mirror?.close();
  rmSync(cacheHome, { recursive: true, force: true });
});

test('no data: fetch from the page, then the playground plays a clip and the thesis protocol reaches consent', async ({ page }) => {
  const errors = watchForErrors(page);
  await page.goto(BASE);
  await expect(page.getByTestId('status')).toContainText('npm run data -- fetch');
  await expect(page.getByTestId('clip-select')).toBeDisabled();
  const offer = page.getByTestId('sample-fetch');
  await expect(offer).toContainText('NSF EIA-0196217');
  await expect(offer).toContainText(path.join(cacheHome, 'mocap-perception-lab'));

  await page.getByTestId('sample-fetch-start').click();
  await expect(page.getByTestId('sample-fetch-progress')).toContainText(/MB/);
  await expect(page.getByTestId('clip-select')).toBeEnabled();
  await expect(offer).toHaveCount(0);
  const listed = await page.getByTestId('clip-select').locator('option').evaluateAll((options) => options.map((o) => (o as HTMLOptionElement).value).filter((v) => v !== ''));
  expect(listed.sort()).toEqual(Object.keys(table.clips).map((id) => `data:${id}`).sort());
  await expect(page.getByTestId('status')).toContainText('21 clips in the data folder “mocap-perception-lab”');

  await openLibraryClip(page, 'bvh/94_01.bvh', 3602);
  const first = await page.evaluate(() => window.__playground!.clockFrame());
  await expect.poll(() => page.evaluate(() => window.__playground!.clockFrame()), { message: 'the clip plays' }).not.toBe(first);

  await page.goto(`${BASE}?study=2afc-staircase-et&participant=p1`);
  // The thesis protocols warn, not refuse, on a software renderer such as this machine's SwiftShader.
  await expect(page.getByTestId('preflight-warning-software-renderer')).toContainText('without the graphics card', { timeout: 30_000 });
  await page.getByTestId('preflight-continue').click();
  await expect(page.getByTestId('study-error')).toHaveCount(0);
  await expect(page.getByTestId('consent-accept')).toBeVisible({ timeout: 60_000 });
  expect(errors).toEqual([]);
});

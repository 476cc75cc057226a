/**
 * The `primitives` codec in the playground: without a database it offers to build one; the
 * database trained in the browser on the thesis clips (02_02 + 61_04) makes the Et knob work
 * like any other codec's, and a database file loads through the file input.
 */
import { execFileSync } from 'node:child_process';
import { mkdtempSync, rmSync } from 'node:fs';
import { tmpdir } from 'node:os';
import path from 'node:path';
import { expect, test } from '@playwright/test';
import { hasMocapData, mocapFile, repoRoot } from '../data-dir.ts';
import { figures, openLibraryClip, watchForErrors } from './playground-helpers.ts';

test.skip(!hasMocapData, 'needs MOCAP_DATA_DIR');

test('builds the thesis database in the browser; the Et knob changes CR and error', async ({ page }) => {
  test.setTimeout(120_000);
  const errors = watchForErrors(page);
  await page.goto('/');
  await openLibraryClip(page, 'asf-amc/02/02_01.amc', 343);
  await page.getByTestId('codec-select').selectOption('primitives');
  await expect(page.getByTestId('primitive-db-status')).toContainText('No primitive database loaded');
  await expect(page.getByTestId('status')).toContainText('Build or load a primitive database');
  await expect(page.getByTestId('error-message')).toBeHidden();

  await page.getByTestId('primitive-db-build').click();
  await expect(page.getByTestId('primitive-db-status')).toContainText('trained on 02_02 + 61_04', { timeout: 60_000 });
  await expect(page.getByTestId('status')).toContainText(' primitives et=0.01 ');
  await expect(page.getByTestId('figure-cr')).toHaveText(/^\d+(\.\d+)?:1$/);
  const before = await figures(page);

  await page.getByTestId('alpha-slider').fill('1000');
  await expect.poll(async () => (await figures(page)).cr, { message: 'primitives CR' }).not.toBe(before.cr);
  const after = await figures(page);
  expect(after.mean).not.toBe(before.mean);
  // A larger Et lets each joint stray further: more compression, more error.
  expect(parseFloat(after.cr)).toBeGreaterThan(parseFloat(before.cr));
  expect(parseFloat(after.mean)).toBeGreaterThan(parseFloat(before.mean));
  await expect(page.getByTestId('error-message')).toBeHidden();
  expect(errors).toEqual([]);
});

test('loads a database file made by `mocap-codec db build`; a damaged file is refused', async ({ page }) => {
  const scratch = mkdtempSync(path.join(tmpdir(), 'playground-db-'));
  try {
    const db = path.join(scratch, 'thesis.db');
    const cli = path.join(repoRoot, 'wasm', 'target', 'release', 'mocap-codec');
    execFileSync(cli, ['db', 'build', '--train', mocapFile('asf-amc/02/02_02.amc'), mocapFile('asf-amc/61/61_04.amc'), '-o', db], { stdio: 'pipe' });
    await page.goto('/');
    await openLibraryClip(page, 'asf-amc/02/02_01.amc', 343);
    await page.getByTestId('codec-select').selectOption('primitives');
    await page.getByTestId('primitive-db-file').setInputFiles({ name: 'bad.db', mimeType: 'application/octet-stream', buffer: Buffer.from('not a database') });
    await expect(page.getByTestId('primitive-db-status')).toContainText('Could not load a primitive database');
    await expect(page.getByTestId('primitive-db-status')).toContainText('No primitive database loaded');

    await page.getByTestId('primitive-db-file').setInputFiles(db);
    await expect(page.getByTestId('primitive-db-status')).toContainText('trained on 02_02 + 61_04');
    await expect(page.getByTestId('status')).toContainText(' primitives et=');
    await expect(page.getByTestId('figure-cr')).toHaveText(/^\d+(\.\d+)?:1$/);
  } finally {
    rmSync(scratch, { recursive: true, force: true });
  }
});

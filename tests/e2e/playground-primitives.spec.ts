/**
 * The `primitives` codec in the playground: without a database it offers to build one; the
 * database trained in the browser on the thesis clips (02_02 + 61_04) makes the Et knob work
 * like any other codec's, and a database file loads through the file input. On a long clip
 * the knob first shows a window of frames at the playhead (the whole clip takes seconds), then
 * the whole clip's encode.
 */
import { execFileSync } from 'node:child_process';
import { mkdtempSync, rmSync } from 'node:fs';
import { tmpdir } from 'node:os';
import path from 'node:path';
import { expect, test } from '@playwright/test';
import { hasMocapData, mocapFile, repoRoot } from '../data-dir.ts';
import { figures, openLibraryClip, expectRecordedStatuses, recordStatuses, statusSeen, watchForErrors } from './playground-helpers.ts';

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

test('on a long clip, a moving Et knob previews a window at the playhead, then the whole clip is encoded', async ({ page }) => {
  test.setTimeout(180_000);
  const errors = watchForErrors(page);
  await page.goto('/');
  await openLibraryClip(page, 'asf-amc/01/01_04.amc', 4298);
  await page.getByTestId('codec-select').selectOption('primitives');
  await page.getByTestId('primitive-db-build').click();
  const status = page.getByTestId('status');
  // The first Et is encoded whole (seconds for 4 298 frames), which measures the codec's speed.
  await expect(status).toContainText(' primitives et=0.01 decoded in', { timeout: 120_000 });
  await expect(page.getByTestId('figure-cr')).toHaveText(/^\d+(\.\d+)?:1$/);
  const before = await figures(page);

  await page.getByTestId('frame-scrubber').fill('2000'); // scrubbing pauses at that frame
  await recordStatuses(page);
  await page.getByTestId('alpha-slider').fill('600');
  // Read off the recorded statuses: the preview's stands only until the direct encode.
  const shown = await statusSeen(page, /preview of frames (\d+)–(\d+)/);
  const [, first, last] = shown.match;
  expect(Number(first)).toBeLessThanOrEqual(2000);
  expect(Number(last)).toBeGreaterThanOrEqual(2000);
  expect(Number(last)).toBeLessThan(4297); // a window, not the clip
  // Until the full encode, the whole-clip figures are the previous encode's, marked stale.
  expect(shown.stale).toBe(true);
  expect(shown.cr).toBe(before.cr);

  await expect(status).toContainText(`encoded directly (its preview of frames ${first}–${last} was on screen after`, { timeout: 120_000 });
  // The window's own figures, shown between unless the direct encode was asked first.
  const windowOnly = /preview of frames \d+–\d+ \(window only: [\d.]+:1, mean error .+; the figures below are the previous full encode's\) shown after \d+ ms; the full encode follows when the knob rests/;
  await expectRecordedStatuses(page, 'window only', windowOnly);
  await expect(page.getByTestId('figure-cr')).not.toHaveAttribute('data-stale', 'true');
  const after = await figures(page);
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

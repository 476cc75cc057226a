/**
 * The crowd view (thesis § 6.5): characters share one budget by distance, nearest most, or one
 * on-screen error, farther ones looser; the table shows each one's rate and error; moving the
 * camera re-shares.
 */
import { expect, test, type Page } from '@playwright/test';
import { hasMocapData } from '../data-dir.ts';
import { openLibraryClip, watchForErrors } from './playground-helpers.ts';

test.skip(!hasMocapData, 'needs MOCAP_DATA_DIR');

async function crowdRows(page: Page): Promise<Array<{ distanceM: number; kbps: number; errCm: number; boundCm: number; worstCm: number }>> {
  const rows = await page.getByTestId('crowd-table').locator('tbody tr').all();
  return Promise.all(
    rows.map(async (row) => {
      const cells = (await row.locator('td').allTextContents()).map(Number);
      return { distanceM: cells[1], kbps: cells[2], errCm: cells[3], boundCm: cells[5], worstCm: cells[6] };
    }),
  );
}

test('characters share the budget by distance and the camera moves it', async ({ page }) => {
  const errors = watchForErrors(page);
  await page.goto('/');
  await openLibraryClip(page, 'asf-amc/02/02_01.amc', 343);
  await page.getByTestId('crowd-section').locator('summary').click();
  await page.getByTestId('crowd-count').fill('4');
  await page.getByTestId('crowd-kbps').fill('20');
  await page.getByTestId('crowd-start').click();
  await expect(page.getByTestId('crowd-table').locator('tbody tr')).toHaveCount(4);
  await expect(page.getByTestId('crowd-realtime')).toContainText(/share 20\.0 of 20 kbit\/s \(cuts of one \w+ stream\)\. One core decodes \d+ such characters in real time/);

  const before = await crowdRows(page);
  // Nearest gets most: kbps falls as distance grows (eq. 6.4: B_k ∝ d_0 / d_k).
  const byDistance = [...before].sort((a, b) => a.distanceM - b.distanceM);
  for (let k = 1; k < byDistance.length; k++) expect(byDistance[k].kbps).toBeLessThan(byDistance[k - 1].kbps);
  expect(byDistance[0].kbps / byDistance[1].kbps).toBeCloseTo(byDistance[1].distanceM / byDistance[0].distanceM, 1);
  // Less rate, more error.
  expect(byDistance[byDistance.length - 1].errCm).toBeGreaterThan(byDistance[0].errCm);

  // Scroll out: distances grow more evenly, so the shares move towards equal.
  const canvas = page.getByTestId('crowd-canvas');
  await canvas.hover();
  for (let i = 0; i < 5; i++) await page.mouse.wheel(0, 400);
  await expect.poll(async () => (await crowdRows(page))[0].kbps).not.toBe(before[0].kbps);
  const after = await crowdRows(page);
  const spread = (rows: typeof after) => Math.max(...rows.map((r) => r.kbps)) / Math.min(...rows.map((r) => r.kbps));
  expect(spread(after)).toBeLessThan(spread(before));
  expect(errors).toEqual([]);
});

test('with one on-screen error, farther characters get looser bounds, each held', async ({ page }) => {
  const errors = watchForErrors(page);
  await page.goto('/');
  await openLibraryClip(page, 'asf-amc/02/02_01.amc', 343);
  await page.getByTestId('crowd-section').locator('summary').click();
  await page.getByTestId('crowd-count').fill('4');
  await page.getByTestId('crowd-share').selectOption('error');
  await expect(page.getByTestId('crowd-kbps')).toBeHidden();
  await page.getByTestId('crowd-bound').fill('0.5');
  await page.getByTestId('crowd-start').click();
  await expect(page.getByTestId('crowd-table').locator('tbody tr')).toHaveCount(4);
  await expect(page.getByTestId('crowd-realtime')).toContainText(/each within its bound \(\w+; the nearest 0\.5 cm/);

  const before = [...(await crowdRows(page))].sort((a, b) => a.distanceM - b.distanceM);
  expect(before[0].boundCm).toBe(0.5);
  for (const row of before) {
    // The bound follows distance, rounded down to a quarter octave; the worst error stays inside it.
    const ratio = row.distanceM / before[0].distanceM;
    expect(row.boundCm).toBeLessThanOrEqual(0.5 * ratio + 1e-3);
    expect(row.boundCm).toBeGreaterThan((0.5 * ratio) / 2 ** 0.25 - 1e-3);
    expect(row.worstCm).toBeLessThanOrEqual(row.boundCm);
  }
  // A looser bound, fewer bits.
  expect(before[before.length - 1].kbps).toBeLessThan(before[0].kbps);

  // Scroll out: the distances' ratios shrink, and so do the farther characters' bounds.
  const canvas = page.getByTestId('crowd-canvas');
  await canvas.hover();
  for (let i = 0; i < 5; i++) await page.mouse.wheel(0, 400);
  await expect.poll(async () => Math.max(...(await crowdRows(page)).map((r) => r.boundCm))).toBeLessThan(before[before.length - 1].boundCm);
  expect(errors).toEqual([]);
});

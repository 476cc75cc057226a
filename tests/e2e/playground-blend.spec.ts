/**
 * Joining clips in the playground (thesis ch. 4, `blendClips` in the worker): a loop of a walk
 * and a walk joined to another of the same subject become the playground's clip — played,
 * coded with its figures, exported, marked on the timeline, then replaced by a pick — and a
 * join the codec refuses (skeletons differ, a transition too long) says why and breaks nothing.
 */
import { readFileSync } from 'node:fs';
import { expect, test, type Page } from '@playwright/test';
import { hasMocapData } from '../data-dir.ts';
import { figures, openLibraryClip, watchForErrors } from './playground-helpers.ts';

test.skip(!hasMocapData, 'needs MOCAP_DATA_DIR');

const WALK = { id: 'asf-amc/02/02_01.amc', name: '02_01', frames: 343 };
const WALK2 = { id: 'asf-amc/02/02_02.amc', name: '02_02', frames: 298 };
const BVH = 'bvh/131_01.bvh';

interface Placed {
  from: number;
  to: number;
  frames: number;
}

/** Joins the current clip to `thenKey` and reads back where the transition went. */
async function join(page: Page, thenKey: string): Promise<Placed> {
  await page.getByTestId('blend-then').selectOption(thenKey);
  await page.getByTestId('blend-join').click();
  const summary = page.getByTestId('blend-summary');
  await expect(summary).toContainText('joined in');
  const match = /A frame (\d+) → (?:back to )?B frame (\d+) over (\d+) transition frames/.exec((await summary.textContent()) ?? '');
  expect(match, 'the summary names the transition').not.toBeNull();
  const [from, to, frames] = match!.slice(1).map(Number);
  return { from, to, frames };
}

async function clockFrame(page: Page): Promise<number> {
  return page.evaluate(() => window.__playground!.clockFrame());
}

test('a walk joined to itself loops: frame count, status, timeline mark, playback, figures', async ({ page }) => {
  const errors = watchForErrors(page);
  await page.goto('/');
  await openLibraryClip(page, WALK.id, WALK.frames);
  // A quarter of the primitives codec's default segment (32 frames), read from codecList().
  await expect(page.getByTestId('blend-frames')).toHaveValue('8');
  await expect(page.getByTestId('blend-then').locator('option:checked')).toHaveText(`${WALK.name} itself (loop)`);

  const placed = await join(page, `data:${WALK.id}`);
  expect(placed.frames).toBe(8);
  expect(placed.from - placed.to).toBeGreaterThanOrEqual(Math.floor(WALK.frames / 2)); // a loop jumps back
  const total = placed.from + (WALK.frames - placed.to);
  const status = page.getByTestId('status');
  await expect(status).toContainText(`${WALK.name} loop: ${total} frames`);
  await expect(status).toContainText(`joined: A frame ${placed.from} → back to B frame ${placed.to} over 8 transition frames`);
  await expect(status).toContainText(/eq\. 4\.3 distance \d+(\.\d)? cm/);
  await expect(page.getByTestId('clip-select').locator('option:checked')).toHaveText(`${WALK.name} loop`);
  await expect(page.getByTestId('frame-scrubber')).toHaveAttribute('max', String(total - 1));
  const mark = page.getByTestId('transition-mark');
  await expect(mark).toBeVisible();
  await expect(mark).toHaveAttribute('data-from-frame', String(placed.from));

  // The joined clip is coded like any clip: the status and figures follow its decode.
  await expect(status).toContainText(new RegExp(`^${WALK.name} loop: ${total} frames.* · wavelet alpha=[\\d.]+ decoded in`));
  await expect(page.getByTestId('figure-cr')).toHaveText(/^\d+(\.\d+)?:1$/);
  // And it plays.
  const first = await clockFrame(page);
  await expect.poll(() => clockFrame(page)).not.toBe(first);
  expect(errors).toEqual([]);
});

test('"then" follows the clip: the loop stays the loop when the clip changes, a clip picked there stays picked', async ({ page }) => {
  const errors = watchForErrors(page);
  const then = page.getByTestId('blend-then').locator('option:checked');
  await page.goto('/');
  await openLibraryClip(page, WALK.id, WALK.frames);
  await expect(then).toHaveText(`${WALK.name} itself (loop)`);
  // The previous clip "itself" would otherwise become a join with that clip.
  await openLibraryClip(page, WALK2.id, WALK2.frames);
  await expect(then).toHaveText(`${WALK2.name} itself (loop)`);
  await page.getByTestId('blend-then').selectOption(`data:${WALK.id}`);
  await openLibraryClip(page, 'asf-amc/09/09_06.amc', 141);
  await expect(page.getByTestId('blend-then')).toHaveValue(`data:${WALK.id}`);
  expect(errors).toEqual([]);
});

test('02_01 → 02_02 (same skeleton): coded with another codec, exported, then replaced by a pick', async ({ page }) => {
  const errors = watchForErrors(page);
  await page.goto('/');
  await openLibraryClip(page, WALK.id, WALK.frames);
  const sameSkeleton = page.getByTestId('blend-then').locator('optgroup[label="Same skeleton (02.asf)"] option');
  await expect(sameSkeleton).toHaveText([`${WALK2.name} (${WALK2.id})`]);

  const placed = await join(page, `data:${WALK2.id}`);
  const total = placed.from + (WALK2.frames - placed.to);
  const status = page.getByTestId('status');
  await expect(status).toContainText(`${WALK.name} → ${WALK2.name}: ${total} frames`);
  await expect(status).toContainText(`A frame ${placed.from} → B frame ${placed.to} over 8 transition frames`);
  await expect(status).toContainText(new RegExp(`^${WALK.name} → ${WALK2.name}: ${total} frames.* · wavelet alpha=[\\d.]+ decoded in`));
  await expect(page.getByTestId('figure-cr')).toHaveText(/^\d+(\.\d+)?:1$/);

  const wavelet = await figures(page);
  await page.getByTestId('codec-select').selectOption('spiht');
  await expect(status).toContainText(`${WALK.name} → ${WALK2.name}: ${total} frames`);
  // The picture's own encode (a cut of one encode is followed by the direct encode), then its figures.
  await expect(status).toContainText(/spiht cr=[\d.]+ (decoded in|encoded directly)/);
  await expect.poll(async () => (await figures(page)).cr).not.toBe(wavelet.cr);
  await expect(page.getByTestId('figure-cr')).toHaveText(/^\d+(\.\d+)?:1$/);
  await expect(page.getByTestId('figure-err-mean')).toHaveText(/\d+(\.\d+)? cm/);

  await expect(page.getByTestId('export-bvh')).toBeEnabled();
  const [download] = await Promise.all([page.waitForEvent('download'), page.getByTestId('export-bvh').click()]);
  expect(download.suggestedFilename()).toMatch(/^02_01_02_02\.spiht-/);
  expect(readFileSync(await download.path(), 'utf8')).toContain(`Frames: ${total}`);

  // Another pick replaces the joined clip, which leaves the list.
  await page.getByTestId('clip-select').selectOption(`data:${WALK2.id}`);
  await expect(status).toContainText(`${WALK2.name}: ${WALK2.frames} frames`);
  await expect(page.getByTestId('clip-select').locator('option', { hasText: '→' })).toHaveCount(0);
  await expect(page.getByTestId('transition-mark')).toBeHidden();
  await expect(page.getByTestId('figure-cr')).toHaveText(/^\d+(\.\d+)?:1$/);
  expect(errors).toEqual([]);
});

test('a join the codec refuses says why, and the page keeps working', async ({ page }) => {
  const errors = watchForErrors(page);
  await page.goto('/');
  await openLibraryClip(page, WALK.id, WALK.frames);

  await page.getByTestId('blend-then').selectOption(`data:${BVH}`);
  await page.getByTestId('blend-join').click();
  await expect(page.getByTestId('error-message')).toContainText('their skeletons differ in joints or channels');
  await expect(page.getByTestId('blend-summary')).toContainText('Could not join');
  await expect(page.getByTestId('status')).toContainText(`${WALK.name}: ${WALK.frames} frames`);

  await page.getByTestId('blend-frames').fill('200');
  await page.getByTestId('blend-then').selectOption(`data:${WALK.id}`);
  await page.getByTestId('blend-join').click();
  await expect(page.getByTestId('blend-summary')).toContainText('too short for a 200-frame transition');

  // Still working: a valid join (weighted by bone length this time), then coding it.
  await page.getByTestId('blend-frames').fill('8');
  await page.getByTestId('blend-bone-weighted').check();
  const placed = await join(page, `data:${WALK.id}`);
  const status = page.getByTestId('status');
  await expect(status).toContainText(`${WALK.name} loop: ${placed.from + WALK.frames - placed.to} frames`);
  await expect(status).toContainText(/bone-weighted eq\. 4\.3 distance \d+ cm²/);
  await expect(page.getByTestId('error-message')).toBeHidden();
  await expect(status).toContainText('wavelet alpha=');
  await expect(page.getByTestId('figure-cr')).toHaveText(/^\d+(\.\d+)?:1$/);
  expect(errors).toEqual([]);
});

test('a clip picked while a join is running wins: no join, no error, the pick on screen', async ({ page }) => {
  const errors = watchForErrors(page);
  await page.goto('/');
  // 01_04 (4 298 frames) loops in a few hundred ms: time enough to pick another clip meanwhile.
  await openLibraryClip(page, 'asf-amc/01/01_04.amc', 4298);
  await page.getByTestId('blend-join').click();
  await page.getByTestId('clip-select').selectOption(`data:${WALK.id}`);
  await expect(page.getByTestId('status')).toContainText(`${WALK.name}: ${WALK.frames} frames`);
  await expect(page.getByTestId('status')).toContainText(' · wavelet ');
  // Whatever the order the answers came in, the join never takes the screen afterwards.
  await page.waitForTimeout(1500);
  await expect(page.getByTestId('status')).toContainText(`${WALK.name}: ${WALK.frames} frames`);
  await expect(page.getByTestId('clip-select')).toHaveValue(`data:${WALK.id}`);
  await expect(page.getByTestId('clip-select').locator('optgroup[data-joined]')).toHaveCount(0);
  await expect(page.getByTestId('transition-mark')).toBeHidden();
  await expect(page.getByTestId('blend-summary')).not.toContainText('Could not join');
  await expect(page.getByTestId('error-message')).toBeHidden();
  expect(errors).toEqual([]);
});

/**
 * Window previews of fast codecs on a long clip (CMU 01_04, 4 298 frames): once a whole-clip
 * picture has measured the codec, a moving knob shows a window of frames at the playhead — for
 * `wavelet` encoded alone, for `spiht` a cut of one encode decoded only there — spliced into the
 * picture on screen, with the window's own figures and the whole clip's marked stale until the
 * direct encode follows.
 */
import { expect, test, type Page } from '@playwright/test';
import { hasMocapData } from '../data-dir.ts';
import { characterStates, figures, openLibraryClip, expectRecordedStatuses, recordStatuses, statusSeen, watchForErrors } from './playground-helpers.ts';

test.skip(!hasMocapData, 'needs MOCAP_DATA_DIR');

/** The decoded character's FK positions at the frame on screen, after checking its bones show them. */
async function decodedPose(page: Page): Promise<number[]> {
  const decoded = (await characterStates(page)).find((c) => c.role === 'decoded')!;
  const worst = Math.max(...decoded.bonesCm.map((v, i) => Math.abs(v - decoded.expectedCm[i])));
  expect(worst).toBeLessThan(0.05);
  return decoded.expectedCm;
}

/**
 * Moves the knob with the playhead at frame 2000 and returns the window preview that answers
 * it (read off the recorded statuses: it stands only until the direct encode). Its own
 * figures follow in a second status unless the direct encode was already asked by then (the
 * page then drops them as superseded); when they came, `windowOnly` must describe them.
 */
async function previewAt2000(page: Page, knob: string, preview: RegExp, windowOnly: RegExp): Promise<{ first: number; last: number }> {
  await page.getByTestId('frame-scrubber').fill('2000'); // scrubbing pauses at that frame
  const before = await decodedPose(page);
  const stale = (await figures(page)).cr;
  await recordStatuses(page);
  await page.getByTestId('alpha-slider').fill(knob);
  const shown = await statusSeen(page, preview);
  const [first, last] = shown.match.slice(1).map(Number);
  expect(first).toBeLessThanOrEqual(2000);
  expect(last).toBeGreaterThanOrEqual(2000);
  expect(last - first).toBeLessThan(4298 / 2); // a window, not the clip
  // While the preview stands, the whole-clip figures are the previous encode's, marked stale.
  expect(shown.stale).toBe(true);
  expect(shown.cr).toBe(stale);
  // Frame 2000 shows the new knob value, drawn by the bones exactly as FK says.
  expect(await decodedPose(page)).not.toEqual(before);
  const approximation = shown.match[0].slice(shown.match[0].indexOf(': ') + 2);
  await expect(page.getByTestId('status')).toContainText(`encoded directly (its ${approximation} was on screen after`, { timeout: 60_000 });
  await expectRecordedStatuses(page, 'window only', windowOnly);
  return { first, last };
}

test('wavelet and spiht knobs on a long clip preview a window at the playhead, then encode the whole clip', async ({ page }) => {
  test.setTimeout(180_000);
  const errors = watchForErrors(page);
  await page.goto('/');
  await openLibraryClip(page, 'asf-amc/01/01_04.amc', 4298);
  const status = page.getByTestId('status');
  // The first picture is the whole clip (it measures the codec); a later knob move previews.
  await expect(status).toContainText(' wavelet alpha=0.1 decoded in');
  await previewAt2000(page, '800', /wavelet alpha=[\d.]+: preview of frames (\d+)–(\d+)/, /wavelet alpha=[\d.]+: preview of frames \d+–\d+ \(window only: [\d.]+:1, mean error .+; the figures below are the previous full encode's\)/);
  await expect(page.getByTestId('figure-cr')).not.toHaveAttribute('data-stale', 'true');

  await page.getByTestId('codec-select').selectOption('spiht');
  await expect(status).toContainText(/spiht cr=40 encoded directly/, { timeout: 60_000 });
  const spiht = await previewAt2000(page, '700', /spiht cr=[\d.]+: cut of one encode, preview of frames (\d+)–(\d+)/, /spiht cr=[\d.]+: cut of one encode, preview of frames \d+–\d+ \(window only: [\d.]+:1, mean error .+; the figures below/);
  // Whole 128-frame segments of the cut.
  expect(spiht.first % 128).toBe(0);
  await expect(page.getByTestId('figure-cr')).not.toHaveAttribute('data-stale', 'true');
  await expect(page.getByTestId('error-message')).toBeHidden();
  expect(errors).toEqual([]);
});

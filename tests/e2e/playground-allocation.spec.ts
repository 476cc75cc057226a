/**
 * The SPIHT bit-allocation plot: it appears for `spiht`, follows the knob (the bits read back
 * from each new stream), switches between joints and channels, and says why it is empty for
 * another codec. Also: a `spiht` knob position is first shown as a cut of one encode, then
 * replaced by the direct encode the figures describe.
 */
import { expect, test } from '@playwright/test';
import { hasMocapData } from '../data-dir.ts';
import { openLibraryClip, watchForErrors } from './playground-helpers.ts';

test.skip(!hasMocapData, 'needs MOCAP_DATA_DIR');

test('the spiht allocation plot appears and changes with the knob', async ({ page }) => {
  const errors = watchForErrors(page);
  await page.goto('/');
  await openLibraryClip(page, 'asf-amc/02/02_01.amc', 343);
  const plot = page.getByTestId('plot-allocation');
  const note = page.getByTestId('allocation-note');
  await expect(note).toContainText('spiht');
  await page.getByTestId('codec-select').selectOption('spiht');
  await expect(plot.locator('.u-title')).toHaveText('spiht cr=40: bits spent per joint');
  await expect(note).toContainText('B on channels');
  await expect(note).toContainText('read back from the stream');
  // One bar per joint with channels, in four body-part series.
  await expect(plot.locator('.u-legend .u-series')).toHaveCount(5);
  const noteAt40 = await note.textContent();
  await expect(page.getByTestId('status')).toContainText('encoded directly');

  const slider = page.getByTestId('alpha-slider');
  await slider.fill('800');
  const knob = await page.getByTestId('knob-value').textContent();
  expect(Number(knob)).toBeGreaterThan(40);
  await expect(plot.locator('.u-title')).toHaveText(`spiht cr=${knob}: bits spent per joint`);
  await expect(note).not.toHaveText(noteAt40 ?? '');
  // Fewer bytes on the channels at the higher compression ratio.
  const channelBytes = (text: string | null) => Number(/^([\d,]+) B on channels/.exec(text ?? '')?.[1].replaceAll(',', ''));
  expect(channelBytes(await note.textContent())).toBeLessThan(channelBytes(noteAt40));
  const latency = await page.evaluate(() => [window.__playground!.latency()?.count ?? 0, window.__playground!.exactLatency()?.count ?? 0]);
  expect(latency[0]).toBeGreaterThan(0);
  await expect.poll(() => page.evaluate(() => window.__playground!.exactLatency()?.count ?? 0)).toBeGreaterThan(0);

  await page.getByTestId('allocation-grouping').selectOption('channel');
  await expect(plot.locator('.u-title')).toHaveText(`spiht cr=${knob}: bits spent per channel`);

  await page.getByTestId('codec-select').selectOption('wavelet');
  await expect(note).toContainText('wavelet is not one');
  await expect(plot.locator('.u-title')).toHaveCount(0);
  expect(errors).toEqual([]);
});

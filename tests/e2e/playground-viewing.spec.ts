/**
 * The playground on a library clip: every registered codec's knob changes the figures and the
 * picture; scrubbing shows the same frame on both skeletons; side-by-side and overlay views.
 */
import { expect, test } from '@playwright/test';
import { hasMocapData } from '../data-dir.ts';
import { canvasFingerprint, characterPixels, characterStates, figuresOf, openLibraryClip, watchForErrors } from './playground-helpers.ts';

test.skip(!hasMocapData, 'needs MOCAP_DATA_DIR');

test('every codec knob changes CR (and error for lossy codecs) and redraws the decoded character', async ({ page }) => {
  const errors = watchForErrors(page);
  await page.goto('/');
  await expect(page.getByTestId('status')).toContainText('21 clips');
  await openLibraryClip(page, 'asf-amc/02/02_01.amc', 343);
  await page.getByTestId('play-pause').click();
  await expect(page.getByTestId('play-pause')).toHaveText('Play');

  const codecSelect = page.getByTestId('codec-select');
  const codecNames = await codecSelect.locator('option').allTextContents();
  expect(codecNames).toContain('wavelet');
  for (const name of codecNames) {
    await codecSelect.selectOption(name);
    if (await page.getByTestId('codec-notice').isVisible()) {
      // A codec that needs a resource the page cannot load says so, and the page stays usable.
      await expect(page.getByTestId('codec-notice')).toContainText('database');
      await expect(page.getByTestId('error-message')).toContainText(name);
      continue;
    }
    if (await page.getByTestId('primitive-db-build').isVisible()) {
      // No database yet: the page offers one (playground-primitives.spec.ts builds it) instead of failing.
      await expect(page.getByTestId('primitive-db-status')).toContainText('No primitive database loaded');
      continue;
    }
    await expect(page.getByTestId('status')).toContainText(` ${name} `);
    const before = await figuresOf(page, name);
    const pictureBefore = await canvasFingerprint(page);
    const slider = page.getByTestId('alpha-slider');
    await expect(slider).toBeEnabled();
    const [min, max, value] = await slider.evaluate((s: HTMLInputElement) => [s.min, s.max, s.value]);
    const target = Math.abs(Number(value) - Number(min)) > Math.abs(Number(max) - Number(value)) ? min : max;
    await slider.fill(target);
    const after = await figuresOf(page, name, before.report);
    await expect(page.getByTestId('figure-latency')).toHaveText(/^\d+ ms \(median \d+ ms of \d+\)$/);
    expect(after.cr, `${name} CR`).not.toBe(before.cr);
    expect(after.kbps).not.toBe(before.kbps);
    if (name === 'lossless') {
      // Exact at every segment length: the error is zero before and after.
      expect([before.mean, after.mean]).toEqual(['0.000 cm', '0.000 cm']);
    } else {
      expect(after.mean, `${name} mean error`).not.toBe(before.mean);
      await expect.poll(() => canvasFingerprint(page), { message: `${name} redraw` }).not.toBe(pictureBefore);
    }
  }
  await codecSelect.selectOption('wavelet');
  await expect(page.getByTestId('error-message')).toBeHidden();
  expect(errors).toEqual([]);
});

test('scrubbing shows the same frame on both skeletons; side-by-side and overlay screenshots', async ({ page }, testInfo) => {
  const errors = watchForErrors(page);
  await page.goto('/');
  await openLibraryClip(page, 'asf-amc/02/02_01.amc', 343);
  await page.getByTestId('alpha-slider').fill('150');
  await expect(page.getByTestId('knob-value')).toHaveText('0.003');
  await expect(page.getByTestId('status')).toContainText('alpha=0.003');

  await page.getByTestId('frame-scrubber').fill('200');
  await expect(page.getByTestId('frame-readout')).toHaveText('200 / 342');
  await expect(page.getByTestId('play-pause')).toHaveText('Play');
  await expect.poll(async () => (await characterStates(page)).map((c) => c.frame)).toEqual([200, 200]);
  const states = await characterStates(page);
  for (const state of states) {
    // The bones on screen reproduce forward kinematics of that frame to a tenth of a millimetre.
    const worst = Math.max(...state.bonesCm.map((v, i) => Math.abs(v - state.expectedCm[i])));
    expect(worst, `${state.role} bones vs FK`).toBeLessThan(0.01);
  }
  // Decoded at a low alpha: the two characters show the same frame but not the same pose.
  const [original, decoded] = states;
  expect(original.expectedCm).not.toEqual(decoded.expectedCm);

  // Shortcuts act on the page, not on a focused field (the scrubber keeps its own arrow keys).
  await page.getByTestId('frame-scrubber').blur();
  await page.keyboard.press('ArrowRight');
  await expect(page.getByTestId('frame-readout')).toHaveText('201 / 342');
  await page.keyboard.press('Shift+ArrowLeft');
  await expect(page.getByTestId('frame-readout')).toHaveText('191 / 342');
  await expect.poll(async () => (await characterStates(page)).map((c) => c.frame)).toEqual([191, 191]);

  await expect.poll(async () => Math.min(...Object.values(await characterPixels(page)))).toBeGreaterThan(200);
  await testInfo.attach('side-by-side', { body: await page.getByTestId('viewer-canvas').screenshot(), contentType: 'image/png' });

  await page.getByTestId('view-mode').selectOption('overlay');
  await page.getByTestId('heat-toggle').check();
  await expect(page.locator('#heat-legend')).toBeVisible();
  await expect.poll(() => canvasFingerprint(page)).not.toBe(0);
  await testInfo.attach('overlay-with-heat', { body: await page.getByTestId('viewer-canvas').screenshot(), contentType: 'image/png' });
  expect(errors).toEqual([]);
});

/**
 * The playground on a library clip: it opens on the library's first clip, in view from its
 * first frame to its last; every registered codec's knob changes the figures and the picture,
 * and nothing moves the slider while the work runs; scrubbing shows the same frame on both
 * skeletons; side-by-side and overlay views.
 */
import { expect, test } from '@playwright/test';
import { hasMocapData } from '../data-dir.ts';
import { canvasFingerprint, characterPixels, characterStates, figuresOf, openLibraryClip, watchForErrors } from './playground-helpers.ts';

test.skip(!hasMocapData, 'needs MOCAP_DATA_DIR');

test('every codec knob changes CR (and error for lossy codecs) and redraws the decoded character', async ({ page }) => {
  const errors = watchForErrors(page);
  await page.goto('/');
  await expect(page.getByTestId('clip-select').locator('option[value^="data:"]')).toHaveCount(21);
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

test('opens on the first library clip with both characters in view; the slider stays put while an encode runs', async ({ page }) => {
  const errors = watchForErrors(page);
  await page.goto('/');
  const select = page.getByTestId('clip-select');
  const first = select.locator('option[value^="data:"]').first();
  await expect(first).toBeAttached();
  const firstKey = (await first.getAttribute('value'))!;
  await expect(select).toHaveValue(firstKey);
  await expect(page.getByTestId('status')).toContainText(/: \d+ frames, \d+ joints/);
  await expect(page.getByTestId('figure-cr')).toHaveText(/^\d+(\.\d+)?:1$/);
  await page.getByTestId('play-pause').click();
  const last = Number(await page.getByTestId('frame-scrubber').getAttribute('max'));
  for (const frame of [0, Math.round(last / 2), last]) {
    await page.getByTestId('frame-scrubber').fill(String(frame));
    await expect.poll(async () => Math.min(...Object.values(await characterPixels(page))), { message: `both characters drawn at frame ${frame}` }).toBeGreaterThan(200);
  }

  // spiht: a cut at once, then the direct encode (long enough for the busy indicator) once the knob rests.
  await page.getByTestId('codec-select').selectOption('spiht');
  await expect(page.getByTestId('status')).toContainText('encoded directly');
  const before = await page.getByTestId('knob-value').textContent();
  // Watched until the new knob position's direct encode is on screen: the status of the one
  // before also says "encoded directly", so the knob value is part of what is awaited.
  const watch = page.evaluate(
    (before) =>
      new Promise<{ tops: number[]; busySeen: boolean }>((resolve) => {
        const slider = document.querySelector<HTMLElement>('[data-testid=alpha-slider]')!;
        const busy = document.querySelector<HTMLElement>('[data-testid=busy]')!;
        const status = document.querySelector<HTMLElement>('[data-testid=status]')!;
        const knob = document.querySelector<HTMLElement>('[data-testid=knob-value]')!;
        const tops: number[] = [];
        let busySeen = false;
        const sample = () => {
          tops.push(slider.getBoundingClientRect().top);
          busySeen ||= getComputedStyle(busy).visibility === 'visible';
          const moved = knob.textContent !== before;
          const direct = status.textContent!.includes(`=${knob.textContent} encoded directly`);
          if (busySeen && moved && direct && getComputedStyle(busy).visibility === 'hidden') resolve({ tops, busySeen });
          else requestAnimationFrame(sample);
        };
        requestAnimationFrame(sample);
      }),
    before,
  );
  await page.getByTestId('alpha-slider').fill('700');
  const { tops, busySeen } = await watch;
  expect(busySeen).toBe(true);
  await expect(page.getByTestId('knob-value')).not.toHaveText(before!);
  expect(new Set(tops).size, `slider tops ${[...new Set(tops)].join(', ')}`).toBe(1);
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

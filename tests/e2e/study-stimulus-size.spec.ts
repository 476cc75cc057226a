/**
 * A figure of known size (presentation.figureHeight, web/src/viewer/skeleton-view.ts sized
 * framing): after the credit-card calibration, a figure declared 10 cm tall must measure
 * 10 cm ± 5 % in a screenshot, on two window sizes. The test plays a participant whose screen
 * has 25 CSS px per cm: they set the card to 8.56 cm × 25 px.
 */
import { expect, test, type Page } from '@playwright/test';
import { hasMocapData } from '../data-dir.ts';
import { parseResults } from '../../web/src/study/results-export.ts';
import { answerTrial, downloadText, passPages, watchForErrors, type Automated } from './study-helpers.ts';

const PX_PER_CM = 25;
const DECLARED_CM = 10;

/** The height in px of the bright (figure) pixels in a PNG screenshot, decoded by the browser. */
async function figureHeightInScreenshot(page: Page, png: Buffer): Promise<number> {
  return page.evaluate(async (base64) => {
    const bytes = Uint8Array.from(atob(base64), (c) => c.charCodeAt(0));
    const bitmap = await createImageBitmap(new Blob([bytes], { type: 'image/png' }));
    const canvas = new OffscreenCanvas(bitmap.width, bitmap.height);
    const context = canvas.getContext('2d')!;
    context.drawImage(bitmap, 0, 0);
    const { data, width, height } = context.getImageData(0, 0, bitmap.width, bitmap.height);
    // The figure is light grey on the dark stage; the ground grid, seen edge-on, stays darker.
    const rows: number[] = [];
    for (let y = 0; y < height; y++) {
      let bright = 0;
      for (let x = 0; x < width; x++) {
        const i = 4 * (y * width + x);
        if (0.2126 * data[i] + 0.7152 * data[i + 1] + 0.0722 * data[i + 2] > 110) bright++;
      }
      if (bright >= 2) rows.push(y);
    }
    return rows.length === 0 ? 0 : rows[rows.length - 1] - rows[0] + 1;
  }, png.toString('base64'));
}

for (const viewport of [{ width: 1280, height: 720 }, { width: 1600, height: 1000 }]) {
  test(`a figure declared ${DECLARED_CM} cm tall measures ${DECLARED_CM} cm ± 5 % at ${viewport.width} × ${viewport.height}`, async ({ browser }) => {
    test.skip(!hasMocapData, 'needs MOCAP_DATA_DIR');
    test.setTimeout(120_000);
    const context = await browser.newContext({ viewport });
    const page = await context.newPage();
    const errors = watchForErrors(page);
    await page.goto(`/?study=size-fast&participant=size-${viewport.width}&automation=1&fast=1`);
    const slider = page.getByTestId('calibration-slider');
    await slider.fill(String(Math.round(8.56 * PX_PER_CM)));
    await expect.poll(() => page.getByTestId('calibration-card').evaluate((card) => card.getBoundingClientRect().width)).toBe(Math.round(8.56 * PX_PER_CM));
    await page.getByTestId('calibration-done').click();
    const pxPerCm = Math.round(8.56 * PX_PER_CM) / 8.56;

    let measured: number[] = [];
    for (let index = 0; ; index++) {
      const step = await answerTrial(page, index, async (trial) => {
        if (index === 0) {
          // The clip plays: the median of a few frames is its typical height (the declared one).
          const canvas = page.getByTestId('study-canvas');
          measured = [];
          for (let shot = 0; shot < 5; shot++) {
            measured.push(await figureHeightInScreenshot(page, await canvas.screenshot()));
            await page.waitForTimeout(250);
          }
        }
        await page.getByTestId(trial.referenceSide === 'left' ? 'choose-left' : 'choose-right').click({ timeout: 10_000 });
      });
      if (step.done) break;
    }
    const heightCm = [...measured].sort((a, b) => a - b)[Math.floor(measured.length / 2)] / pxPerCm;
    test.info().annotations.push({ type: 'measured', description: `${heightCm.toFixed(2)} cm (${measured.join(', ')} px at ${pxPerCm.toFixed(2)} px/cm)` });
    expect(heightCm).toBeGreaterThanOrEqual(DECLARED_CM * 0.95);
    expect(heightCm).toBeLessThanOrEqual(DECLARED_CM * 1.05);

    await passPages(page);
    const records = parseResults(await downloadText(page, 'export-json'));
    expect(records).toHaveLength(2);
    for (const r of records) {
      expect(r.pxPerCm).toBeCloseTo(pxPerCm, 6);
      // The view drew the size asked for (not a smaller one for want of room).
      expect(r.figureHeightPx).toBeCloseTo(DECLARED_CM * pxPerCm, 3);
    }
    expect(await page.evaluate(() => (window as Automated).__studyAutomation!.state().phase)).toBe('completion');
    expect(errors).toEqual([]);
    await context.close();
  });
}

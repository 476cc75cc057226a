import { readFileSync } from 'node:fs';
import { expect, test, type Page } from '@playwright/test';
import { hasMocapData, mocapFile } from '../data-dir.ts';
import { PORTS } from '../playwright.config.ts';

/** Collects console errors and uncaught exceptions so each test can assert there were none. */
function watchForErrors(page: Page): string[] {
  const errors: string[] = [];
  page.on('console', (message) => {
    if (message.type() === 'error') errors.push(message.text());
  });
  page.on('pageerror', (error) => errors.push(error.message));
  return errors;
}

/** Counts canvas pixels tinted like each character (blue original, orange decoded). */
async function characterPixels(page: Page): Promise<{ original: number; decoded: number }> {
  return page.getByTestId('viewer-canvas').evaluate((canvas: HTMLCanvasElement) => {
    const copy = document.createElement('canvas');
    copy.width = canvas.width;
    copy.height = canvas.height;
    const context = copy.getContext('2d')!;
    context.drawImage(canvas, 0, 0);
    const { data } = context.getImageData(0, 0, copy.width, copy.height);
    let original = 0;
    let decoded = 0;
    for (let i = 0; i < data.length; i += 4) {
      const [r, g, b] = [data[i], data[i + 1], data[i + 2]];
      if (b > r + 50 && b > g + 20) original++;
      if (r > b + 60 && r > g + 20) decoded++;
    }
    return { original, decoded };
  });
}

async function figures(page: Page): Promise<Record<string, string>> {
  const read = async (id: string) => (await page.getByTestId(id).textContent()) ?? '';
  return {
    cr: await read('figure-cr'),
    kbps: await read('figure-kbps'),
    mean: await read('figure-err-mean'),
    max: await read('figure-err-max'),
  };
}

test.describe('with the shared clips', () => {
  test.skip(!hasMocapData, 'needs MOCAP_DATA_DIR');

  test('lists clips, encodes 02_01, reacts to alpha and draws both characters', async ({ page }) => {
    const errors = watchForErrors(page);
    await page.goto('/');
    const select = page.getByTestId('clip-select');
    await expect(select).toBeEnabled();
    await expect(page.getByTestId('status')).toContainText('21 clips');
    expect(await select.locator('option').count()).toBeGreaterThanOrEqual(22);

    await select.selectOption('data:asf-amc/02/02_01.amc');
    await expect(page.getByTestId('figure-cr')).toHaveText(/^\d+(\.\d+)?:1$/);
    await expect(page.getByTestId('status')).toContainText('02_01: 343 frames');
    const before = await figures(page);
    expect(before.kbps).toMatch(/kbit\/s$/);
    expect(before.mean).toMatch(/^\d+\.\d+ cm$/);
    expect(parseFloat(before.cr)).toBeGreaterThan(1);

    // Move the knob to the far end; a different alpha must change size and error.
    const slider = page.getByTestId('alpha-slider');
    await expect(page.getByLabel('alpha', { exact: true })).toBeEnabled();
    const [min, max, value] = await slider.evaluate((s: HTMLInputElement) => [s.min, s.max, s.value]);
    const target = Math.abs(Number(value) - Number(min)) > Math.abs(Number(max) - Number(value)) ? min : max;
    await slider.fill(target);
    await expect.poll(async () => (await figures(page)).cr).not.toBe(before.cr);
    const after = await figures(page);
    expect(after.mean).not.toBe(before.mean);

    await expect.poll(async () => Math.min(...Object.values(await characterPixels(page)))).toBeGreaterThan(200);

    await expect(page.getByTestId('error-message')).toBeHidden();
    expect(errors).toEqual([]);
  });

  test('opens a BVH dropped onto the drop zone', async ({ page }) => {
    const errors = watchForErrors(page);
    await page.goto('/');
    await expect(page.getByTestId('clip-select')).toBeEnabled();
    const bvhText = readFileSync(mocapFile('bvh/131_01.bvh'), 'utf8');
    const transfer = await page.evaluateHandle((text) => {
      const data = new DataTransfer();
      data.items.add(new File([text], '131_01.bvh', { type: 'text/plain' }));
      return data;
    }, bvhText);
    await page.getByTestId('drop-zone').dispatchEvent('drop', { dataTransfer: transfer });

    await expect(page.getByTestId('clip-select').locator('option:checked')).toHaveText('131_01 (dropped)');
    await expect(page.getByTestId('status')).toContainText('131_01: 994 frames');
    await expect(page.getByTestId('figure-cr')).toHaveText(/^\d+(\.\d+)?:1$/);
    expect(errors).toEqual([]);
  });
});

test('without data the page explains how to add clips and offers the drop zone', async ({ page }) => {
  const errors = watchForErrors(page);
  await page.goto(`http://127.0.0.1:${PORTS.withoutData}/`);
  await expect(page.getByTestId('status')).toContainText('No .bvh or .asf + .amc clips');
  await expect(page.getByTestId('status')).toContainText('MOCAP_DATA_DIR');
  await expect(page.getByTestId('drop-zone')).toBeVisible();
  await expect(page.getByTestId('clip-select')).toBeDisabled();
  const listing = await page.request.get(`http://127.0.0.1:${PORTS.withoutData}/mocap-data/index.json`);
  expect(await listing.json()).toMatchObject({ clips: [], message: expect.stringContaining('No .bvh') });
  const outside = await page.request.get(`http://127.0.0.1:${PORTS.withoutData}/mocap-data/..%2f..%2fpackage.json`);
  expect(outside.status()).toBe(404);
  expect(errors).toEqual([]);
});

/**
 * The streaming view: a real clip's SPIHT segments sent as packets over a simulated link and
 * decoded in the worker as they arrive. A slow link cuts packets (fit) or makes them late
 * (whole); loss drops some; the error as played rises, and the received motion is drawn. An
 * error-bounded source's packets are never cut.
 */
import { expect, test, type Page } from '@playwright/test';
import { hasMocapData } from '../data-dir.ts';
import { canvasPixels, openLibraryClip, watchForErrors } from './playground-helpers.ts';

test.skip(!hasMocapData, 'needs MOCAP_DATA_DIR');

interface StreamFigures {
  delivered: number;
  truncated: number;
  late: number;
  lost: number;
  errCm: number;
  usableKbps: number;
}

async function streamFigures(page: Page): Promise<StreamFigures | undefined> {
  const summary = page.getByTestId('stream-summary');
  if ((await summary.getAttribute('aria-busy')) === 'true' || (await summary.getByTestId('stream-err-mean').count()) === 0) return undefined;
  const read = async (id: string) => parseFloat((await summary.getByTestId(id).textContent()) ?? '');
  return {
    delivered: await read('stream-delivered'),
    truncated: await read('stream-truncated'),
    late: await read('stream-late'),
    lost: await read('stream-lost'),
    errCm: await read('stream-err-mean'),
    usableKbps: await read('stream-usable-kbps'),
  };
}

/** Sets a control the way a user's edit does (a range input cannot be `fill`ed). */
async function setControl(page: Page, id: string, value: string): Promise<void> {
  await page.getByTestId(id).evaluate((element: HTMLInputElement | HTMLSelectElement, v) => {
    element.value = v;
    element.dispatchEvent(new Event('change', { bubbles: true }));
  }, value);
}

/** Waits until the figures shown satisfy `done`, and returns them. */
async function settle(page: Page, done: (f: StreamFigures) => boolean): Promise<StreamFigures> {
  let last: StreamFigures | undefined;
  await expect.poll(async () => {
    last = await streamFigures(page);
    return last !== undefined && done(last);
  }).toBe(true);
  return last!;
}

/** Pixels of the streaming canvas that are not the plain background (#16181d) or the grey grid. */
async function drawnPixels(page: Page): Promise<number> {
  return (await canvasPixels(page, 'stream-canvas')).saturated;
}

test('a slow, lossy link cuts, delays and drops segments, and the error as played rises', async ({ page }) => {
  const errors = watchForErrors(page);
  await page.goto('/');
  await openLibraryClip(page, 'asf-amc/05/05_02.amc', 1123);
  await page.getByTestId('streaming-section').locator('summary').click();
  await expect(page.getByTestId('stream-start')).toBeEnabled();
  await page.getByTestId('stream-start').click();

  // Defaults: a 16 kbit/s stream over a 12 kbit/s link, packets cut to fit: all on time.
  const cut = await settle(page, (f) => f.truncated > 0);
  expect(cut.late + cut.lost).toBe(0);
  expect(cut.usableKbps).toBeLessThanOrEqual(12.5);
  await expect.poll(() => drawnPixels(page)).toBeGreaterThan(500);
  await expect(page.getByTestId('stream-plot').locator('canvas')).toHaveCount(1);

  // A generous link: everything arrives whole.
  await setControl(page, 'stream-link-kbps', '64');
  const generous = await settle(page, (f) => f.truncated === 0 && f.late === 0);
  expect(generous.delivered).toBeGreaterThan(10);
  expect(generous.errCm).toBeLessThan(cut.errCm);

  // Slow and lossy: whole packets fall behind and are late; some are lost on the way.
  await setControl(page, 'stream-mode', 'whole');
  await setControl(page, 'stream-loss', '25');
  await setControl(page, 'stream-link-kbps', '8');
  const slow = await settle(page, (f) => f.late > 0 && f.lost > 0);
  expect(slow.delivered).toBeLessThan(generous.delivered);
  expect(slow.errCm).toBeGreaterThan(generous.errCm * 10);

  // The same link cutting packets instead: on time again, lost ones still concealed.
  await setControl(page, 'stream-mode', 'fit');
  const fit = await settle(page, (f) => f.truncated > 0 && f.late === 0);
  expect(fit.lost).toBe(slow.lost); // one seed, the same packets lost
  expect(fit.errCm).toBeLessThan(slow.errCm);
  expect(fit.errCm).toBeGreaterThan(generous.errCm);
  expect(await drawnPixels(page)).toBeGreaterThan(500);

  // An error-bounded source on a slower link: its packets go whole or not at all.
  const embeddedCodec = (await page.getByTestId('stream-codec').textContent())!;
  await setControl(page, 'stream-source', 'error');
  await expect(page.getByTestId('stream-bound')).toBeVisible();
  await expect(page.getByTestId('stream-source-kbps')).toBeHidden();
  await setControl(page, 'stream-link-kbps', '4');
  const bounded = await settle(page, (f) => f.truncated === 0 && f.late > 0);
  expect(bounded.delivered).toBeGreaterThan(0);
  await expect(page.getByTestId('stream-codec')).not.toHaveText(embeddedCodec);
  await test.info().attach('streaming view', { body: await page.getByTestId('streaming-section').screenshot(), contentType: 'image/png' });
  expect(errors).toEqual([]);
});

/** Shared steps of the playground's browser tests. */
import { readFileSync } from 'node:fs';
import { expect, type Page } from '@playwright/test';
import { mocapFile } from '../data-dir.ts';
import type { CharacterFrameState } from '../../web/src/playground/test-hook.ts';

/** Collects console errors and uncaught exceptions so each test can assert there were none. */
export function watchForErrors(page: Page): string[] {
  const errors: string[] = [];
  page.on('console', (message) => {
    if (message.type() === 'error') errors.push(message.text());
  });
  page.on('pageerror', (error) => errors.push(error.message));
  return errors;
}

export async function figures(page: Page): Promise<{ cr: string; kbps: string; mean: string; max: string; report: string }> {
  // One read of all four: reading them one by one can straddle an update and mix two reports.
  return page.evaluate(() => {
    const element = (id: string) => document.querySelector<HTMLElement>(`[data-testid="${id}"]`);
    const read = (id: string) => element(id)?.textContent ?? '';
    const report = element('figure-cr')?.dataset.report ?? '';
    return { cr: read('figure-cr'), kbps: read('figure-kbps'), mean: read('figure-err-mean'), max: read('figure-err-max'), report };
  });
}

/** The figures once they are the report of an encode with `codec` other than `not` (its codec and parameters). */
export async function figuresOf(page: Page, codec: string, not = ''): Promise<Awaited<ReturnType<typeof figures>>> {
  await expect
    .poll(async () => {
      const { report } = await figures(page);
      return report.startsWith(`${codec} `) && report !== not;
    }, { message: `figures of a ${codec} encode` })
    .toBe(true);
  return figures(page);
}

/** The status line at one of its changes, with the whole-clip figures shown beside it then. */
export interface StatusMoment {
  text: string;
  stale: boolean;
  cr: string;
}

type StatusLog = { __statuses?: StatusMoment[] };

/**
 * Records every change of the status line from now on, with the figures beside it. A status
 * that lasts less than Playwright's polling interval (a window preview's, replaced by the
 * direct encode a few hundred ms later on a fast machine) could otherwise be missed. The
 * record is taken in the observer's callback, after the task that set the status, so it
 * shows what that task did to the figures too.
 */
export async function recordStatuses(page: Page): Promise<void> {
  await page.evaluate(() => {
    const status = document.querySelector('[data-testid="status"]')!;
    const cr = document.querySelector<HTMLElement>('[data-testid="figure-cr"]')!;
    const log: StatusMoment[] = [];
    (window as StatusLog).__statuses = log;
    const record = () => log.push({ text: status.textContent ?? '', stale: cr.dataset.stale === 'true', cr: cr.textContent ?? '' });
    new MutationObserver(record).observe(status, { childList: true, characterData: true, subtree: true });
  });
}

/** The first status recorded since `recordStatuses` that matches `pattern`, once there is one. */
export async function statusSeen(page: Page, pattern: RegExp, timeout?: number): Promise<StatusMoment & { match: RegExpExecArray }> {
  const seen = () => page.evaluate((source) => (window as StatusLog).__statuses?.find((m) => new RegExp(source).test(m.text)), pattern.source);
  await expect.poll(async () => (await seen()) !== undefined, { message: `a status matching ${pattern}`, timeout }).toBe(true);
  const moment = (await seen())!;
  return { ...moment, match: pattern.exec(moment.text)! };
}

/**
 * Every status recorded since `recordStatuses` that contains `marker` matches `pattern`. There
 * may be none: a status the page may legitimately skip (a window's own figures, dropped when
 * the direct encode was asked before they came) is checked whenever it was shown.
 */
export async function expectRecordedStatuses(page: Page, marker: string, pattern: RegExp): Promise<void> {
  const statuses = await page.evaluate(() => (window as StatusLog).__statuses ?? []);
  for (const { text } of statuses.filter((m) => m.text.includes(marker))) expect(text).toMatch(pattern);
}

/** Drops files onto the drop zone the way a browser does (a DataTransfer of Files). */
export async function dropFiles(page: Page, files: Array<{ name: string; text: string }>): Promise<void> {
  const transfer = await page.evaluateHandle((list) => {
    const data = new DataTransfer();
    for (const { name, text } of list) data.items.add(new File([text], name, { type: 'text/plain' }));
    return data;
  }, files);
  await page.getByTestId('drop-zone').dispatchEvent('drop', { dataTransfer: transfer });
}

export function sharedFile(relativePath: string): { name: string; text: string } {
  return { name: relativePath.slice(relativePath.lastIndexOf('/') + 1), text: readFileSync(mocapFile(relativePath), 'utf8') };
}

/** Opens a library clip and waits for its first decoded result. */
export async function openLibraryClip(page: Page, id: string, frames: number): Promise<void> {
  const select = page.getByTestId('clip-select');
  await expect(select).toBeEnabled();
  await select.selectOption(`data:${id}`);
  await expect(page.getByTestId('status')).toContainText(`: ${frames} frames`);
  await expect(page.getByTestId('figure-cr')).toHaveText(/^\d+(\.\d+)?:1$/);
}

export async function characterStates(page: Page): Promise<CharacterFrameState[]> {
  return page.evaluate(() => window.__playground!.characters());
}

/** What the tests read off a canvas's pixels, in one pass over a copy of them. */
interface CanvasPixels {
  /** A cheap fingerprint, to see that the picture changed. */
  hash: number;
  /** Pixels tinted like each character (blue original, orange decoded). */
  original: number;
  decoded: number;
  /** Pixels of any strong colour: drawn characters, not the grey grid or the background. */
  saturated: number;
}

export async function canvasPixels(page: Page, testId: string): Promise<CanvasPixels> {
  return page.getByTestId(testId).evaluate((canvas: HTMLCanvasElement) => {
    const copy = document.createElement('canvas');
    copy.width = canvas.width;
    copy.height = canvas.height;
    const context = copy.getContext('2d')!;
    context.drawImage(canvas, 0, 0);
    const { data } = context.getImageData(0, 0, copy.width, copy.height);
    const counts = { hash: 0, original: 0, decoded: 0, saturated: 0 };
    for (let i = 0; i < data.length; i += 4) {
      const [r, g, b] = [data[i], data[i + 1], data[i + 2]];
      counts.hash = (counts.hash * 31 + r * 3 + g * 5 + b * 7) | 0;
      if (b > r + 50 && b > g + 20) counts.original++;
      if (r > b + 60 && r > g + 20) counts.decoded++;
      if (Math.max(r, g, b) - Math.min(r, g, b) > 60) counts.saturated++;
    }
    return counts;
  });
}

/** A cheap fingerprint of the viewer's pixels, to see that the picture changed. */
export async function canvasFingerprint(page: Page): Promise<number> {
  return (await canvasPixels(page, 'viewer-canvas')).hash;
}

/** Counts viewer pixels tinted like each character (blue original, orange decoded). */
export async function characterPixels(page: Page): Promise<{ original: number; decoded: number }> {
  const { original, decoded } = await canvasPixels(page, 'viewer-canvas');
  return { original, decoded };
}

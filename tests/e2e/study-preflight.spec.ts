/**
 * The pre-flight screen (web/src/study/preflight-screen.ts) on `test/preflight-fast.json`,
 * whose requirements are all at their strictest: each check is made to fail the way a real
 * participant's machine would (a small window, the software renderer these machines really
 * have, a phone, a slow display) and must refuse with its reason; with a hardware renderer
 * string stubbed in, everything passes, the study runs in fullscreen, pauses when the
 * participant leaves it, and the trial records say so. Against `serve:study`, refusals and the
 * session's environment reach the researcher.
 */
import { mkdtempSync, rmSync } from 'node:fs';
import { tmpdir } from 'node:os';
import path from 'node:path';
import { expect, test, type BrowserContext, type Page } from '@playwright/test';
import { hasMocapData } from '../data-dir.ts';
import { parseResults } from '../../web/src/study/results-export.ts';
import type { TrialRecord } from '../../web/src/study/study-records.ts';
import { startReceiver, type Receiver } from './deploy-helpers.ts';
import { answerTrial, downloadText, passPages, watchForErrors, type Automated } from './study-helpers.ts';

const STUDY = 'preflight-fast';
const HARDWARE_RENDERER = 'ANGLE (NVIDIA, NVIDIA GeForce RTX 3060 Direct3D11 vs_5_0 ps_5_0)';

/** Makes WebGL report a graphics card instead of SwiftShader, as a participant's browser would. */
async function stubHardwareRenderer(context: BrowserContext | Page): Promise<void> {
  await context.addInitScript((renderer) => {
    const UNMASKED_RENDERER_WEBGL = 0x9246;
    const original = WebGL2RenderingContext.prototype.getParameter;
    WebGL2RenderingContext.prototype.getParameter = function (this: WebGL2RenderingContext, name: number) {
      return name === UNMASKED_RENDERER_WEBGL ? renderer : original.call(this, name);
    } as typeof original;
  }, HARDWARE_RENDERER);
}

async function refusal(page: Page): Promise<string> {
  const refused = page.getByTestId('preflight-refused');
  await expect(refused).toBeVisible({ timeout: 30_000 });
  return (await refused.getAttribute('data-reason')) ?? '';
}

test.describe('pre-flight on the dev server', () => {
  test.skip(!hasMocapData, 'needs MOCAP_DATA_DIR');

  test('a window smaller than required is refused, in the protocol\'s language, with the return link', async ({ browser }) => {
    const context = await browser.newContext({ viewport: { width: 1000, height: 600 } });
    await stubHardwareRenderer(context);
    const page = await context.newPage();
    await page.goto(`/?study=${STUDY}&participant=pf-small&PROLIFIC_PID=pp-42`);
    expect(await refusal(page)).toBe('window-too-small');
    await expect(page.getByRole('heading')).toHaveText('Diese Studie läuft auf diesem Gerät nicht');
    await expect(page.getByTestId('preflight-refused')).toHaveText(
      'Das Fenster ist 1000 × 600 groß; die Studie braucht mindestens 1024 × 640. Vergrößern Sie das Fenster und laden Sie die Seite neu.',
    );
    await expect(page.getByTestId('preflight-return')).toHaveAttribute('href', 'https://app.prolific.com/submissions/complete?cc=NOCODE&pid=pp-42');
    // Nothing of the study was downloaded or shown.
    await expect(page.getByTestId('consent-accept')).toHaveCount(0);
    await context.close();
  });

  test('the software renderer this machine really has is refused', async ({ page }) => {
    await page.goto(`/?study=${STUDY}&participant=pf-software`);
    expect(await refusal(page)).toBe('software-renderer');
    await expect(page.getByTestId('preflight-refused')).toContainText('SwiftShader');
  });

  test('a phone (mobile user agent, touch, no mouse) is refused', async ({ browser }) => {
    const context = await browser.newContext({
      viewport: { width: 1280, height: 800 },
      userAgent: 'Mozilla/5.0 (Linux; Android 14; Pixel 8) AppleWebKit/537.36 (KHTML, like Gecko) Chrome/131.0.0.0 Mobile Safari/537.36',
      isMobile: true,
      hasTouch: true,
    });
    await stubHardwareRenderer(context);
    const page = await context.newPage();
    await page.goto(`/?study=${STUDY}&participant=pf-phone`);
    expect(await refusal(page)).toBe('mobile-device');
    await expect(page.getByTestId('preflight-refused')).toContainText('desktop or laptop');
    await context.close();
  });

  test('a display refreshing at 25 Hz is refused, naming the rate', async ({ page }) => {
    await stubHardwareRenderer(page);
    await page.addInitScript(() => {
      window.requestAnimationFrame = (callback) => window.setTimeout(() => callback(performance.now()), 40);
    });
    await page.goto(`/?study=${STUDY}&participant=pf-slow`);
    expect(await refusal(page)).toBe('refresh-rate');
    await expect(page.getByTestId('preflight-refused')).toContainText(/refreshes at about 2[4-6] Hz; this study needs 50–250 Hz/);
  });

  test('fullscreen required and refused by the browser: the participant is told and may try again', async ({ page }) => {
    await stubHardwareRenderer(page);
    await page.addInitScript(() => {
      Element.prototype.requestFullscreen = () => Promise.reject(new TypeError('Permissions check failed'));
    });
    await page.goto(`/?study=${STUDY}&participant=pf-declined`);
    await page.getByTestId('preflight-continue').click();
    expect(await refusal(page)).toBe('fullscreen-declined');
    await expect(page.getByTestId('preflight-continue')).toBeVisible();
    await expect(page.getByTestId('consent-accept')).toHaveCount(0);
  });

  test('when everything passes: fullscreen, a pause when the participant leaves it, and the records tell', async ({ page }) => {
    test.setTimeout(120_000);
    const errors = watchForErrors(page);
    await stubHardwareRenderer(page);
    await page.goto(`/?study=${STUDY}&participant=pf-pass&automation=1&fast=1`);
    await expect(page.getByTestId('preflight-checks')).toContainText('Window at least 1024 × 640');
    await expect(page.getByTestId('preflight-continue')).toHaveText('Weiter');
    await page.getByTestId('preflight-continue').click();
    await expect.poll(() => page.evaluate(() => document.fullscreenElement !== null)).toBe(true);
    await expect(page.getByTestId('consent-accept')).toHaveText('Ich stimme zu');

    // Trial 0: leave fullscreen while it is on screen; the study pauses until the participant returns.
    let left = false;
    for (let index = 0; ; index++) {
      const step = await answerTrial(page, index, async (trial) => {
        if (index === 0 && !left) {
          left = true;
          await expect(page.getByTestId('progress')).toHaveText('Durchgang 1');
          await page.evaluate(() => document.exitFullscreen());
          await expect(page.getByTestId('resume-fullscreen')).toBeVisible();
          await page.waitForTimeout(300);
          await page.getByTestId('resume-fullscreen').click();
          await expect.poll(() => page.evaluate(() => (window as Automated).__studyAutomation!.currentTrial()?.ready ?? false)).toBe(true);
        }
        await page.getByTestId(trial.referenceSide === 'left' ? 'choose-left' : 'choose-right').click({ timeout: 10_000 });
      });
      if (step.done) break;
    }
    await passPages(page);
    const records = parseResults(await downloadText(page, 'export-json'));
    expect(records).toHaveLength(3);
    const [first, ...rest] = records;
    expect(first).toMatchObject({ fullscreenExits: 1, fullscreen: true, viewportWidth: 1280, viewportHeight: 720 });
    expect(first.pausedMs).toBeGreaterThanOrEqual(250);
    for (const r of rest) expect(r).toMatchObject({ fullscreenExits: 0, pausedMs: 0, fullscreen: true });
    for (const r of records) {
      expect(r.canvasWidthPx).toBeGreaterThan(0);
      expect(r.canvasHeightPx).toBeGreaterThan(0);
    }
    expect(errors).toEqual([]);
  });
});

test.describe('pre-flight against serve:study', () => {
  test.skip(!hasMocapData, 'needs MOCAP_DATA_DIR');
  let work: string;
  let receiver: Receiver;

  test.beforeAll(async () => {
    work = mkdtempSync(path.join(tmpdir(), 'study-preflight-'));
    receiver = await startReceiver({ db: path.join(work, 'results.sqlite'), prefix: '/studies/et/' });
  });
  test.afterAll(async () => {
    await receiver.stop();
    rmSync(work, { recursive: true, force: true });
  });

  test('a refusal reaches the researcher with its reason; the session that passes later records its machine once', async ({ browser }) => {
    const url = `${receiver.url}?study=${STUDY}&participant=pf-lab&automation=1&fast=1`;
    const small = await browser.newContext({ viewport: { width: 900, height: 700 } });
    await stubHardwareRenderer(small);
    const refused = await small.newPage();
    await refused.goto(url);
    expect(await refusal(refused)).toBe('window-too-small');
    const sessions = async () => (await (await receiver.admin('api/sessions')).json()) as { participant: string; refusals: string[]; environment: Record<string, unknown> | null }[];
    await expect.poll(async () => (await sessions()).find((s) => s.participant === 'pf-lab')?.refusals).toEqual(['window-too-small']);
    // The same browser session, its window enlarged, passes on reload.
    await refused.setViewportSize({ width: 1280, height: 720 });
    await refused.reload();
    await refused.getByTestId('preflight-continue').click();
    await expect(refused.getByTestId('consent-accept')).toBeVisible();
    await expect.poll(async () => (await sessions()).find((s) => s.participant === 'pf-lab')?.environment ?? null).toMatchObject({
      renderer: HARDWARE_RENDERER, softwareRenderer: false, mobile: false, viewport: { width: 1280, height: 720 }, webgl2: true,
    });
    const mine = (await sessions()).filter((s) => s.participant === 'pf-lab');
    expect(mine).toHaveLength(1);
    expect(mine[0].environment!.refreshHz).toBeGreaterThan(20);
    await refused.reload();
    await refused.getByTestId('preflight-continue').click();
    await expect(refused.getByTestId('consent-accept')).toBeVisible();
    // Still the first environment: a session records its machine once.
    const trials: TrialRecord[] = parseResults(await (await receiver.admin('api/export.json')).text());
    expect(trials.filter((t) => t.participant === 'pf-lab')).toEqual([]);
    expect((await sessions()).filter((s) => s.participant === 'pf-lab')[0].environment).toEqual(mine[0].environment);
    await small.close();
  });
});

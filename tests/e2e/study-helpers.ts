/** Shared steps of the study end-to-end tests: a simulated participant driving the real buttons. */
import { readFileSync } from 'node:fs';
import path from 'node:path';
import { fileURLToPath } from 'node:url';
import { expect, type Page } from '@playwright/test';
import { validateProtocol, type Protocol } from '../../web/src/study/protocol.ts';
import type { AutomationTrial, StudyAutomation } from '../../web/src/study/automation.ts';

export type Automated = Window & { __studyAutomation?: StudyAutomation };

export function loadProtocolFile(relativePath: string): Protocol {
  const file = path.resolve(path.dirname(fileURLToPath(import.meta.url)), '../../study-protocols', relativePath);
  const result = validateProtocol(JSON.parse(readFileSync(file, 'utf8')));
  if (!result.ok) throw new Error(result.errors.join('\n'));
  return result.protocol;
}

export function watchForErrors(page: Page): string[] {
  const errors: string[] = [];
  page.on('console', (message) => {
    // The URL too: a failed resource load says only its status.
    if (message.type() === 'error') errors.push(`${message.text()} (${message.location().url})`);
  });
  page.on('pageerror', (error) => errors.push(error.message));
  return errors;
}

export async function phase(page: Page): Promise<string> {
  return page.evaluate(() => (window as Automated).__studyAutomation!.state().phase);
}

export type TrialStep = { done: true; phase: string } | { done: false; stored: true } | { done: false; stored: false; trial: AutomationTrial };

/**
 * Waits until the trial with sequence `index` has its controls enabled, or is already stored
 * (answered before a reload), or the trials have ended.
 */
export async function waitForTrial(page: Page, index: number): Promise<TrialStep> {
  const handle = await page.waitForFunction(
    (i) => {
      const api = (window as Automated).__studyAutomation;
      // The study redirected at its end (to a platform's end page): a page without the app's module script.
      if (api === undefined) return document.readyState === 'complete' && document.querySelector('script[type="module"]') === null ? { done: true as const, phase: 'left' } : null;
      const { phase, trialsDone } = api.state();
      if (trialsDone > i) return { done: false as const, stored: true as const };
      if (phase !== 'training' && phase !== 'trials') return { done: true as const, phase };
      const t = api.currentTrial();
      return t !== null && t.ready && t.index === i ? { done: false as const, stored: false as const, trial: t } : null;
    },
    index,
    { timeout: 30_000 },
  );
  return (await handle.jsonValue()) as TrialStep;
}

/**
 * Clicks through pages (pre-flight, consent, instructions, breaks, debrief) until a trial or the end (`left` when the
 * study has redirected to another site).
 * Re-reads the phase after every click, so a page reload in between is harmless.
 */
export async function passPages(page: Page): Promise<string> {
  for (;;) {
    const where = await page.waitForFunction(() => {
      // The pre-flight comes before the study loads (and before the hook is installed).
      if (document.querySelector('[data-testid="preflight-continue"]') !== null) return 'preflight';
      if ((window as Automated).__studyAutomation !== undefined && document.querySelector('[data-testid="study"] button') !== null) return 'study';
      // Redirected away at the end (see waitForTrial).
      return document.readyState === 'complete' && document.querySelector('script[type="module"]') === null ? 'left' : null;
    });
    const at = await where.jsonValue();
    if (at === 'left') return 'left';
    if (at === 'preflight') {
      await page.getByTestId('preflight-continue').click({ timeout: 5_000 }).catch(() => undefined);
      await page.getByTestId('preflight').waitFor({ state: 'detached', timeout: 30_000 }).catch(() => undefined);
      continue;
    }
    const p = await phase(page);
    const control = { consent: 'consent-accept', instructions: null, break: 'next', 'next-part': 'next', debrief: 'next' }[p as 'consent'];
    if (control === undefined) return p;
    const target = control === null ? page.locator('[data-testid="next"], [data-testid="start"]').first() : page.getByTestId(control);
    await target.click({ timeout: 5_000 }).catch(() => undefined);
    await expect.poll(() => phase(page).catch(() => 'reloading'), { timeout: 5_000 }).not.toBe(p).catch(() => undefined);
  }
}

export async function downloadText(page: Page, testId: string): Promise<string> {
  const [download] = await Promise.all([page.waitForEvent('download'), page.getByTestId(testId).click()]);
  const stream = await download.createReadStream();
  const chunks: Buffer[] = [];
  for await (const chunk of stream) chunks.push(chunk as Buffer);
  return Buffer.concat(chunks).toString('utf8');
}

/**
 * Answers the trial at `index` with `act` and waits until the answer is stored. The dev server
 * reloads the page when anyone edits a source file; the session then resumes at the same
 * trial (that is the point of the design), so a lost answer is simply given again.
 */
export async function answerTrial(page: Page, index: number, act: (trial: AutomationTrial) => Promise<void>): Promise<TrialStep> {
  for (let attempt = 0; attempt < 4; attempt++) {
    await passPages(page);
    const step = await waitForTrial(page, index);
    if (step.done || step.stored) return step;
    await page.evaluate(() => ((window as Window & { __answering?: boolean }).__answering = true));
    try {
      await act(step.trial);
    } catch {
      continue; // the page went away under the clicks
    }
    const outcome = await page.waitForFunction(
      (i) => {
        const w = window as Automated & { __answering?: boolean };
        const api = w.__studyAutomation;
        if (api !== undefined && api.state().trialsDone > i) return 'stored';
        return w.__answering === undefined ? 'reloaded' : null;
      },
      index,
      { timeout: 30_000 },
    );
    // After a reload, waitForTrial tells whether the answer made it (stored) or must be given again.
    if ((await outcome.jsonValue()) === 'stored') return { done: false, stored: true };
  }
  throw new Error(`trial ${index} could not be answered`);
}

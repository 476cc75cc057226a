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

/**
 * True for the error of a call into the page that a navigation overtook: the document went away
 * between a wait that saw it and the next call (the completion page ending the run by itself,
 * e.g. jatos.endStudy, or a reload). Any other error — the hook's `state()` throwing, a closed
 * page — is not one.
 */
function overtakenByNavigation(error: unknown): boolean {
  return error instanceof Error && /Execution context was destroyed|Cannot find context with specified id/.test(error.message);
}

/**
 * `page.waitForFunction` and the value it found (`index`: the trial the function asks about). The
 * value is read from the document that found it, so a navigation in between loses it: then the
 * wait starts again in the new document (waitForFunction itself survives navigations).
 */
async function waitForValue<R>(page: Page, pageFunction: (index: number) => R, index = 0, options: { timeout?: number } = {}): Promise<NonNullable<R>> {
  for (;;) {
    const handle = await page.waitForFunction(pageFunction, index, options);
    try {
      return (await handle.jsonValue()) as NonNullable<R>;
    } catch (error) {
      if (!overtakenByNavigation(error)) throw error;
    }
  }
}

/**
 * The phase, or null while there is no study to ask: the page is navigating, or the document now
 * loaded has no hook (yet, or at all: the end page). The caller waits again and sees which.
 */
async function phaseIfThere(page: Page): Promise<string | null> {
  try {
    return await page.evaluate(() => (window as Automated).__studyAutomation?.state().phase ?? null);
  } catch (error) {
    if (overtakenByNavigation(error)) return null;
    throw error;
  }
}

export type TrialStep = { done: true; phase: string } | { done: false; stored: true } | { done: false; stored: false; trial: AutomationTrial };

/**
 * Waits until the trial with sequence `index` has its controls enabled, or is already stored
 * (answered before a reload), or the trials have ended.
 */
export async function waitForTrial(page: Page, index: number): Promise<TrialStep> {
  return waitForValue(
    page,
    (i: number): TrialStep | null => {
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
}

/**
 * Clicks through pages (pre-flight, consent, instructions, breaks, debrief) until a trial or the end (`left` when the
 * study has redirected to another site).
 * Re-reads the phase after every click, so a page reload in between is harmless; so is a
 * navigation between the wait and the read (the completion page ends the run on its own, e.g.
 * jatos.endStudy, right after it is shown): the loop waits again and then finds the end page.
 */
export async function passPages(page: Page): Promise<string> {
  for (;;) {
    const at = await waitForValue(page, () => {
      // The pre-flight comes before the study loads (and before the hook is installed).
      if (document.querySelector('[data-testid="preflight-continue"]') !== null) return 'preflight';
      if ((window as Automated).__studyAutomation !== undefined && document.querySelector('[data-testid="study"] button') !== null) return 'study';
      // Redirected away at the end (see waitForTrial).
      return document.readyState === 'complete' && document.querySelector('script[type="module"]') === null ? 'left' : null;
    });
    if (at === 'left') return 'left';
    if (at === 'preflight') {
      await page.getByTestId('preflight-continue').click({ timeout: 5_000 }).catch(() => undefined);
      await page.getByTestId('preflight').waitFor({ state: 'detached', timeout: 30_000 }).catch(() => undefined);
      continue;
    }
    const p = await phaseIfThere(page);
    if (p === null) continue;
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
    try {
      await page.evaluate(() => ((window as Window & { __answering?: boolean }).__answering = true));
    } catch (error) {
      if (overtakenByNavigation(error)) continue; // reloaded just as the trial got ready: wait for it again
      throw error;
    }
    try {
      await act(step.trial);
    } catch {
      continue; // the page went away under the clicks
    }
    const outcome = await waitForValue(
      page,
      (i: number) => {
        const w = window as Automated & { __answering?: boolean };
        const api = w.__studyAutomation;
        if (api !== undefined && api.state().trialsDone > i) return 'stored';
        return w.__answering === undefined ? 'reloaded' : null;
      },
      index,
      { timeout: 30_000 },
    );
    // After a reload, waitForTrial tells whether the answer made it (stored) or must be given again.
    if (outcome === 'stored') return { done: false, stored: true };
  }
  throw new Error(`trial ${index} could not be answered`);
}

/**
 * Results survive the field's failures. Many simulated participants run the short 2AFC study
 * from a build folder through `serve:study`; each is cut off at a random trial — the tab
 * closed, the renderer crashed, or the whole browser SIGKILLed — and some come back in the
 * same browser (some to the end). For part of the run the receiver itself is killed. Afterwards the
 * database must hold every trial each participant answered before the cut (the resumed ones:
 * every trial), and not one twice.
 *
 * `KILL_RESUME_SESSIONS` sets the count; the counts are written to
 * test-results/kill-resume-summary.json. The suite runs SUITE_SESSIONS (below), every kind of
 * cut included; `npm run soak` runs the long version (120 sessions).
 */
import { execFileSync } from 'node:child_process';
import { mkdirSync, mkdtempSync, rmSync, writeFileSync } from 'node:fs';
import { tmpdir } from 'node:os';
import path from 'node:path';
import { chromium, expect, test, type BrowserContext, type Page } from '@playwright/test';
import { hasMocapData, repoRoot } from '../data-dir.ts';
import { rngFor } from '../../web/src/study/random.ts';
import type { TrialRecord } from '../../web/src/study/study-records.ts';
import { startReceiver, twoAfcAnswerer, type Receiver } from './deploy-helpers.ts';
import { answerTrial, waitForTrial, type Automated } from './study-helpers.ts';
import config from '../playwright.config.ts';

/**
 * The suite's count. plans(7): tabs closed after 4 and 2 trials and left for good, and after 5
 * during the receiver outage (resumed when it is over); a renderer crashed after 2 (resumed); a
 * browser killed after 11 during the outage and one after 8, both resumed to the end; and the
 * receiver killed under a participant who answers on and finishes once it is back.
 */
const SUITE_SESSIONS = 7;
const SESSIONS = Number(process.env.KILL_RESUME_SESSIONS ?? SUITE_SESSIONS);
const LAUNCH = config.use!.launchOptions!;

type Cut = 'close-tab' | 'crash-renderer' | 'kill-browser' | 'none';

interface Plan {
  participant: string;
  /** Trials answered before the cut. */
  cutAfter: number;
  /** `none`: the receiver goes down and comes back while the participant goes on; no cut. */
  cut: Cut;
  resume: boolean;
  /** The receiver is killed after the page has loaded, and stays down until after the cut. */
  receiverDown: boolean;
  /** Extra ms between the next trial's controls enabling and the cut (uploads in flight). */
  delayMs: number;
  /** A resumed session runs to its end; else it answers a few more trials and its tab closes. */
  finishes: boolean;
}

function plans(count: number): Plan[] {
  const random = rngFor('kill-resume', String(count));
  const downFrom = Math.floor(count * 0.4);
  const downTo = downFrom + Math.max(2, Math.floor(count * 0.2));
  const cuts: Cut[] = ['close-tab', 'crash-renderer', 'kill-browser'];
  return Array.from({ length: count }, (_, i) => {
    const cut = i === downFrom - 1 ? 'none' : cuts[i % 3];
    const receiverDown = i >= downFrom && i < downTo;
    // A closed tab may be left for good (its pagehide flush is its last chance); a crash or a
    // killed browser sends nothing more, so those come back. With the receiver down, all do.
    const resume = cut !== 'close-tab' || receiverDown || random() < 0.5;
    return { participant: `kr-${count}-${i}`, cutAfter: 2 + Math.floor(random() * 10), cut, resume, receiverDown, delayMs: Math.floor(random() * 400), finishes: random() < 0.3 };
  });
}

/** Answers (or finds stored) trials until `until` are stored or the study ends; returns the count stored. */
async function answerUntil(page: Page, until: number): Promise<number> {
  const answer = twoAfcAnswerer(page);
  let index = 0;
  for (; index < until; index++) {
    const step = await answerTrial(page, index, answer);
    if (step.done) break;
  }
  return index;
}

async function openStudy(context: BrowserContext, url: string): Promise<Page> {
  const page = await context.newPage();
  await page.goto(url);
  return page;
}

/** A browser with a profile on disk, so IndexedDB outlives a SIGKILL as it does for a participant. */
async function persistentBrowser(profile: string): Promise<BrowserContext> {
  return chromium.launchPersistentContext(profile, { executablePath: LAUNCH.executablePath, args: LAUNCH.args, viewport: { width: 1280, height: 720 } });
}

function killBrowser(profile: string): void {
  // Every process of that browser: the test cannot see its PIDs, but its profile path is on their command lines.
  execFileSync('pkill', ['-KILL', '-f', `user-data-dir=${profile}`]);
}

test.describe('kill, resume and receiver outages', () => {
  test.skip(!hasMocapData, 'needs MOCAP_DATA_DIR');

  test(`${SESSIONS} sessions cut off at random trials: nothing answered is lost, nothing is stored twice`, async ({ browser }) => {
    test.setTimeout(120_000 + SESSIONS * 30_000);
    const work = mkdtempSync(path.join(tmpdir(), 'kill-resume-'));
    const db = path.join(work, 'results.sqlite');
    let receiver: Receiver = await startReceiver({ db });
    const port = receiver.port;
    const url = (p: Plan) => `${receiver.url}?study=2afc-fast&participant=${p.participant}&automation=1&fast=1`;
    const answered = new Map<string, number>();
    const finished = new Set<string>();
    const counts = { sessions: SESSIONS, cuts: { 'close-tab': 0, 'crash-renderer': 0, 'kill-browser': 0 }, resumed: 0, receiverOutages: 0 };
    const waiting: { plan: Plan; context: BrowserContext | null; profile: string | null }[] = [];

    const resume = async (plan: Plan, context: BrowserContext | null, profile: string | null) => {
      const ctx = context ?? (await persistentBrowser(profile!));
      const page = await openStudy(ctx, url(plan));
      counts.resumed++;
      if (plan.finishes) {
        answered.set(plan.participant, await answerUntil(page, Number.MAX_SAFE_INTEGER));
        await expect(page.getByTestId('completion-status')).toHaveText('Your answers are stored and sent.', { timeout: 60_000 });
        finished.add(plan.participant);
      } else {
        // Back for a few more trials, then gone again; what the page held is sent first.
        const total = await answerUntil(page, answered.get(plan.participant)! + 2);
        answered.set(plan.participant, total);
        await expect.poll(() => page.evaluate(() => (window as Automated).__studyAutomation!.state().upload?.pending), { timeout: 60_000 }).toBe(0);
      }
      await ctx.close();
    };

    let up = true;
    const receiverUp = async () => {
      if (up) return;
      receiver = await startReceiver({ db, port });
      up = true;
    };
    const receiverDown = async () => {
      await receiver.kill();
      up = false;
      counts.receiverOutages++;
    };

    try {
      for (const plan of plans(SESSIONS)) {
        if (!plan.receiverDown && waiting.length > 0) {
          // The outage is over: the sessions cut during it come back and deliver the rest.
          await receiverUp();
          for (const w of waiting.splice(0)) await resume(w.plan, w.context, w.profile);
        }
        await receiverUp(); // the page itself comes from the receiver's server
        const profile = plan.cut === 'kill-browser' ? path.join(work, `profile-${plan.participant}`) : null;
        if (profile !== null) mkdirSync(profile);
        const context = profile !== null ? await persistentBrowser(profile) : await browser.newContext();
        const page = await openStudy(context, url(plan));
        let done = await answerUntil(page, plan.receiverDown || plan.cut === 'none' ? 1 : plan.cutAfter);
        if (plan.receiverDown || plan.cut === 'none') {
          // Everything is loaded; the receiver dies under the participant, who goes on answering.
          await receiverDown();
          done = await answerUntil(page, plan.cutAfter);
        }
        if (plan.cut === 'none') {
          await receiverUp();
          done = await answerUntil(page, Number.MAX_SAFE_INTEGER);
          await expect(page.getByTestId('completion-status')).toHaveText('Your answers are stored and sent.', { timeout: 60_000 });
          answered.set(plan.participant, done);
          finished.add(plan.participant);
          await context.close();
          continue;
        }
        answered.set(plan.participant, done);
        if (done === plan.cutAfter) await waitForTrial(page, done); // the next trial is on screen
        await page.waitForTimeout(plan.delayMs);
        counts.cuts[plan.cut]++;
        if (plan.cut === 'close-tab') await page.close();
        // chrome://kill kills the tab's renderer process, as a crash does (CDP's Page.crash takes the whole headless browser down).
        else if (plan.cut === 'crash-renderer') await page.goto('chrome://kill').catch(() => undefined);
        else killBrowser(profile!);

        const keep = plan.cut === 'kill-browser' ? null : context;
        if (!plan.resume) await context.close();
        else if (plan.receiverDown) waiting.push({ plan, context: keep, profile });
        else await resume(plan, keep, profile);
      }
      await receiverUp();
      for (const w of waiting.splice(0)) await resume(w.plan, w.context, w.profile);

      // What the researcher gets. Closed tabs' last batches may still be landing: wait for them.
      const expected = [...answered.values()].reduce((a, b) => a + b, 0);
      let rows: TrialRecord[] = [];
      await expect.poll(async () => {
        rows = (await (await receiver.admin('api/export.json')).json()) as TrialRecord[];
        return rows.length;
      }, { timeout: 30_000 }).toBe(expected);

      const ids = rows.map((r) => `${r.sessionId}|${r.trialId}`);
      const duplicates = ids.length - new Set(ids).size;
      let lost = 0;
      for (const [participant, count] of answered) {
        const mine = rows.filter((r) => r.participant === participant);
        // One browser session per participant, every answered trial once, in order.
        expect(new Set(mine.map((r) => r.sessionId)).size, participant).toBeLessThanOrEqual(1);
        expect(mine.map((r) => r.sequence), participant).toEqual(Array.from({ length: count }, (_, i) => i));
        lost += Math.max(0, count - mine.length);
      }
      const sessions = (await (await receiver.admin('api/sessions')).json()) as { participant: string; finished: boolean }[];
      for (const s of sessions) expect(s.finished, s.participant).toBe(finished.has(s.participant));
      expect(sessions).toHaveLength(SESSIONS);

      const summary = { ...counts, trialsAnswered: expected, trialsReceived: rows.length, lost, duplicates, finished: finished.size, unfinished: SESSIONS - finished.size };
      mkdirSync(path.join(repoRoot, 'test-results'), { recursive: true });
      writeFileSync(path.join(repoRoot, 'test-results', 'kill-resume-summary.json'), `${JSON.stringify(summary, null, 1)}\n`);
      console.log(`kill/resume: ${JSON.stringify(summary)}`);
      expect(duplicates).toBe(0);
      expect(lost).toBe(0);
    } finally {
      await receiver.stop();
      rmSync(work, { recursive: true, force: true });
    }
  });
});

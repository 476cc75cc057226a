/**
 * Studies as a lab runs them: the folder `npm run build:study -- --mode test` wrote (global
 * setup), served under a sub-path by `npm run serve:study` (results into a real SQLite file)
 * or by a plain static server. Participants click the page's real buttons; every trial must
 * reach the database and the researcher's export, with the columns of the participant's own.
 */
import { mkdtempSync, readFileSync, rmSync } from 'node:fs';
import { tmpdir } from 'node:os';
import path from 'node:path';
import { expect, test, type Page } from '@playwright/test';
import { hasMocapData } from '../data-dir.ts';
import { RESULT_COLUMNS } from '../../web/src/study/record-schema.ts';
import { parseCsv, parseResults } from '../../web/src/study/results-export.ts';
import type { SiteManifest } from '../../web/src/site/site-manifest.ts';
import type { AutomationTrial } from '../../web/src/study/automation.ts';
import { startReceiver, startStaticHost, STUDY_BUILD_DIR, twoAfcAnswerer, type Receiver } from './deploy-helpers.ts';
import { answerTrial, downloadText, type Automated } from './study-helpers.ts';
import { openLibraryClip, watchForErrors } from './playground-helpers.ts';
import { spawnSync } from 'node:child_process';
import { repoRoot } from '../data-dir.ts';

const site = () => JSON.parse(readFileSync(path.join(STUDY_BUILD_DIR, 'site.json'), 'utf8')) as SiteManifest;

/** DSCQS: the hidden reference 5, the other 3. */
function dscqsAnswerer(page: Page) {
  return async (trial: AutomationTrial) => {
    const [a, b] = trial.referenceSide === 'A' ? [5, 3] : [3, 5];
    for (const id of [`rate-a-${a}`, `rate-b-${b}`]) {
      await page.getByTestId(id).click({ timeout: 10_000 });
      await expect(page.getByTestId(id)).toHaveClass(/selected/, { timeout: 5_000 });
    }
    await page.getByTestId('next').click({ timeout: 10_000 });
  };
}

/** Runs a session to its end; returns the number of answered trials and ms from the link to the first stimulus. */
async function runSession(page: Page, url: string, answer: (trial: AutomationTrial) => Promise<void>) {
  const opened = Date.now();
  await page.goto(url);
  let firstStimulusMs: number | null = null;
  let index = 0;
  for (; ; index++) {
    const step = await answerTrial(page, index, async (trial) => {
      firstStimulusMs ??= Date.now() - opened;
      await answer(trial);
    });
    if (step.done) break;
  }
  return { answered: index, firstStimulusMs: firstStimulusMs! };
}

test.describe('a study build served by serve:study under a sub-path', () => {
  test.skip(!hasMocapData, 'needs MOCAP_DATA_DIR');
  let work: string;
  let receiver: Receiver;

  test.beforeAll(async () => {
    work = mkdtempSync(path.join(tmpdir(), 'study-deploy-'));
    receiver = await startReceiver({ db: path.join(work, 'results.sqlite'), prefix: '/studies/et/' });
  });
  test.afterAll(async () => {
    await receiver?.stop();
    rmSync(work, { recursive: true, force: true });
  });

  for (const [id, answerer] of [['2afc-staircase-et', twoAfcAnswerer], ['dscqs-spiht', dscqsAnswerer]] as const) {
    test(`the thesis protocol ${id} runs to completion; every trial is in SQLite and export.csv`, async ({ page }) => {
      test.setTimeout(600_000);
      const participant = `deploy-${id}`;
      const url = `${receiver.url}?study=${id}&participant=${participant}&automation=1&fast=1&PROLIFIC_PID=pp-${participant}`;
      const { answered, firstStimulusMs } = await runSession(page, url, answerer(page));
      test.info().annotations.push({ type: 'first stimulus', description: `${id}: ${firstStimulusMs} ms from opening the link (cold cache)` });
      await expect(page.getByTestId('completion-status')).toHaveText('Your answers are stored and sent.');
      const local = parseResults(await downloadText(page, 'export-csv'));
      expect(local).toHaveLength(answered);

      const csv = await (await receiver.admin('api/export.csv')).text();
      expect(parseCsv(csv)[0]).toEqual([...RESULT_COLUMNS]);
      const received = parseResults(csv).filter((r) => r.participant === participant);
      // The same rows as the participant's own export, once each.
      expect(received).toEqual(local);
      const database = site().protocols.find((p) => p.id === id)!.database;
      for (const r of received) expect(r.databaseSha256).toBe(database?.sha256 ?? null);
      const sessions = (await (await receiver.admin('api/sessions')).json()) as { participant: string; finished: boolean; trials: number }[];
      expect(sessions.filter((s) => s.participant === participant)).toEqual([expect.objectContaining({ finished: true, trials: answered })]);
    });
  }

  test('the researcher endpoints need the admin token; participants read nothing', async () => {
    for (const p of ['api/export.csv', 'api/export.json', 'api/sessions']) {
      expect((await fetch(new URL(p, receiver.url))).status, p).toBe(401);
      expect((await fetch(new URL(p, receiver.url), { headers: { authorization: 'Bearer wrong' } })).status, p).toBe(401);
    }
  });
});

test.describe('a study build on a plain static host (no receiver)', () => {
  test.skip(!hasMocapData, 'needs MOCAP_DATA_DIR');

  test('runs to completion from a sub-path; the answers stay in the browser and the page says so', async ({ page }) => {
    test.setTimeout(300_000);
    const host = await startStaticHost();
    try {
      const { answered } = await runSession(page, `${host.url}?study=2afc-fast&participant=static-1&automation=1&fast=1`, twoAfcAnswerer(page));
      await expect(page.getByTestId('completion-status')).toContainText('could not be sent');
      await expect(page.getByTestId('completion-continue')).toBeVisible();
      const state = await page.evaluate(() => (window as Automated).__studyAutomation!.state());
      // Every trial and three session events (started, environment, finished) wait in the outbox.
      expect(state.upload).toMatchObject({ state: 'stopped', pending: answered + 3 });
      expect(parseResults(await downloadText(page, 'export-csv'))).toHaveLength(answered);
    } finally {
      await host.stop();
    }
  });

  test('a missing clip fails on the loading screen, naming the file and what to do', async ({ page }) => {
    const host = await startStaticHost();
    try {
      await page.route('**/mocap-data/clips/**', (route) => route.fulfill({ status: 404, body: 'gone' }));
      await page.goto(`${host.url}?study=2afc-fast&participant=static-2`);
      await expect(page.getByTestId('study-error')).toContainText('Could not load the motion clips');
      await expect(page.getByTestId('study-error')).toContainText('mocap-data/clips/');
      await expect(page.locator('[data-testid="study"]')).toContainText('reload this page');
    } finally {
      await host.stop();
    }
  });
});

test.describe('a playground build on a plain static host', () => {
  test.skip(!hasMocapData, 'needs MOCAP_DATA_DIR');

  test('npm run build with a chosen clip runs from a sub-path; without a listing it offers drag and drop', async ({ page }) => {
    test.setTimeout(300_000);
    const out = mkdtempSync(path.join(tmpdir(), 'playground-build-'));
    try {
      const built = spawnSync(process.execPath, ['web/run-ts.mjs', 'web/deploy/build-cli.ts', 'playground', '--out', out, '--clips', 'asf-amc/02/02_01.amc'], { cwd: repoRoot, encoding: 'utf8' });
      expect(built.status, built.stderr).toBe(0);
      const host = await startStaticHost(out);
      try {
        const errors = watchForErrors(page);
        await page.goto(host.url);
        await openLibraryClip(page, 'asf-amc/02/02_01.amc', 343);
        expect(errors).toEqual([]);
        await page.route('**/mocap-data/index.json', (route) => route.fulfill({ status: 404, body: 'none' }));
        await page.reload();
        await expect(page.getByTestId('status')).toContainText('Drop .bvh or .asf + .amc files');
      } finally {
        await host.stop();
      }
    } finally {
      rmSync(out, { recursive: true, force: true });
    }
  });
});

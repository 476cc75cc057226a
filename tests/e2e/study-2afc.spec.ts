import { expect, test, type Page } from '@playwright/test';
import { hasMocapData } from '../data-dir.ts';
import { adaptiveProcedure } from '../../web/src/study/adaptive-procedure.ts';
import { probabilityCorrect, type PsychometricFunction } from '../../web/src/study/psychometric.ts';
import { rngFor } from '../../web/src/study/random.ts';
import { parseResults } from '../../web/src/study/results-export.ts';
import { quantile, simulateRun } from '../../web/src/study/simulator.ts';
import type { StaircaseParams } from '../../web/src/study/staircase.ts';
import { answerTrial, downloadText, loadProtocolFile, passPages, phase, waitForTrial, watchForErrors, type Automated } from './study-helpers.ts';

/** The simulated observer: a known psychometric function of the level (fraction of coefficients dropped). */
const OBSERVER: PsychometricFunction = { shape: 'logistic', threshold: 0.95, slope: 120, guess: 0.5, lapse: 0.02 };
const protocol = loadProtocolFile('test/2afc-fast.json');

/** Answers every trial from OBSERVER by clicking the real buttons; optionally reloads once. */
async function runParticipant(page: Page, participant: string, reloadAfter: number | null) {
  const random = rngFor('e2e-observer', participant);
  await page.goto(`/?study=2afc-fast&participant=${participant}&automation=1&fast=1&PROLIFIC_PID=pp-${participant}&STUDY_ID=s1`);
  let reloaded: { before: string; after: string } | null = null;
  let index = 0;
  for (; ; index++) {
    if (reloadAfter !== null && index === reloadAfter && reloaded === null) {
      const before = await waitForTrial(page, index);
      await page.reload();
      await passPages(page);
      const after = await waitForTrial(page, index);
      expect(after).toEqual(before);
      const id = (step: typeof before) => (step.done || step.stored ? '' : step.trial.id);
      reloaded = { before: id(before), after: id(after) };
    }
    const step = await answerTrial(page, index, async (trial) => {
      const correct = random() < probabilityCorrect(OBSERVER, trial.level);
      const side = correct ? trial.referenceSide : trial.referenceSide === 'left' ? 'right' : 'left';
      await page.getByTestId(side === 'left' ? 'choose-left' : 'choose-right').click({ timeout: 10_000 });
    });
    if (step.done) break;
  }
  const state = await page.evaluate(() => (window as Automated).__studyAutomation!.state());
  return { state, answered: index, reloaded };
}

test.describe('2AFC staircase study', () => {
  test.skip(!hasMocapData, 'needs MOCAP_DATA_DIR');

  test('a simulated observer runs it end to end; the threshold is within the simulator\'s spread', async ({ page }) => {
    test.setTimeout(180_000);
    const errors = watchForErrors(page);
    const participant = "sim-01"; // fixed: every test gets a fresh browser profile, and the run stays deterministic
    const { state, answered } = await runParticipant(page, participant, null);
    expect(state.phase).toBe('completion');
    expect(state.trialsDone).toBe(answered);

    // The simulator's predicted spread for this rule and this observer.
    const params = protocol.procedure.params as StaircaseParams;
    const procedure = adaptiveProcedure('staircase', params);
    const estimates = Array.from({ length: 2000 }, (_, r) => simulateRun(procedure, OBSERVER, rngFor('spread', r)).estimate!).sort((a, b) => a - b);
    const [low, high] = [quantile(estimates, 0.005), quantile(estimates, 0.995)];
    for (const track of ['run', 'walk']) {
      const threshold = state.thresholdEstimates[track];
      expect(threshold, track).not.toBeNull();
      expect(threshold!).toBeGreaterThanOrEqual(low);
      expect(threshold!).toBeLessThanOrEqual(high);
    }

    // The export: one row per trial, and each track's answers replayed offline give its threshold.
    const records = parseResults(await downloadText(page, 'export-csv'));
    expect(records).toHaveLength(answered);
    expect(new Set(records.map((r) => r.trialId)).size).toBe(answered);
    expect(records[0].recruitment).toBe(JSON.stringify({ PROLIFIC_PID: `pp-${participant}`, STUDY_ID: 's1' }));
    expect(records[0].protocolHash).toMatch(/^[0-9a-f]{64}$/);
    for (const r of records) {
      expect(r.frames).toBeGreaterThan(0);
      expect(r.codec).toBe('wavelet');
      expect(r.knobValue).toBeCloseTo(1 - r.level, 9);
      expect(r.cr).toBeGreaterThan(1);
    }
    for (const track of ['run', 'walk']) {
      let s = procedure.start();
      for (const r of records.filter((x) => x.track === track && x.block === 'test')) {
        expect(r.level).toBeCloseTo(s.level, 9);
        s = procedure.step(s, r.correct!);
      }
      expect(procedure.threshold(s)).toBeCloseTo(state.thresholdEstimates[track]!, 12);
    }

    // The results page reads the same session from this browser's IndexedDB.
    await page.goto('/?results');
    await page.getByTestId('results-local').click();
    const table = page.getByTestId('table-thresholds');
    await expect(table.locator('tbody tr', { hasText: participant })).toHaveCount(1);
    const header = await table.locator('th').allTextContents();
    const cells = await table.locator('tbody tr', { hasText: participant }).locator('td').allTextContents();
    for (const track of ['run', 'walk']) expect(Number(cells[header.indexOf(track)])).toBeCloseTo(state.thresholdEstimates[track]!, 3);
    await expect(page.getByTestId('table-psychometric')).toBeVisible();
    expect(errors).toEqual([]);
  });

  test('reloading mid-study resumes the same trial; nothing is lost or duplicated', async ({ page }) => {
    test.setTimeout(180_000);
    const errors = watchForErrors(page);
    const participant = "reload-01";
    const { state, answered, reloaded } = await runParticipant(page, participant, 9);
    expect(reloaded).not.toBeNull();
    expect(reloaded!.after).toBe(reloaded!.before);
    expect(state.phase).toBe('completion');
    const records = parseResults(await downloadText(page, 'export-csv'));
    expect(records.map((r) => r.sequence)).toEqual(records.map((_, i) => i));
    expect(records).toHaveLength(answered);
    expect(new Set(records.map((r) => r.trialId)).size).toBe(answered);
    // The reload itself did not start a new session.
    expect(new Set(records.map((r) => r.sessionKey))).toEqual(new Set([`2afc-fast/${participant}`]));
    expect(errors).toEqual([]);
  });

  test('without &automation=1 there is no hook, and the page never names the reference', async ({ page }) => {
    await page.goto('/?study=2afc-fast&participant=plain-1');
    await page.getByTestId('consent-accept').click();
    await page.getByTestId('start').click();
    await page.getByTestId('choose-left').waitFor();
    expect(await page.evaluate(() => (window as Automated).__studyAutomation === undefined)).toBe(true);
    const html = await page.content();
    expect(html).not.toMatch(/reference|original/i);
    expect(await phase(page).catch(() => 'no hook')).toBe('no hook');
  });

  test('an unknown protocol or a missing participant id is reported, naming what is wrong', async ({ page }) => {
    await page.goto('/?study=no-such-study&participant=p1');
    await expect(page.getByTestId('study-error')).toContainText(/no protocol "no-such-study"; available: (\S+, )*2afc-fast, 2afc-staircase-et, 2afc-staircase-et-limb-scaling, /);
    await page.goto('/?study=2afc-fast');
    await expect(page.getByTestId('study-error')).toContainText('participant:');
  });
});

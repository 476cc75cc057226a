/**
 * The thesis's 2AFC staircase on the primitives codec's Et (study-protocols/2afc-staircase-et.json):
 * the page trains the protocol's primitive database (02_02 + 61_04) in the browser before the
 * first stimulus, and a participant answers the first trials with the real buttons.
 */
import { expect, test } from '@playwright/test';
import { hasMocapData } from '../data-dir.ts';
import { answerTrial, loadProtocolFile, phase, watchForErrors, type Automated } from './study-helpers.ts';

const protocol = loadProtocolFile('2afc-staircase-et.json');

test.skip(!hasMocapData, 'needs MOCAP_DATA_DIR');

test('the Et staircase builds its primitive database and runs its first trials', async ({ page }) => {
  test.setTimeout(180_000);
  expect(protocol.stimuli.codec).toBe('primitives');
  expect(protocol.stimuli.primitiveDatabase?.training).toEqual(['asf-amc/02/02_02.amc', 'asf-amc/61/61_04.amc']);
  const errors = watchForErrors(page);
  await page.goto('/?study=2afc-staircase-et&participant=e2e-et&automation=1&fast=1');
  const trials = 4;
  const levels: number[] = [];
  for (let index = 0; index < trials; index++) {
    const step = await answerTrial(page, index, async (trial) => {
      levels.push(trial.knobValue);
      await page.getByTestId(trial.referenceSide === 'left' ? 'choose-right' : 'choose-left').click({ timeout: 10_000 });
    });
    expect(step.done, `trial ${index}`).toBe(false);
  }
  await expect(page.getByTestId('study-error')).toHaveCount(0);
  const state = await page.evaluate(() => (window as Automated).__studyAutomation!.state());
  expect(state.trialsDone).toBe(trials);
  expect(['training', 'trials', 'instructions', 'break']).toContain(await phase(page));
  // The training pairs first (Et 0.05, 0.03), then the staircases' start value.
  expect(levels.slice(0, 2)).toEqual([0.05, 0.03]);
  expect(levels[2]).toBeCloseTo(0.024, 9);
  expect(errors).toEqual([]);
});

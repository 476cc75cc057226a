/**
 * A protocol with parts (test/parts-fast.json) in the browser: one consent, the training once,
 * both parts in the session's order with the page between them, one completion; every record
 * names its part and the order.
 */
import { expect, test } from '@playwright/test';
import { hasMocapData } from '../data-dir.ts';
import { parseResults } from '../../web/src/study/results-export.ts';
import { answerTrial, downloadText, passPages, watchForErrors } from './study-helpers.ts';

test('both parts run in the assigned order under one consent and one completion', async ({ page }) => {
  test.skip(!hasMocapData, 'needs MOCAP_DATA_DIR');
  test.setTimeout(120_000);
  const errors = watchForErrors(page);
  await page.goto('/?study=parts-fast&participant=parts-1&automation=1&fast=1');
  for (let index = 0; ; index++) {
    const step = await answerTrial(page, index, async (trial) => {
      await page.getByTestId(trial.referenceSide === 'left' ? 'choose-left' : 'choose-right').click({ timeout: 10_000 });
    });
    if (step.done) break;
    // After the training and the first part's two trials: the page between the parts.
    if (index === 2) {
      await expect(page.getByRole('heading')).toHaveText('Part 1 of 2 done');
      await expect(page.getByText('Half way.')).toBeVisible();
    }
  }
  await passPages(page);
  const records = parseResults(await downloadText(page, 'export-json'));
  // The training (1), then two trials per part.
  expect(records.map((r) => [r.block, r.partIndex])).toEqual([['training', 0], ['test', 0], ['test', 0], ['test', 1], ['test', 1]]);
  const order = records[0].assignedCondition!.split('>');
  expect([...order].sort()).toEqual(['high', 'low']);
  expect(records.map((r) => r.part)).toEqual([order[0], order[0], order[0], order[1], order[1]]);
  expect(records.every((r) => r.assignment === 'hash')).toBe(true);
  // Each part's staircase starts at its own level: the first test trial of a part is its startVal.
  const firstOf = (part: string) => records.find((r) => r.part === part && r.block === 'test')!.level;
  expect([firstOf('low'), firstOf('high')]).toEqual([0.8, 0.95]);
  expect(errors).toEqual([]);
});

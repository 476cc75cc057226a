import { writeFileSync } from 'node:fs';
import { tmpdir } from 'node:os';
import path from 'node:path';
import { expect, test, type Browser } from '@playwright/test';
import { hasMocapData } from '../data-dir.ts';
import { rngFor } from '../../web/src/study/random.ts';
import { parseResults } from '../../web/src/study/results-export.ts';
import { answerTrial, downloadText, watchForErrors, type Automated } from './study-helpers.ts';

/** t(0.975, 2) from a printed table: the CI of a mean over three observers. */
const T_975_DF2 = 4.302653;

/** One simulated observer: rates the original 4–5 and the compressed clip by its alpha, with noise. */
async function runObserver(browser: Browser, participant: string): Promise<string> {
  const context = await browser.newContext();
  const page = await context.newPage();
  const errors = watchForErrors(page);
  const random = rngFor('dscqs-observer', participant);
  await page.goto(`/?study=dscqs-fast&participant=${participant}&automation=1&fast=1`);
  for (let index = 0; ; index++) {
    const step = await answerTrial(page, index, async (trial) => {
      const reference = random() < 0.7 ? 5 : 4;
      const compressed = Math.max(1, Math.min(5, (trial.level >= 0.1 ? 4 : 2) + Math.floor(random() * 3) - 1));
      const [a, b] = trial.referenceSide === 'A' ? [reference, compressed] : [compressed, reference];
      if (participant === 'd3') {
        // By keyboard (README "Keyboard"): a digit rates A and moves on to B, ←/→ walk B's scale, Enter is Next.
        await page.keyboard.press(String(a));
        for (let step = 0; step < b; step++) await page.keyboard.press('ArrowRight');
        for (const id of [`rate-a-${a}`, `rate-b-${b}`]) await expect(page.getByTestId(id)).toHaveClass(/selected/, { timeout: 5_000 });
        await page.keyboard.press('Enter');
        return;
      }
      for (const id of [`rate-a-${a}`, `rate-b-${b}`]) {
        await page.getByTestId(id).click({ timeout: 10_000 });
        await expect(page.getByTestId(id)).toHaveClass(/selected/, { timeout: 5_000 });
      }
      await page.getByTestId('next').click({ timeout: 10_000 });
    });
    if (step.done) break;
  }
  expect(await page.evaluate(() => (window as Automated).__studyAutomation!.state().trialsDone)).toBe(5);
  const csv = await downloadText(page, 'export-csv');
  expect(errors).toEqual([]);
  await context.close();
  return csv;
}

test.describe('DSCQS study', () => {
  test.skip(!hasMocapData, 'needs MOCAP_DATA_DIR');

  test('three observers run it end to end; the results page DMOS equals an independent computation', async ({ browser, page }) => {
    test.setTimeout(180_000);
    const csvs = [];
    for (const participant of ['d1', 'd2', 'd3']) csvs.push(await runObserver(browser, participant));

    // Independent DMOS: from the raw A/B scores and the hidden reference position.
    const rows = csvs.flatMap((csv) => parseResults(csv)).filter((r) => r.block === 'test');
    expect(rows).toHaveLength(12);
    const byCondition = new Map<string, number[]>();
    for (const r of rows) {
      expect(['A', 'B']).toContain(r.referenceSide);
      const difference = r.referenceSide === 'A' ? r.scoreA! - r.scoreB! : r.scoreB! - r.scoreA!;
      expect(r.difference).toBe(difference);
      byCondition.set(r.condition!, [...(byCondition.get(r.condition!) ?? []), difference]);
    }

    const files = csvs.map((csv, i) => {
      const file = path.join(tmpdir(), `dscqs-e2e-${i}.csv`);
      writeFileSync(file, csv);
      return file;
    });
    await page.goto('/?results');
    await page.getByTestId('results-files').setInputFiles(files);
    const table = page.getByTestId('table-dmos');
    await expect(table.locator('tbody tr')).toHaveCount(4);
    // Three observers are too few for BT.500 to reject anyone; the screening table says so.
    await expect(page.getByTestId('table-screening').locator('tbody tr', { hasText: 'yes' })).toHaveCount(0);
    for (const [condition, diffs] of byCondition) {
      const cells = await table.locator('tbody tr', { hasText: condition }).locator('td').allTextContents();
      const mean = diffs.reduce((a, b) => a + b, 0) / diffs.length;
      const sd = Math.sqrt(diffs.reduce((a, b) => a + (b - mean) ** 2, 0) / (diffs.length - 1));
      expect(Number(cells[2])).toBe(3);
      expect(Number(cells[3])).toBeCloseTo(mean, 3);
      if (sd > 0) expect(Number(cells[5])).toBeCloseTo((T_975_DF2 * sd) / Math.sqrt(3), 3);
      expect(Number(cells[1])).toBeGreaterThan(1); // the CR the codec reached
    }
  });
});

import { expect, test, type Page } from '@playwright/test';
import { hasMocapData } from '../data-dir.ts';
import type { TrialRecord } from '../../web/src/study/study-records.ts';
import { answerTrial, watchForErrors } from './study-helpers.ts';

/** The session's records as this browser stored them (IndexedDB of the dev origin). */
async function storedRecords(page: Page, sessionKey: string): Promise<TrialRecord[]> {
  await page.goto('/?results');
  return page.evaluate((key) => new Promise<TrialRecord[]>((resolve, reject) => {
    const open = indexedDB.open('mocap-perception-lab-study');
    open.onerror = () => reject(open.error);
    open.onsuccess = () => {
      const request = open.result.transaction('trials').objectStore('trials').index('bySession').getAll(key);
      request.onsuccess = () => resolve((request.result as TrialRecord[]).sort((a, b) => a.sequence - b.sequence));
      request.onerror = () => reject(request.error);
    };
  }), sessionKey);
}

test.describe('rating procedure (crowd layout) and completion redirect', () => {
  test.skip(!hasMocapData, 'needs MOCAP_DATA_DIR');

  test('both runs are rated; the completion redirect fills in the recruitment parameter', async ({ page }) => {
    const errors = watchForErrors(page);
    await page.route('https://completion.example/**', (route) => route.fulfill({ status: 200, contentType: 'text/html', body: '<title>done</title>' }));

    await page.goto('/?study=crowd-fast&participant=c1&automation=1&fast=1&PROLIFIC_PID=pp-7');
    const questions: string[] = [];
    // Two cases in each of two runs. After the fourth answer the page redirects at once, so the
    // loop must not wait for a fifth trial on a page that is gone.
    for (let index = 0; index < 4; index++) {
      const step = await answerTrial(page, index, async () => {
        questions[index] = (await page.locator('[data-testid="study"] h1').textContent()) ?? '';
        // By mouse, then by keyboard (README "Keyboard"): ←/→ walk the half-point scale and Enter answers, a digit answers at once.
        if (index === 0) await page.getByTestId('rate-4').click({ timeout: 10_000 });
        else if (index === 2) await page.keyboard.press('4');
        else {
          for (let step = 0; step < (index === 1 ? 3 : 4); step++) await page.keyboard.press('ArrowRight');
          await expect(page.getByTestId(index === 1 ? 'rate-2' : 'rate-2.5')).toHaveClass(/highlighted/);
          await page.keyboard.press('Enter');
        }
      });
      // The fourth answer ends the study, and the redirect can beat the check that it was stored:
      // then the helper finds the page gone ('left'); the records read below show it was stored.
      const outcome = step.done ? step.phase : 'answered';
      expect(outcome, `trial ${index}`).toBe(index === 3 && outcome === 'left' ? 'left' : 'answered');
    }
    // The dev server has no results receiver (site.json receiver "none"): the page redirects at once.
    await page.waitForURL('https://completion.example/done?pid=pp-7');
    const records = await storedRecords(page, 'crowd-fast/c1');
    expect(records).toHaveLength(4);
    expect(records.map((r) => r.run)).toEqual(['overall', 'overall', 'back', 'back']);
    expect(new Set(records.map((r) => r.caseId))).toEqual(new Set(['near', 'far']));
    expect(records.map((r) => r.score)).toEqual([4, 2, 4, 2.5]);
    expect(new Set(records.map((r) => r.trialId)).size).toBe(4);
    expect(questions.slice(2)).toEqual(['How natural do the two characters at the back look?', 'How natural do the two characters at the back look?']);
    expect(errors).toEqual([]);
  });
});

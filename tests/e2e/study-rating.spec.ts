import { expect, test } from '@playwright/test';
import { hasMocapData } from '../data-dir.ts';
import type { UploadPayload } from '../../web/src/study/results-upload.ts';
import { answerTrial, watchForErrors } from './study-helpers.ts';

test.describe('rating procedure (crowd layout), upload and completion redirect', () => {
  test.skip(!hasMocapData, 'needs MOCAP_DATA_DIR');

  test('both runs are rated; the results upload (with retries) before the redirect', async ({ page }) => {
    const errors = watchForErrors(page);
    const uploads: { payload: UploadPayload; key: string | null }[] = [];
    let attempts = 0;
    await page.route('**/__e2e-upload', async (route) => {
      attempts++;
      if (attempts <= 2) return route.fulfill({ status: 503, body: 'busy' });
      uploads.push({ payload: route.request().postDataJSON() as UploadPayload, key: route.request().headers()['idempotency-key'] ?? null });
      return route.fulfill({ status: 200, body: '{}' });
    });
    await page.route('https://completion.example/**', (route) => route.fulfill({ status: 200, contentType: 'text/html', body: '<title>done</title>' }));

    await page.goto('/?study=crowd-fast&participant=c1&automation=1&fast=1&PROLIFIC_PID=pp-7');
    const questions: string[] = [];
    for (let index = 0; ; index++) {
      const step = await answerTrial(page, index, async () => {
        questions[index] = (await page.locator('[data-testid="study"] h1').textContent()) ?? '';
        await page.getByTestId(index % 2 === 0 ? 'rate-4' : 'rate-2').click({ timeout: 10_000 });
      });
      if (step.done) break;
    }
    await page.waitForURL('https://completion.example/done?pid=pp-7');
    expect(attempts).toBe(3);
    expect(uploads).toHaveLength(1);
    const { payload, key } = uploads[0];
    expect(key).toBe('crowd-fast/c1');
    const records = payload.records;
    expect(records).toHaveLength(4);
    expect(records.map((r) => r.run)).toEqual(['overall', 'overall', 'back', 'back']);
    expect(new Set(records.map((r) => r.caseId))).toEqual(new Set(['near', 'far']));
    expect(records.map((r) => r.score)).toEqual([4, 2, 4, 2]);
    expect(new Set(records.map((r) => r.trialId)).size).toBe(4);
    expect(questions.slice(2)).toEqual(['How natural do the two characters at the back look?', 'How natural do the two characters at the back look?']);
    // The two failed attempts show as console errors of the page's fetch; nothing else may.
    expect(errors.filter((e) => !e.includes('503'))).toEqual([]);
  });
});

/**
 * The results page on simulated data sets with known bad participants: the protocol's declared
 * exclusion rules exclude exactly those, the page names each with its rule and measured value,
 * and shows the analyses with all participants and after exclusion side by side.
 */
import { readFileSync } from 'node:fs';
import path from 'node:path';
import { fileURLToPath } from 'node:url';
import { expect, test, type Locator } from '@playwright/test';
import { protocolHash, validateProtocol, type Protocol } from '../../web/src/study/protocol.ts';
import type { PsychometricFunction } from '../../web/src/study/psychometric.ts';
import { toCsv } from '../../web/src/study/results-export.ts';
import { simulateStudyRecords, type SimulatedParticipant } from '../../web/src/study/simulator.ts';
import { watchForErrors } from './study-helpers.ts';

const protocolsDir = path.resolve(path.dirname(fileURLToPath(import.meta.url)), '../../study-protocols');

async function shipped(file: string): Promise<{ text: string; protocol: Protocol; hash: string }> {
  const text = readFileSync(path.join(protocolsDir, file), 'utf8');
  const result = validateProtocol(JSON.parse(text));
  if (!result.ok) throw new Error(result.errors.join('\n'));
  return { text, protocol: result.protocol, hash: await protocolHash(JSON.parse(text)) };
}

const csvFile = (name: string, text: string) => ({ name, mimeType: 'text/csv', buffer: Buffer.from(text) });

/** The cells of the body row containing `text`, by column header. */
async function rowOf(table: Locator, text: string): Promise<Record<string, string>> {
  const header = await table.locator('th').allTextContents();
  const cells = await table.locator('tbody tr', { hasText: text }).first().locator('td').allTextContents();
  return Object.fromEntries(header.map((h, i) => [h, cells[i]]));
}

test.describe('results page: declared exclusion rules', () => {
  test('2AFC: the rules from the site\'s protocol exclude the three bad participants; thresholds and fits both ways', async ({ page }) => {
    const errors = watchForErrors(page);
    const { protocol, hash } = await shipped('2afc-staircase-et.json');
    const observer = (threshold: number): PsychometricFunction => ({ shape: 'weibull', threshold, slope: 3, guess: 0.5, lapse: 0.02 });
    const participants: SimulatedParticipant[] = [
      ...[0.011, 0.012, 0.013, 0.0115, 0.0125].map((t, i) => ({ id: `p0${i + 1}`, observer: observer(t) })),
      { id: 'random-responder', observer: null },
      { id: 'slow-screen', observer: observer(0.012), refreshHz: 30 },
      { id: 'tab-switcher', observer: observer(0.012), fullscreenExits: 6 },
    ];
    const csv = toCsv(participants.flatMap((p) => simulateStudyRecords(protocol, hash, p)));

    await page.goto('/?results');
    await page.getByTestId('results-files').setInputFiles([csvFile('et-study.csv', csv)]);
    await expect(page.getByTestId('exclusion-summary')).toContainText('3 of 8 participants excluded');
    // The file on the site is the one the trials were recorded with: no warning.
    await expect(page.getByTestId('exclusion-note')).toHaveCount(0);

    const excluded = page.getByTestId('table-excluded');
    await expect(excluded.locator('tbody tr')).toHaveCount(3);
    expect(await rowOf(excluded, 'random-responder')).toMatchObject({ rule: 'catch-trial accuracy below 0.8' });
    expect(Number((await rowOf(excluded, 'random-responder')).measured)).toBeLessThan(0.8);
    expect(await rowOf(excluded, 'slow-screen')).toMatchObject({ rule: 'refresh rate outside 50–250 Hz', measured: '30' });
    expect(await rowOf(excluded, 'tab-switcher')).toMatchObject({ rule: 'more than 3 fullscreen exits', measured: '6' });
    expect(await rowOf(page.getByTestId('table-exclusion-rules'), 'catch-trial')).toMatchObject({ excluded: '1', kept: '7', skipped: '0' });

    const group = await rowOf(page.getByTestId('table-group-thresholds'), 'participant means');
    expect([group['n (all)'], group['n (after exclusion)']]).toEqual(['8', '5']);
    expect(Number(group['mean (all)'])).toBeGreaterThan(Number(group['mean (after exclusion)']));

    const pooled = page.getByTestId('table-psychometric');
    const [all, kept] = [await rowOf(pooled, 'all'), await rowOf(pooled, 'after exclusion')];
    expect([all.participants, kept.participants]).toEqual(['8', '5']);
    expect(Number(all['slope β'])).toBeLessThan(Number(kept['slope β']));

    const fits = page.getByTestId('table-participant-fits');
    await expect(fits.locator('tbody tr')).toHaveCount(8);
    expect((await rowOf(fits, 'random-responder'))['excluded by']).toBe('catch-trial accuracy below 0.8');
    expect((await rowOf(fits, 'p01'))['excluded by']).toBe('');
    expect((await rowOf(page.getByTestId('table-thresholds'), 'slow-screen'))['excluded by']).toBe('refresh rate outside 50–250 Hz');
    expect(errors).toEqual([]);
  });

  test('DSCQS: rules from a protocol file loaded with the results; DMOS both ways', async ({ page }) => {
    const errors = watchForErrors(page);
    const { text, protocol, hash } = await shipped('dscqs-spiht.json');
    const meant = (level: number) => 0.5 + ((level - 20) / 60) * 2.5;
    // The panel of the unit test, where BT.500 rejects the erratic rater (tests/unit/study-exclusion-rules.test.ts).
    const participants: SimulatedParticipant[] = [
      ...Array.from({ length: 15 }, (_, i) => ({ id: `r${String(i + 1).padStart(2, '0')}`, dscqsDifference: (t: { level: number }) => meant(t.level) + ((i % 5) - 2) * 0.1, ratingNoise: 0.8 })),
      { id: 'outlier-5', dscqsDifference: (t: { level: number }) => meant(t.level), ratingNoise: 2.5 },
      { id: 'dropout', dscqsDifference: (t: { level: number }) => meant(t.level), ratingNoise: 0.8, testTrials: 9 },
    ];
    const csv = toCsv(participants.flatMap((p) => simulateStudyRecords(protocol, hash, p)));

    await page.goto('/?results');
    await page.getByTestId('results-files').setInputFiles([csvFile('dscqs.csv', csv), { name: 'dscqs-spiht.json', mimeType: 'application/json', buffer: Buffer.from(text) }]);
    await expect(page.getByTestId('results-status')).toContainText('from 17 sessions (2 files)');
    await expect(page.getByTestId('exclusion-summary')).toContainText('2 of 17 participants excluded');
    const excluded = page.getByTestId('table-excluded');
    await expect(excluded.locator('tbody tr')).toHaveCount(2);
    expect(await rowOf(excluded, 'outlier-5')).toMatchObject({ rule: 'BT.500 observer screening' });
    expect(await rowOf(excluded, 'dropout')).toMatchObject({ rule: 'fewer than 18 test trials', measured: '9' });

    const dmos = await rowOf(page.getByTestId('table-dmos'), 'walk CR 80');
    expect([dmos['n (all)'], dmos['n (after exclusion)']]).toEqual(['16', '15']);
    expect(Number(dmos['SD (all)'])).toBeGreaterThan(Number(dmos['SD (after exclusion)']));
    expect((await rowOf(page.getByTestId('table-screening'), 'outlier-5'))['excluded by']).toBe('BT.500 observer screening');
    expect(errors).toEqual([]);
  });

  test('trials recorded with another version of the protocol: its rules are applied, with a warning', async ({ page }) => {
    const { protocol } = await shipped('2afc-staircase-et.json');
    const stale = 'f'.repeat(64);
    const participants: SimulatedParticipant[] = [{ id: 'q1', observer: null }, { id: 'q2', observer: { shape: 'weibull', threshold: 0.012, slope: 3, guess: 0.5, lapse: 0.02 } }];
    const csv = toCsv(participants.flatMap((p) => simulateStudyRecords(protocol, stale, p)));
    await page.goto('/?results');
    await page.getByTestId('results-files').setInputFiles([csvFile('old.csv', csv)]);
    await expect(page.getByTestId('exclusion-note')).toContainText(`is not the one every trial was collected with (${stale.slice(0, 12)}…); its rules are applied as written`);
    await expect(page.getByTestId('exclusion-summary')).toContainText('1 of 2 participants excluded');
  });
});

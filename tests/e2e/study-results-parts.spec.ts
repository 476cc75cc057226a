/**
 * The results page on the shipped thesis + limb-scaling study (two parts per participant):
 * which assignment decided the orders (with the warning when a balanced study fell back to
 * the hash stand-in), thresholds and fits per part, and the paired limbs − thesis comparison
 * and the order-effect check, with all participants and after the protocol's exclusion rules.
 */
import { readFileSync } from 'node:fs';
import path from 'node:path';
import { fileURLToPath } from 'node:url';
import { expect, test, type Locator } from '@playwright/test';
import { protocolHash, validateProtocol } from '../../web/src/study/protocol.ts';
import type { PsychometricFunction } from '../../web/src/study/psychometric.ts';
import { toCsv } from '../../web/src/study/results-export.ts';
import { simulateStudyRecords, type SimulatedParticipant } from '../../web/src/study/simulator.ts';
import { watchForErrors } from './study-helpers.ts';

const file = path.resolve(path.dirname(fileURLToPath(import.meta.url)), '../../study-protocols/2afc-staircase-et-vs-limb-scaling.json');

/** The cells of the first body row containing every one of `texts`, by column header. */
async function rowOf(table: Locator, ...texts: string[]): Promise<Record<string, string>> {
  const header = await table.locator('th').allTextContents();
  let rows = table.locator('tbody tr');
  for (const text of texts) rows = rows.filter({ hasText: text });
  const cells = await rows.first().locator('td').allTextContents();
  return Object.fromEntries(header.map((h, i) => [h, cells[i]]));
}

test('results page: parts compared within participants, per-part tables, the assignment that decided the orders', async ({ page }) => {
  const errors = watchForErrors(page);
  const raw = JSON.parse(readFileSync(file, 'utf8'));
  const result = validateProtocol(raw);
  if (!result.ok) throw new Error(result.errors.join('\n'));
  const protocol = result.protocol;
  const hash = await protocolHash(raw);
  const observer = (threshold: number): PsychometricFunction => ({ shape: 'weibull', threshold, slope: 3, guess: 0.5, lapse: 0.02 });
  const orders = ['thesis>limbs', 'limbs>thesis'];
  // Ten observers whose threshold is 0.008 higher with limb scaling, orders balanced by the
  // receiver except two that fell back to the hash stand-in, and a random responder.
  const participants: SimulatedParticipant[] = [
    ...Array.from({ length: 10 }, (_, i): SimulatedParticipant => {
      const t = 0.011 + (i % 4) * 0.001;
      return { id: `p${String(i).padStart(2, '0')}`, assignment: { condition: orders[i % 2], method: i < 2 ? 'hash' : 'balanced' }, observerIn: { thesis: observer(t), limbs: observer(t + 0.008) } };
    }),
    { id: 'random-responder', observer: null, assignment: { condition: orders[0], method: 'balanced' } },
  ];
  const csv = toCsv(participants.flatMap((p) => simulateStudyRecords(protocol, hash, p)));

  await page.goto('/?results');
  await page.getByTestId('results-files').setInputFiles([{ name: 'parts.csv', mimeType: 'text/csv', buffer: Buffer.from(csv) }]);
  await expect(page.getByTestId('exclusion-summary')).toContainText('1 of 11 participants excluded');

  const assignment = page.getByTestId('table-assignment');
  await expect(assignment.locator('tbody tr')).toHaveCount(2);
  expect(await rowOf(assignment, 'thesis>limbs')).toMatchObject({ participants: '6', 'balanced (receiver or JATOS)': '5', 'hash stand-in': '1', random: '0' });
  expect(await rowOf(assignment, 'limbs>thesis')).toMatchObject({ participants: '5', 'balanced (receiver or JATOS)': '4', 'hash stand-in': '1' });
  await expect(page.getByTestId('assignment-warning')).toContainText('2 of 11 sessions were assigned by the hash stand-in');

  // One row per participant and part, in that participant's order.
  const thresholds = page.getByTestId('table-thresholds');
  await expect(thresholds.locator('tbody tr')).toHaveCount(22);
  expect(await rowOf(thresholds, 'p01', 'thesis')).toMatchObject({ part: 'thesis', position: '2' });
  expect(await rowOf(thresholds, 'p01', 'limbs')).toMatchObject({ part: 'limbs', position: '1' });
  const limbs = await rowOf(page.getByTestId('table-group-thresholds'), 'limbs', 'participant means');
  const thesis = await rowOf(page.getByTestId('table-group-thresholds'), 'thesis', 'participant means');
  expect([limbs['n (all)'], limbs['n (after exclusion)']]).toEqual(['11', '10']);
  expect(Number(limbs['mean (after exclusion)'])).toBeGreaterThan(Number(thesis['mean (after exclusion)']) + 0.004);

  await expect(page.getByTestId('table-participant-fits').locator('tbody tr')).toHaveCount(22);
  const pooled = page.getByTestId('table-psychometric');
  await expect(pooled.locator('tbody tr')).toHaveCount(4);
  const [pooledLimbs, pooledThesis] = [await rowOf(pooled, 'limbs', 'after exclusion'), await rowOf(pooled, 'thesis', 'after exclusion')];
  expect([pooledLimbs.participants, pooledThesis.participants]).toEqual(['10', '10']);
  expect(Number(pooledLimbs['threshold α'])).toBeGreaterThan(Number(pooledThesis['threshold α']));

  const difference = await rowOf(page.getByTestId('table-part-differences'), 'limbs − thesis');
  expect([difference['participants (all)'], difference['participants (after exclusion)']]).toEqual(['11', '10']);
  expect(Number(difference['mean difference (after exclusion)'])).toBeGreaterThan(0.004);
  expect(Number(difference['p (two-tailed) (after exclusion)'])).toBeLessThan(0.001);
  const perParticipant = page.getByTestId('table-part-participants');
  await expect(perParticipant.locator('tbody tr')).toHaveCount(11);
  expect(await rowOf(perParticipant, 'random-responder')).toMatchObject({ order: 'thesis>limbs', 'excluded by': 'catch-trial accuracy below 0.8' });
  expect(Number((await rowOf(perParticipant, 'p03')).difference)).toBeGreaterThan(0);
  const order = await rowOf(page.getByTestId('table-order-effect'), protocol.id);
  expect(order['participants (after exclusion)']).toBe('10');
  expect(Number(order['p (two-tailed) (after exclusion)'])).toBeGreaterThan(0.05);
  expect(errors).toEqual([]);
});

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

const protocolsDir = path.resolve(path.dirname(fileURLToPath(import.meta.url)), '../../study-protocols');

async function shipped(file: string) {
  const raw = JSON.parse(readFileSync(path.join(protocolsDir, file), 'utf8'));
  const result = validateProtocol(raw);
  if (!result.ok) throw new Error(result.errors.join('\n'));
  return { protocol: result.protocol, hash: await protocolHash(raw) };
}
const csvFile = (records: Parameters<typeof toCsv>[0]) => ({ name: 'results.csv', mimeType: 'text/csv', buffer: Buffer.from(toCsv(records)) });
const observer = (threshold: number): PsychometricFunction => ({ shape: 'weibull', threshold, slope: 3, guess: 0.5, lapse: 0.02 });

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
  const { protocol, hash } = await shipped('2afc-staircase-et-vs-limb-scaling.json');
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

  await page.goto('/?results');
  await page.getByTestId('results-files').setInputFiles([csvFile(participants.flatMap((p) => simulateStudyRecords(protocol, hash, p)))]);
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

test('results page: a protocol with conditions is analysed per condition group, its assignment summarised', async ({ page }) => {
  const errors = watchForErrors(page);
  const { protocol, hash } = await shipped('test/2afc-conditions-fast.json');
  const groups = protocol.conditions!.groups.map((g) => g.id);
  const participants: SimulatedParticipant[] = Array.from({ length: 4 }, (_, i) => ({ id: `c${i}`, observer: observer(0.012), assignment: { condition: groups[i % 2], method: 'balanced' } }));
  await page.goto('/?results');
  await page.getByTestId('results-files').setInputFiles([csvFile(participants.flatMap((p) => simulateStudyRecords(protocol, hash, p)))]);
  const assignment = page.getByTestId('table-assignment');
  await expect(assignment.locator('tbody tr')).toHaveCount(2);
  for (const group of groups) expect(await rowOf(assignment, group)).toMatchObject({ participants: '2', 'balanced (receiver or JATOS)': '2', 'hash stand-in': '0' });
  // Every session balanced: nothing to warn about; no parts, so no paired comparison.
  await expect(page.getByTestId('assignment-warning')).toHaveCount(0);
  await expect(page.getByTestId('table-part-differences')).toHaveCount(0);
  const pooled = page.getByTestId('table-psychometric');
  await expect(pooled.locator('tbody tr')).toHaveCount(4);
  for (const group of groups) expect(await rowOf(pooled, group, 'all')).toMatchObject({ 'condition group': group, participants: '2' });
  expect(errors).toEqual([]);
});

/**
 * The JATOS package end to end: `package:jatos --mode test` of the short 2AFC protocol,
 * imported into the JATOS double, run from a study link by clicking the page's real buttons;
 * the study result must end FINISHED with every trial appended exactly once, and the result
 * data must read back into the answered trials. A protocol with balanced conditions, packaged
 * the same way, gets its groups from the double's batch session.
 */
import { execFile } from 'node:child_process';
import { mkdtemp, rm } from 'node:fs/promises';
import { tmpdir } from 'node:os';
import path from 'node:path';
import { promisify } from 'node:util';
import { expect, test } from '@playwright/test';
import { hasMocapData, repoRoot } from '../data-dir.ts';
import { startJatosDouble, type JatosDouble } from '../jatos-double/server.ts';
import { CONDITIONS_FIELD, type BatchAssignment } from '../../web/src/study/jatos.ts';
import { parseJatosResults } from '../../web/src/study/results-export.ts';
import type { UploadBatch } from '../../web/src/study/upload-wire.ts';
import { answerTrial, watchForErrors } from './study-helpers.ts';

const PROTOCOL = 'study-protocols/test/2afc-fast.json';
const CONDITIONS_PROTOCOL = 'study-protocols/test/2afc-conditions-fast.json';

let work: string;
let jatos: JatosDouble;
let conditionsJatos: JatosDouble;

test.describe('2AFC study inside JATOS', () => {
  test.skip(!hasMocapData, 'needs MOCAP_DATA_DIR');

  test.beforeAll(async () => {
    test.setTimeout(900_000); // builds the codec (cargo, WASM) and the app
    work = await mkdtemp(path.join(tmpdir(), 'study-jatos-e2e-'));
    const packaged = async (protocol: string, name: string) => {
      const jzip = path.join(work, name);
      await promisify(execFile)('node', ['web/run-ts.mjs', 'web/deploy/package-jatos-cli.ts', '--out', jzip, '--mode', 'test', protocol], { cwd: repoRoot, maxBuffer: 1 << 26 });
      return startJatosDouble(jzip);
    };
    jatos = await packaged(PROTOCOL, 'study.jzip');
    conditionsJatos = await packaged(CONDITIONS_PROTOCOL, 'conditions.jzip');
  });

  test.afterAll(async () => {
    await jatos?.close();
    await conditionsJatos?.close();
    if (work !== undefined) await rm(work, { recursive: true, force: true });
  });

  test('a participant from a study link answers every trial; the run ends FINISHED with each trial appended once', async ({ page }) => {
    test.setTimeout(240_000);
    const errors = watchForErrors(page);
    await page.goto(jatos.studyLink({ automation: '1', fast: '1', PROLIFIC_PID: 'pp-jatos-1', STUDY_ID: 's1', SESSION_ID: 'se1' }));

    const answered: { id: string; choice: 'left' | 'right' }[] = [];
    for (let index = 0; ; index++) {
      const step = await answerTrial(page, index, async (trial) => {
        // Alternate sides: the staircase moves both ways and ends by its reversal rule.
        const choice = index % 2 === 0 ? 'left' : 'right';
        await page.getByTestId(choice === 'left' ? 'choose-left' : 'choose-right').click({ timeout: 10_000 });
        answered.push({ id: trial.id, choice });
      });
      if (step.done) break;
    }
    expect(answered.length).toBeGreaterThan(2);

    // The page ends the run itself (jatos.endStudy, this protocol has no redirect): JATOS's end page.
    await expect(page.getByTestId('jatos-end')).toBeVisible({ timeout: 60_000 });
    const [run] = jatos.studyResults();
    expect(run.state).toBe('FINISHED');
    expect(run.urlQueryParameters).toMatchObject({ PROLIFIC_PID: 'pp-jatos-1', STUDY_ID: 's1', SESSION_ID: 'se1' });
    expect(run.componentResults.map((c) => c.state)).toEqual(['FINISHED']);

    // Exactly once on the wire: no recordId repeats across everything the page appended.
    const { data, appends } = run.componentResults[0];
    const batches = appends.map((body) => {
      expect(body.endsWith('\n')).toBe(true);
      return JSON.parse(body) as UploadBatch;
    });
    const recordIds = batches.flatMap((b) => b.records.map((r) => r.recordId));
    expect(new Set(recordIds).size).toBe(recordIds.length);
    const trialRecords = batches.flatMap((b) => b.records.filter((r) => r.kind === 'trial'));
    expect(trialRecords).toHaveLength(answered.length);
    expect(batches.flatMap((b) => b.records.flatMap((r) => (r.kind === 'event' ? [r.event] : [])))).toEqual(expect.arrayContaining(['started', 'finished']));
    for (const b of batches) expect(b.session).toMatchObject({ participant: 'pp-jatos-1', protocolId: '2afc-fast', recruitment: { PROLIFIC_PID: 'pp-jatos-1', STUDY_ID: 's1', SESSION_ID: 'se1' } });

    // The researcher's side: JATOS's result data reads back into the answered trials, in order.
    const records = parseJatosResults(data);
    expect(records.map((r) => r.trialId)).toEqual(answered.map((a) => `2afc-fast/pp-jatos-1/${a.id}`));
    expect(records.map((r) => r.sequence)).toEqual(answered.map((_, i) => i));
    for (const [i, r] of records.entries()) {
      expect(r.participant).toBe('pp-jatos-1');
      expect(r.protocolId).toBe('2afc-fast');
      expect(r.sessionKey).toBe('2afc-fast/pp-jatos-1');
      expect(r.response).toContain(answered[i].choice);
      expect(JSON.parse(r.recruitment)).toEqual({ PROLIFIC_PID: 'pp-jatos-1', STUDY_ID: 's1', SESSION_ID: 'se1' });
    }
    expect(errors).toEqual([]);
  });

  test('balanced conditions: two participants in turn get the two groups from the batch session, recorded as balanced', async ({ page }) => {
    test.setTimeout(240_000);
    const errors = watchForErrors(page);
    for (const [n, expected] of [[1, 'start-90'], [2, 'start-95']] as const) {
      await page.goto(conditionsJatos.studyLink({ automation: '1', fast: '1', participant: `pp-cond-${n}` }));
      for (let index = 0; ; index++) {
        const step = await answerTrial(page, index, () => page.getByTestId('choose-left').click({ timeout: 10_000 }));
        if (step.done) break;
      }
      await expect(page.getByTestId('jatos-end')).toBeVisible({ timeout: 60_000 });
      const run = conditionsJatos.studyResults()[n - 1];
      expect(run.state).toBe('FINISHED');
      const records = parseJatosResults(run.componentResults[0].data);
      expect(records.length).toBeGreaterThan(0);
      for (const r of records) expect({ condition: r.assignedCondition, assignment: r.assignment }).toEqual({ condition: expected, assignment: 'balanced' });
    }
    // The batch session holds both places, the first one finished (it still counts, so the second got the other group).
    const places = Object.values((conditionsJatos.batchSession().data as Record<string, Record<string, Record<string, BatchAssignment>>>)[CONDITIONS_FIELD])[0];
    expect(Object.values(places).map((p) => [p.condition, p.finished])).toEqual([['start-90', true], ['start-95', true]]);
    expect(errors).toEqual([]);
  });
});

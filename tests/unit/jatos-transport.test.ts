/**
 * web/src/study/jatos.ts against the JATOS double: its jatos.js runs in a small window-like
 * context in Node (tests/jatos-double/component-page.ts) and talks HTTP and WebSocket to
 * tests/jatos-double/server.ts, so start-up, appended batches, component changes and the end
 * are checked against the study result JATOS keeps.
 */
import { mkdtemp, rm } from 'node:fs/promises';
import { tmpdir } from 'node:os';
import path from 'node:path';
import { afterAll, beforeAll, describe, expect, it } from 'vitest';
import { writeJatosArchive } from '../../web/deploy/jatos-package.ts';
import { endInJatos, jatosApi, jatosHost, jatosParticipant, jatosSession, jatosTransport, type JatosApi } from '../../web/src/study/jatos.ts';
import { parseJatosResults } from '../../web/src/study/results-export.ts';
import { TransportError } from '../../web/src/study/results-transport.ts';
import type { TrialRecord } from '../../web/src/study/study-records.ts';
import type { UploadBatch } from '../../web/src/study/upload-wire.ts';
import { repoRoot } from '../data-dir.ts';
import { openComponent as openPage } from '../jatos-double/component-page.ts';
import { writeFakeSite } from '../jatos-double/fake-site.ts';
import { startJatosDouble, type JatosDouble } from '../jatos-double/server.ts';

let work: string;
let jatos: JatosDouble;
beforeAll(async () => {
  work = await mkdtemp(path.join(tmpdir(), 'jatos-transport-test-'));
  await writeFakeSite(path.join(work, 'site'), repoRoot, ['study-protocols/test/2afc-fast.json', 'study-protocols/test/crowd-fast.json']);
  await writeJatosArchive(path.join(work, 'site'), path.join(work, 'study.jzip'));
  jatos = await startJatosDouble(path.join(work, 'study.jzip'));
});
afterAll(async () => {
  await jatos?.close();
  await rm(work, { recursive: true, force: true });
});

const openComponent = (url: string) => openPage(jatos, url);

function batch(sessionId: string, trialIds: string[]): UploadBatch {
  return {
    version: 1,
    session: { sessionId, sessionKey: '2afc-fast/pp-1', participant: 'pp-1', protocolId: '2afc-fast', protocolHash: 'a'.repeat(64), startedAt: '2025-01-01T00:00:00.000Z', recruitment: {} },
    records: [
      ...trialIds.map((trialId, sequence) => ({ recordId: trialId, kind: 'trial' as const, trial: { trialId, sequence } as unknown as TrialRecord })),
      { recordId: `${sessionId}/started`, kind: 'event' as const, event: 'started' as const, at: '2025-01-01T00:00:00.000Z' },
    ],
  };
}

async function until(check: () => boolean): Promise<void> {
  for (let i = 0; i < 200 && !check(); i++) await new Promise((resolve) => setTimeout(resolve, 10));
  expect(check()).toBe(true);
}

describe('jatos.ts with the JATOS double', () => {
  it('starts from the component input and the study link, appends each batch once, moves on, and ends FINISHED with a redirect', async () => {
    const first = await openComponent(jatos.studyLink({ PROLIFIC_PID: 'pp-1', STUDY_ID: 'st-9', SESSION_ID: 'se-3', automation: '1' }));
    expect(first.run().state).toBe('STARTED');
    const start = await jatosSession(first.context);
    expect(start).not.toBeNull();
    expect(first.run().state).toBe('DATA_RETRIEVED');
    expect(first.run().componentResults.map((c) => c.state)).toEqual(['DATA_RETRIEVED']);
    expect(start!.protocolId).toBe('2afc-fast');
    expect(start!.participant).toBe('pp-1');
    expect(start!.recruitment).toEqual({ PROLIFIC_PID: 'pp-1', STUDY_ID: 'st-9', SESSION_ID: 'se-3' });
    expect(Object.fromEntries(start!.params)).toEqual({ PROLIFIC_PID: 'pp-1', STUDY_ID: 'st-9', SESSION_ID: 'se-3', automation: '1', study: '2afc-fast', participant: 'pp-1' });
    expect(start!.last).toBe(false);

    const transport = jatosTransport(start!.api);
    await transport.send(batch('session-aaaa', ['t0', 't1']), { final: false });
    await transport.send(batch('session-aaaa', ['t2']), { final: true });
    const data = first.run().componentResults[0].data;
    expect(first.run().componentResults[0].appends).toHaveLength(2);
    expect(data.split('\n').filter((l) => l !== '')).toHaveLength(2);
    expect(parseJatosResults(data).map((r) => r.trialId)).toEqual(['t0', 't1', 't2']);

    endInJatos(start!, undefined);
    await until(() => first.navigations.length === 1);
    const second = jatos.study.componentList[1];
    expect(first.navigations[0]).toBe(`${jatos.origin}/publix/${first.runUuid}/${second.uuid}/start`);

    const next = await openComponent(first.navigations[0]);
    expect(next.run().componentResults.map((c) => c.state)).toEqual(['FINISHED', 'STARTED']);
    const secondStart = await jatosSession(next.context);
    expect(secondStart!.protocolId).toBe('crowd-fast');
    expect(secondStart!.last).toBe(true);
    // As study-app.ts uses it: StudyOptions.host.
    const host = jatosHost(secondStart!);
    await host.transport({} as never).send(batch('session-bbbb', ['u0']), { final: false });
    host.finish('https://completion.example/done?pid=pp-1&s=st-9');
    await until(() => next.navigations.length === 1);
    expect(next.navigations[0]).toBe('https://completion.example/done?pid=pp-1&s=st-9');
    const run = next.run();
    expect(run.state).toBe('FINISHED');
    expect(run.confirmationCode).not.toBeNull();
    expect(run.componentResults.map((c) => c.state)).toEqual(['FINISHED', 'FINISHED']);
    expect(parseJatosResults(run.componentResults[1].data).map((r) => r.trialId)).toEqual(['u0']);
    // JATOS's "Export results: data" concatenates the component results; both read back.
    expect(parseJatosResults(run.componentResults.map((c) => c.data).join('')).map((r) => r.trialId)).toEqual(['t0', 't1', 't2', 'u0']);
  });

  it('after the last protocol without a redirect, jatos.endStudy shows the end page; a batch after the end is refused as a TransportError', async () => {
    const page = await openComponent(jatos.studyLink({ participant: 'lab-7' }));
    const start = (await jatosSession(page.context))!;
    expect(start.participant).toBe('lab-7');
    expect(start.recruitment).toEqual({});
    // Pretend the researcher deactivated the second component: this one is then the last.
    const last = { ...start, last: true };
    endInJatos(last, undefined);
    await until(() => page.navigations.length === 1);
    expect(page.navigations[0]).toBe(`${jatos.origin}/publix/${page.runUuid}/end`);
    const end = await fetch(page.navigations[0], { redirect: 'follow' });
    expect(await end.text()).toContain('The study is finished.');
    expect(page.run().state).toBe('FINISHED');
    const refused = jatosTransport(start.api).send(batch('session-cccc', ['v0']), { final: false });
    await expect(refused).rejects.toBeInstanceOf(TransportError);
    await expect(refused).rejects.toThrow(/JATOS did not store the answers \(403 Impossible to put result data/);
    expect(page.run().componentResults[0].data).toBe('');
  });

  it('outside JATOS there is no session; a component without a protocol, or a jatos.js that never loads, is reported', async () => {
    expect(jatosApi({})).toBeNull();
    expect(await jatosSession({})).toBeNull();
    const api = (input: unknown, loads = true): JatosApi => ({
      onLoad: (callback) => void (loads && callback()),
      componentJsonInput: input,
      urlQueryParameters: {},
      studyResultId: '12',
      componentPos: 1,
      componentList: [{ uuid: 'c1', title: 'A', active: true, position: 1 }],
      appendResultData: () => Promise.resolve(),
      startNextComponent: () => undefined,
      endStudy: () => undefined,
      endStudyAndRedirect: () => undefined,
      batchSession: { find: () => undefined, add: () => Promise.resolve(), replace: () => Promise.resolve() },
      batchSessionVersioning: true,
    });
    await expect(jatosSession({ jatos: api({}) })).rejects.toThrow(/JSON input names no protocol; set it to \{"protocol": "<id>"\}/);
    await expect(jatosSession({ jatos: api({ protocol: 'x' }, false) }, 50)).rejects.toThrow(/did not finish loading/);
    expect((await jatosSession({ jatos: api({ protocol: 'x' }) }))!.participant).toBe('jatos-12');
  });

  it('names the participant from participant, else PROLIFIC_PID, else the study result', () => {
    const base = { studyResultId: 5 } as unknown as JatosApi;
    expect(jatosParticipant({ ...base, urlQueryParameters: { participant: 'a', PROLIFIC_PID: 'b' } })).toBe('a');
    expect(jatosParticipant({ ...base, urlQueryParameters: { PROLIFIC_PID: 'b' } })).toBe('b');
    expect(jatosParticipant({ ...base, urlQueryParameters: {} })).toBe('jatos-5');
  });

  it('reads result data once per record even when a batch was appended twice, and names a line that is not a batch', () => {
    const one = JSON.stringify(batch('session-dddd', ['w0', 'w1']));
    const again = JSON.stringify(batch('session-dddd', ['w1', 'w2']));
    expect(parseJatosResults(`${one}\n${one}\n${again}\n`).map((r) => r.trialId)).toEqual(['w0', 'w1', 'w2']);
    expect(() => parseJatosResults(`${one}\nnot json\n`)).toThrow(/line 2: not JSON/);
    expect(() => parseJatosResults('{"a":1}\n')).toThrow(/line 1: not an answer batch/);
  });
});

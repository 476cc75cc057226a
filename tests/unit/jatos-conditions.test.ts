/**
 * Balanced condition groups inside JATOS (web/src/study/jatos.ts `jatosHost().assign`): many
 * simulated participants, each its own component page with the double's jatos.js and its own
 * batch channel, assign through the double's batch session (tests/jatos-double/server.ts),
 * partly at the same moment so that JATOS refuses stale versions and the pages try again; then
 * sessions finish, go silent or keep answering while a clock moves past the abandon timeout.
 */
import { readFileSync } from 'node:fs';
import { mkdtemp, rm } from 'node:fs/promises';
import { tmpdir } from 'node:os';
import path from 'node:path';
import { afterAll, beforeAll, describe, expect, it } from 'vitest';
import { writeJatosArchive } from '../../web/deploy/jatos-package.ts';
import { ASSIGN_ATTEMPTS, CONDITIONS_FIELD, jatosHost, jatosSession, LAST_SEEN_EVERY_MS, type BatchAssignment, type JatosApi, type JatosStudyStart } from '../../web/src/study/jatos.ts';
import { protocolHash, validateProtocol, type Protocol } from '../../web/src/study/protocol.ts';
import type { StudyHost } from '../../web/src/study/study-app.ts';
import type { SessionRecord } from '../../web/src/study/study-records.ts';
import type { UploadBatch } from '../../web/src/study/upload-wire.ts';
import { repoRoot } from '../data-dir.ts';
import { openComponent } from '../jatos-double/component-page.ts';
import { writeFakeSite } from '../jatos-double/fake-site.ts';
import { startJatosDouble, type JatosDouble } from '../jatos-double/server.ts';

const ABANDON_MINUTES = 30;
const T0 = Date.parse('2026-03-02T09:00:00Z');
const minutes = (n: number) => n * 60_000;

let work: string;
let jatos: JatosDouble;
let protocol: Protocol;
let hash: string;
let clock = T0;

beforeAll(async () => {
  work = await mkdtemp(path.join(tmpdir(), 'jatos-conditions-test-'));
  await writeFakeSite(path.join(work, 'site'), repoRoot, ['study-protocols/test/2afc-fast.json']);
  await writeJatosArchive(path.join(work, 'site'), path.join(work, 'study.jzip'));
  jatos = await startJatosDouble(path.join(work, 'study.jzip'));
  const base = JSON.parse(readFileSync(path.join(repoRoot, 'study-protocols/test/2afc-fast.json'), 'utf8')) as Record<string, unknown>;
  const group = (id: string, startVal: number) => ({ id, overrides: { procedure: { params: { startVal } } } });
  const raw = { ...base, id: 'conditions-jatos', conditions: { assignment: 'balanced', abandonAfterMinutes: ABANDON_MINUTES, groups: [group('low', 0.8), group('mid', 0.9), group('high', 0.95)] } };
  const result = validateProtocol(raw);
  if (!result.ok) throw new Error(result.errors.join('\n'));
  protocol = result.protocol;
  hash = await protocolHash(raw);
});
afterAll(async () => {
  await jatos?.close();
  await rm(work, { recursive: true, force: true });
});

interface Participant {
  id: string;
  host: StudyHost;
  session: SessionRecord;
}

/** A participant's page from the study link, with the host study-app.ts would get. */
async function participant(id: string): Promise<Participant> {
  const page = await openComponent(jatos, jatos.studyLink({ participant: id }));
  const start = (await jatosSession(page.context))!;
  const host = jatosHost(start, { now: () => clock });
  const session = { sessionId: `session-${id}`, sessionKey: `${protocol.id}/${id}`, participant: id, protocolId: protocol.id, protocolHash: hash, recruitment: {}, createdAt: new Date(T0).toISOString() } as SessionRecord;
  return { id, host, session };
}

function batch(p: Participant, finished: boolean): UploadBatch {
  const s = p.session;
  return {
    version: 1,
    session: { sessionId: s.sessionId, sessionKey: s.sessionKey, participant: s.participant, protocolId: s.protocolId, protocolHash: s.protocolHash, startedAt: s.createdAt, recruitment: {} },
    records: [{ recordId: `${s.sessionId}/${finished ? 'finished' : 'started'}`, kind: 'event', event: finished ? 'finished' : 'started', at: new Date(clock).toISOString() }],
  };
}

const places = () => (jatos.batchSession().data as Record<string, Record<string, Record<string, BatchAssignment>>>)[CONDITIONS_FIELD][`${protocol.id}@${hash}`];
const assign = (p: Participant) => p.host.assign!(p.session, protocol);
const counts = (conditions: string[]) => Object.fromEntries(['low', 'mid', 'high'].map((g) => [g, conditions.filter((c) => c === g).length]));

describe('balanced conditions in the JATOS batch session', () => {
  it('the double is JATOS: a stale version or a patch that does not apply is refused, a stored patch reaches every open page', async () => {
    const [a, b] = [await openComponent(jatos, jatos.studyLink({ participant: 'probe-a' })), await openComponent(jatos, jatos.studyLink({ participant: 'probe-b' }))];
    const [ja, jb] = [(await jatosSession(a.context))!.api, (await jatosSession(b.context))!.api];
    const version = jatos.batchSession().version;
    await ja.batchSession.add('/probe', { n: 1 });
    expect(jatos.batchSession()).toMatchObject({ data: { probe: { n: 1 } }, version: version + 1 });
    await expect.poll(() => jb.batchSession.find('/probe/n')).toBe(1);
    // b's copy is current: its versioned patch goes through; a's is now one behind.
    await jb.batchSession.replace('/probe/n', 2);
    await expect.poll(() => ja.batchSession.find('/probe/n')).toBe(2);
    const conflicts = jatos.batchSession().versionConflicts;
    // Refused when an operation cannot apply (the reason is fast-json-patch's), and nothing is stored.
    await expect(Promise.resolve(ja.batchSession.add('/probe/x/y', 1))).rejects.toBe('Failed to apply patch: Cannot perform an `add` operation at the desired path');
    await expect(Promise.resolve(ja.batchSession.replace('/probe/none', 1))).rejects.toBe('Failed to apply patch: Cannot perform the operation at a path that does not exist');
    expect(jatos.batchSession().version).toBe(version + 2);
    expect(jatos.batchSession().data).toEqual({ probe: { n: 2 } });
    // Reading through a missing field throws, as fast-json-patch's getValueByPointer does in jatos.js.
    expect(ja.batchSession.find('/probe/n')).toBe(2);
    expect(ja.batchSession.find('/probe/none')).toBeUndefined();
    expect(() => ja.batchSession.find('/none/deeper')).toThrow(/Cannot read properties of undefined/);
    // Two pages writing from the same version: the second is refused, unless it sends unversioned.
    const both = await Promise.allSettled([ja.batchSession.add('/probe/a', 1), jb.batchSession.add('/probe/b', 1)]);
    expect(both.map((r) => r.status).sort()).toEqual(['fulfilled', 'rejected']);
    expect(String((both.find((r) => r.status === 'rejected') as PromiseRejectedResult).reason)).toMatch(/^Version mismatch \(client version: \d+, current: \d+\)\.$/);
    expect(jatos.batchSession().versionConflicts).toBe(conflicts + 1);
    jb.batchSessionVersioning = false;
    ja.batchSessionVersioning = false;
    await Promise.all([ja.batchSession.add('/probe/c', 1), jb.batchSession.add('/probe/d', 1)]);
    expect(jatos.batchSession().versionConflicts).toBe(conflicts + 1);
    expect(Object.keys(jatos.batchSession().data as { probe: object }).length).toBe(1);
    expect(Object.keys((jatos.batchSession().data as { probe: object }).probe).sort()).toEqual(expect.arrayContaining(['c', 'd', 'n']));
  });

  it('30 participants over 3 groups, 7 or 8 at a time, end 10/10/10; conflicts were retried; abandoned places free up after the timeout', async () => {
    const conflictsBefore = jatos.batchSession().versionConflicts;
    const people: Participant[] = [];
    const assigned: string[] = [];
    // Uneven waves: pages that chose from the same data and all got stored would unbalance the groups.
    for (const size of [7, 8, 7, 8]) {
      const group = await Promise.all(Array.from({ length: size }, (_, i) => participant(`pp-${people.length + i}`)));
      const answers = await Promise.all(group.map(assign));
      expect(answers.every((a) => a.method === 'balanced')).toBe(true);
      people.push(...group);
      assigned.push(...answers.map((a) => a.condition));
    }
    expect(people).toHaveLength(30);
    expect(counts(assigned)).toEqual({ low: 10, mid: 10, high: 10 });
    expect(jatos.batchSession().versionConflicts - conflictsBefore).toBeGreaterThan(0);
    const stored = places();
    expect(Object.keys(stored)).toHaveLength(30);
    for (const [i, p] of people.entries()) expect(stored[p.session.sessionId]).toEqual({ condition: assigned[i], assignedAt: T0, lastSeenAt: T0, finished: false });

    // Asked again (a reload before the group was saved), a session keeps its place and writes nothing.
    const version = jatos.batchSession().version;
    expect(await assign(people[4])).toEqual({ condition: assigned[4], method: 'balanced' });
    expect(jatos.batchSession().version).toBe(version);

    // Everybody finishes except three of "mid", who go silent, and one of "high", still answering.
    const silent = people.filter((_, i) => assigned[i] === 'mid').slice(0, 3);
    const answering = people.find((_, i) => assigned[i] === 'high')!;
    clock = T0 + minutes(5);
    for (const p of people) if (!silent.includes(p) && p !== answering) await p.host.transport(p.session).send(batch(p, true), { final: false });
    expect(Object.values(places()).filter((e) => e.finished)).toHaveLength(26);
    // A batch soon after the last refresh writes nothing; one later moves lastSeenAt.
    clock = T0 + minutes(5);
    await answering.host.transport(answering.session).send(batch(answering, false), { final: false });
    const afterFirst = jatos.batchSession().version;
    clock += LAST_SEEN_EVERY_MS / 2;
    await answering.host.transport(answering.session).send(batch(answering, false), { final: false });
    expect(jatos.batchSession().version).toBe(afterFirst);
    clock = T0 + minutes(25);
    await answering.host.transport(answering.session).send(batch(answering, false), { final: false });
    expect(places()[answering.session.sessionId]).toMatchObject({ lastSeenAt: T0 + minutes(25), finished: false });

    // Within the timeout the silent sessions still hold their places: a newcomer ties to the first group.
    clock = T0 + minutes(ABANDON_MINUTES - 1);
    const early = await participant('pp-early');
    expect((await assign(early)).condition).toBe('low');
    // Past it, their three places are free (the answering one is not): live low 11, mid 7, high 10.
    clock = T0 + minutes(ABANDON_MINUTES + 1);
    const late = await Promise.all(Array.from({ length: 4 }, (_, i) => participant(`pp-late-${i}`)));
    const lateAnswers: string[] = [];
    for (const p of late) lateAnswers.push((await assign(p)).condition);
    expect(lateAnswers).toEqual(['mid', 'mid', 'mid', 'mid']);
    const live = Object.values(places()).filter((e) => e.finished || clock - e.lastSeenAt < minutes(ABANDON_MINUTES)).map((e) => e.condition);
    expect(counts(live)).toEqual({ low: 11, mid: 11, high: 10 });
    const spread = Object.values(counts(live));
    expect(Math.max(...spread) - Math.min(...spread)).toBeLessThanOrEqual(1);
    console.log(`jatos-conditions: ${jatos.batchSession().versionConflicts - conflictsBefore} stale-version refusals retried; live ${JSON.stringify(counts(live))}`);
  });

  it('without an open batch channel every write is refused: the assignment gives up with the reason (study-app then uses the hash rule)', async () => {
    let tries = 0;
    const refuse = () => {
      tries++;
      return Promise.reject("Can't send batch session patch. No open batch channel.");
    };
    const api = { batchSession: { find: () => undefined, add: refuse, replace: refuse }, batchSessionVersioning: true } as unknown as JatosApi;
    const host = jatosHost({ api } as JatosStudyStart, { now: () => clock });
    const p = await participant('pp-offline');
    await expect(host.assign!(p.session, protocol)).rejects.toThrow(`no place stored after ${ASSIGN_ATTEMPTS} tries (Can't send batch session patch. No open batch channel.)`);
    expect(tries).toBe(ASSIGN_ATTEMPTS);
    expect(api.batchSessionVersioning).toBe(true);
  });
});

import 'fake-indexeddb/auto';
import { createServer, type IncomingMessage, type Server } from 'node:http';
import type { AddressInfo } from 'node:net';
import { afterAll, beforeAll, describe, expect, it } from 'vitest';
import { httpTransport } from '../../web/src/study/http-transport.ts';
import { TransportError, type ResultsTransport } from '../../web/src/study/results-transport.ts';
import type { SessionRecord } from '../../web/src/study/study-records.ts';
import { StudyStore, type OutboxEntry } from '../../web/src/study/study-store.ts';
import { nextBatch, sessionHeader, UploadSender } from '../../web/src/study/upload-sender.ts';
import { MAX_BATCH_BYTES, MAX_BATCH_RECORDS, type UploadBatch } from '../../web/src/study/upload-wire.ts';

const session = {
  sessionKey: 'proto/p1', sessionId: 'a1b2c3d4-0000-4000-8000-000000000001', writeKey: 'k'.repeat(64), protocolId: 'proto',
  protocolHash: 'f'.repeat(64), participant: 'p1', recruitment: {}, createdAt: '2026-12-18T00:00:00.000Z',
} as unknown as SessionRecord;

function entry(i: number, padding = 0): OutboxEntry {
  const recordId = `proto/p1/t${i}`;
  return { recordId, sessionKey: 'proto/p1', order: i, record: { recordId, kind: 'event', event: 'started', at: session.createdAt, data: { pad: 'x'.repeat(padding) } } };
}

async function storeWith(name: string, count: number): Promise<StudyStore> {
  const store = await StudyStore.open(name);
  await store.saveSession(session, Array.from({ length: count }, (_, i) => entry(i)));
  return store;
}

/** A transport that fails the first `failures` sends with `status`, then delivers. */
function flaky(failures: number, status: number | null) {
  const delivered: UploadBatch[] = [];
  const finals: boolean[] = [];
  let calls = 0;
  const transport: ResultsTransport = {
    describe: 'test',
    async send(batch, { final }) {
      finals.push(final);
      if (calls++ < failures) throw new TransportError(`down (${calls})`, status);
      delivered.push(batch);
    },
  };
  return { transport, delivered, finals, calls: () => calls };
}

const noWait = async () => undefined;

describe('upload sender', () => {
  it('batches within the wire limits, oldest first, at least one record per batch', () => {
    const header = sessionHeader(session);
    const many = Array.from({ length: 120 }, (_, i) => entry(i));
    expect(nextBatch(header, many).records).toHaveLength(MAX_BATCH_RECORDS);
    const big = Array.from({ length: 5 }, (_, i) => entry(i, 20_000));
    const batch = nextBatch(header, big);
    expect(batch.records.map((r) => r.recordId)).toEqual(['proto/p1/t0', 'proto/p1/t1']);
    expect(JSON.stringify(batch).length).toBeLessThanOrEqual(MAX_BATCH_BYTES);
    expect(nextBatch(header, [entry(0, 70_000)]).records).toHaveLength(1);
  });

  it('retries through receiver outages and empties the outbox only as batches are acknowledged', async () => {
    const store = await storeWith('retry', 120);
    const { transport, delivered } = flaky(3, 503);
    const sender = new UploadSender(store, () => session, transport, noWait);
    expect(await sender.drain(5_000)).toBe(true);
    expect(delivered.flatMap((b) => b.records.map((r) => r.recordId))).toEqual(Array.from({ length: 120 }, (_, i) => `proto/p1/t${i}`));
    expect(await store.outbox('proto/p1')).toEqual([]);
    expect(sender.current()).toMatchObject({ pending: 0, acknowledged: 120, lastError: null, state: 'idle' });
  });

  it('stops on a refusal a retry cannot change, keeping the entries for the next page', async () => {
    const store = await storeWith('refused', 3);
    const { transport, calls } = flaky(1, 404);
    const sender = new UploadSender(store, () => session, transport, noWait);
    expect(await sender.drain(2_000)).toBe(false);
    expect(calls()).toBe(1);
    expect(sender.current()).toMatchObject({ state: 'stopped', lastError: 'down (1)', pending: 3 });
    // A reload: a new sender over the same store delivers them.
    const again = flaky(0, null);
    expect(await new UploadSender(store, () => session, again.transport, noWait).drain(2_000)).toBe(true);
    expect(again.delivered[0].records).toHaveLength(3);
  });

  it('flush sends everything pending with final set, and what is acknowledged leaves the outbox', async () => {
    const store = await storeWith('flush', 70);
    const { transport, delivered, finals } = flaky(0, null);
    await new UploadSender(store, () => session, transport, noWait).flush();
    await expect.poll(async () => (await store.outbox('proto/p1')).length).toBe(0);
    expect(finals.every((f) => f)).toBe(true);
    expect(delivered.map((b) => b.records.length)).toEqual([50, 20]);
  });

  it('a kick while waiting out a back-off tries again at once', async () => {
    const store = await storeWith('wake', 1);
    const { transport, delivered } = flaky(1, null);
    const slowSleep = (_ms: number, wake: Promise<void>) => Promise.race([new Promise<void>((r) => setTimeout(r, 60_000)), wake]);
    const sender = new UploadSender(store, () => session, transport, slowSleep);
    sender.kick();
    await expect.poll(() => sender.current().lastError).toBe('down (1)');
    sender.kick();
    await expect.poll(() => delivered.length).toBe(1);
  });
});

describe('HTTP transport against a real server', () => {
  let server: Server;
  let url: string;
  const seen: { headers: IncomingMessage['headers']; body: UploadBatch }[] = [];
  let answer: (batch: UploadBatch) => [number, unknown] = (batch) => [200, { stored: batch.records.map((r) => r.recordId), duplicates: [] }];

  beforeAll(async () => {
    server = createServer((req, res) => {
      let text = '';
      req.on('data', (chunk) => (text += chunk));
      req.on('end', () => {
        const body = JSON.parse(text) as UploadBatch;
        seen.push({ headers: req.headers, body });
        const [status, json] = answer(body);
        res.writeHead(status, { 'content-type': 'application/json' }).end(JSON.stringify(json));
      });
    });
    await new Promise<void>((resolve) => server.listen(0, '127.0.0.1', resolve));
    url = `http://127.0.0.1:${(server.address() as AddressInfo).port}/api/records`;
  });
  afterAll(() => new Promise<void>((resolve) => server.close(() => resolve())));

  const batch = (): UploadBatch => nextBatch(sessionHeader(session), [entry(0), entry(1)]);

  it('posts the batch as JSON with the write key as bearer token', async () => {
    await httpTransport(url, session.writeKey).send(batch(), { final: false });
    expect(seen.at(-1)!.headers.authorization).toBe(`Bearer ${session.writeKey}`);
    expect(seen.at(-1)!.headers['content-type']).toBe('application/json');
    expect(seen.at(-1)!.body).toEqual(batch());
  });

  it('an error names the status and the receiver\'s reason; an answer that skips records is not an acknowledgement', async () => {
    answer = () => [403, { error: 'wrong write key for this session' }];
    await expect(httpTransport(url, 'x').send(batch(), { final: false })).rejects.toMatchObject({ status: 403, message: expect.stringContaining('wrong write key') });
    answer = (b) => [200, { stored: [b.records[0].recordId], duplicates: [] }];
    await expect(httpTransport(url, 'x').send(batch(), { final: false })).rejects.toThrow('does not acknowledge 1 of 2');
    answer = (b) => [200, { stored: [], duplicates: b.records.map((r) => r.recordId) }];
    await expect(httpTransport(url, 'x').send(batch(), { final: true })).resolves.toBeUndefined();
  });

  it('a receiver that is not there is a network failure (status null), which the sender retries', async () => {
    const gone = httpTransport('http://127.0.0.1:9/api/records', 'x');
    await expect(gone.send(batch(), { final: false })).rejects.toMatchObject({ status: null });
  });
});

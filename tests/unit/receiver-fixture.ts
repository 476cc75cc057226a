/**
 * A study build folder holding given protocols, served by the real self-hosted receiver
 * (Fastify + a SQLite file, 127.0.0.1) with a clock the test moves: for the tests of
 * assignment (conditions and parts), which need the receiver to read the protocols' groups.
 */
import { mkdirSync, mkdtempSync, rmSync, writeFileSync } from 'node:fs';
import { tmpdir } from 'node:os';
import path from 'node:path';
import type { FastifyInstance } from 'fastify';
import { createStudyServer } from '../../web/server/study-server.ts';
import { protocolHash } from '../../web/src/study/protocol.ts';

export const FIXTURE_PREFIX = '/studies/c/';

export interface ReceiverFixture {
  origin: string;
  /** The protocols' hashes, by id. */
  hashes: Map<string, string>;
  /** Moves the receiver's clock. */
  advance(ms: number): void;
  sessions(): Promise<{ participant: string; condition: string | null; finished: boolean; protocolId: string }[]>;
  close(): Promise<void>;
}

export async function startReceiverFixture(protocols: { id: string }[]): Promise<ReceiverFixture> {
  const work = mkdtempSync(path.join(tmpdir(), 'receiver-fixture-'));
  const dir = path.join(work, 'site');
  mkdirSync(path.join(dir, 'protocols'), { recursive: true });
  const hashes = new Map<string, string>();
  for (const raw of protocols) {
    hashes.set(raw.id, await protocolHash(raw));
    writeFileSync(path.join(dir, 'protocols', `${raw.id}.json`), JSON.stringify(raw));
  }
  writeFileSync(path.join(dir, 'site.json'), JSON.stringify({
    kind: 'mocap-perception-lab-site', version: 1, mode: 'test', receiver: 'protocol',
    protocols: protocols.map((p) => ({ id: p.id, file: `protocols/${p.id}.json`, hash: hashes.get(p.id) })), bytes: { total: 0, beforeFirstTrial: {} },
  }));
  writeFileSync(path.join(dir, 'index.html'), '<!doctype html><title>study</title>');
  let clock = Date.parse('2026-03-01T09:00:00Z');
  const app: FastifyInstance = await createStudyServer({
    dir, dbFile: path.join(work, 'results.sqlite'), prefix: FIXTURE_PREFIX, adminToken: 'admin', now: () => clock, limits: { batchesPerMinute: 100_000 },
  });
  await app.listen({ host: '127.0.0.1', port: 0 });
  const origin = `http://127.0.0.1:${(app.server.address() as { port: number }).port}`;
  return {
    origin,
    hashes,
    advance: (ms) => {
      clock += ms;
    },
    sessions: async () => (await fetch(`${origin}${FIXTURE_PREFIX}api/sessions`, { headers: { authorization: 'Bearer admin' } })).json(),
    close: async () => {
      await app.close();
      rmSync(work, { recursive: true, force: true });
    },
  };
}

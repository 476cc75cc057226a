/**
 * The IndexedDB cache of browser-trained primitive databases (fake-indexeddb): a second
 * request for the same training clips loads the cached bytes instead of training, different
 * clips train their own, and an entry that no longer loads is replaced by a fresh training.
 * The client stands in for the worker with the same WASM calls on a real clip.
 */
import 'fake-indexeddb/auto';
import { readFileSync } from 'node:fs';
import path from 'node:path';
import { beforeAll, describe, expect, it } from 'vitest';
import { Clip, PrimitiveDatabaseBuilder, initSync, loadPrimitiveDatabase } from '../../wasm/pkg/mocap_codec.js';
import type { CodecClient } from '../../web/src/codec/codec-client.ts';
import type { ClipSource, PrimitiveDatabaseInfo } from '../../web/src/codec/codec-protocol.ts';
import { trainedDatabase } from '../../web/src/codec/primitive-database.ts';
import { cachedDatabase, storeDatabase, trainingKey } from '../../web/src/codec/primitive-database-cache.ts';
import { hasMocapData, mocapFile, repoRoot } from '../data-dir.ts';

beforeAll(() => {
  initSync({ module: readFileSync(path.join(repoRoot, 'wasm', 'pkg', 'mocap_codec_bg.wasm')) });
});

function amcSource(amc: string): ClipSource {
  const name = path.basename(amc, '.amc');
  const asf = path.join(path.dirname(amc), `${name.split('_')[0]}.asf`);
  return { format: 'asf-amc', name, asfText: readFileSync(mocapFile(asf), 'utf8'), amcText: readFileSync(mocapFile(amc), 'utf8'), fps: 120 };
}

/** A client doing what the worker does for the two database requests, counting them. */
function workerLikeClient(): { client: CodecClient; calls: string[] } {
  const calls: string[] = [];
  const call = async (request: { kind: string; bytes?: Uint8Array; training?: ClipSource[] }) => {
    calls.push(request.kind);
    if (request.kind === 'loadPrimitiveDatabase') return JSON.parse(loadPrimitiveDatabase(request.bytes!)) as PrimitiveDatabaseInfo;
    if (request.kind !== 'buildPrimitiveDatabase') throw new Error(`unexpected ${request.kind}`);
    const builder = new PrimitiveDatabaseBuilder();
    try {
      for (const source of request.training!) {
        if (source.format !== 'asf-amc') throw new Error('test sources are ASF/AMC');
        const clip = Clip.fromAsfAmc(source.name, source.asfText, source.amcText, source.fps);
        builder.addTrainingClip(clip);
        clip.free();
      }
      const bytes = builder.build();
      return { info: JSON.parse(loadPrimitiveDatabase(bytes)) as PrimitiveDatabaseInfo, bytes };
    } finally {
      builder.free();
    }
  };
  return { client: { call } as unknown as CodecClient, calls };
}

describe.skipIf(!hasMocapData)('primitive database cache', () => {
  it('trains once per set of training clips and loads the cached bytes afterwards', { timeout: 60_000 }, async () => {
    const walk = [amcSource('asf-amc/02/02_01.amc')];
    const { client, calls } = workerLikeClient();
    const first = await trainedDatabase(client, walk);
    expect(first.cached).toBe(false);
    expect(first.info.training).toEqual(['02_01']);
    const again = await trainedDatabase(client, walk);
    expect(again.cached).toBe(true);
    expect(Buffer.from(again.bytes).equals(Buffer.from(first.bytes))).toBe(true);
    expect(again.info).toEqual(first.info);
    expect(calls).toEqual(['buildPrimitiveDatabase', 'loadPrimitiveDatabase']);

    // Other training clips are another entry.
    const other = [amcSource('asf-amc/09/09_06.amc')];
    expect(await trainingKey(other)).not.toBe(await trainingKey(walk));
    expect((await trainedDatabase(client, other)).cached).toBe(false);
  });

  it('replaces an entry that no longer loads by training again', { timeout: 60_000 }, async () => {
    const jump = [amcSource('asf-amc/03/03_01.amc')];
    const key = await trainingKey(jump);
    await storeDatabase(key, new Uint8Array([1, 2, 3, 4]));
    const { client, calls } = workerLikeClient();
    const result = await trainedDatabase(client, jump);
    expect(result.cached).toBe(false);
    expect(calls).toEqual(['loadPrimitiveDatabase', 'buildPrimitiveDatabase']);
    expect(Buffer.from((await cachedDatabase(key))!).equals(Buffer.from(result.bytes))).toBe(true);
  });
});

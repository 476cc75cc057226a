/**
 * The playground session's answer to a clip that cannot be read, on the real worker handlers
 * and WASM build: the status says whether a clip is still on screen, and the error names the
 * file and the parser's line. (The page test drops bad files on a clip already shown; the
 * no-clip case is timing-dependent there, so it is pinned here.)
 */
import { readFileSync } from 'node:fs';
import path from 'node:path';
import { beforeAll, describe, expect, it } from 'vitest';
import * as wasm from '../../wasm/pkg/mocap_codec.js';
import type { CodecClient } from '../../web/src/codec/codec-client.ts';
import type { ClipSource, CodecRequestBody } from '../../web/src/codec/codec-protocol.ts';
import type { CodecModule } from '../../web/src/codec/wasm-codec.ts';
import { ClipSessions } from '../../web/src/codec/worker/clip-session.ts';
import { handle, type WorkerState } from '../../web/src/codec/worker/handlers.ts';
import { LoadedDatabase } from '../../web/src/codec/worker/loaded-database.ts';
import type { LibraryClip } from '../../web/src/library/clip-library.ts';
import { KnobSession, type SessionEvents } from '../../web/src/playground/knob-session.ts';
import { repoRoot } from '../data-dir.ts';

beforeAll(() => {
  wasm.initSync({ module: readFileSync(path.join(repoRoot, 'wasm', 'pkg', 'mocap_codec_bg.wasm')) });
});

/** The worker's own handlers answering in-process, as the page's client would hear them. */
function inProcessClient(): CodecClient {
  const worker: WorkerState = { module: wasm as unknown as CodecModule, clips: new ClipSessions(), database: new LoadedDatabase() };
  const client = { call: async (body: CodecRequestBody) => handle(body as never, worker) };
  return client as unknown as CodecClient;
}

function sessionHearing(statuses: string[]): KnobSession {
  const events: SessionEvents = {
    track: (_label, work) => work,
    status: (text) => statuses.push(text),
    clip: () => undefined,
    picture: async () => 0,
    playhead: () => 0,
    figures: () => undefined,
    figuresStale: () => undefined,
    latency: () => undefined,
    result: () => undefined,
    hasDatabase: () => false,
    error: (error) => {
      throw error;
    },
  };
  return new KnobSession(inProcessClient(), events);
}

function bvhClip(name: string, bvhText: string): LibraryClip {
  const source: ClipSource = { format: 'bvh', name, bvhText, unitCm: 1 };
  return { key: `drop:${name}`, label: `${name} (dropped)`, fps: null, load: async () => source };
}

const BROKEN = bvhClip('broken', 'HIERARCHY\nROOT Hips\n{\n  OFFSET 0 0\n');
const FIXTURE = readFileSync(path.join(repoRoot, 'wasm', 'tests', 'fixtures', 'units', 'standing-1.7m-in-metres.bvh'), 'utf8');

describe('a clip that cannot be read', () => {
  it('with no clip on screen: says so, and the error names the file and line', async () => {
    const statuses: string[] = [];
    const session = sessionHearing(statuses);
    await expect(session.open(BROKEN)).rejects.toThrow(/^Could not open broken \(dropped\): broken:4:/);
    expect(statuses.at(-1)).toBe('Could not open broken (dropped). No clip open.');
    expect(session.clip).toBeUndefined();
  });

  it('with a clip on screen: that clip stays, and the status names it', async () => {
    const statuses: string[] = [];
    const session = sessionHearing(statuses);
    await session.open(bvhClip('standing', FIXTURE));
    expect(session.clip?.name).toBe('standing');
    await expect(session.open(BROKEN)).rejects.toThrow(/^Could not open broken \(dropped\): broken:4:/);
    expect(statuses.at(-1)).toBe('Could not open broken (dropped); still showing standing.');
    expect(session.clip?.key).toBe('drop:standing');
  });
});

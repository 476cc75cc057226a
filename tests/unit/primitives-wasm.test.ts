/**
 * The `primitives` codec in WASM against the native CLI: the CLI trains a database and encodes
 * a clip with it; the WASM module loads the same database once (`loadPrimitiveDatabase`) and
 * decodes that stream to the very same f32 samples the CLI decodes (bit for bit), encodes the
 * same bytes the CLI writes, and blends clips for the playground.
 */
import { execFileSync } from 'node:child_process';
import { existsSync, mkdtempSync, readFileSync, rmSync } from 'node:fs';
import { tmpdir } from 'node:os';
import path from 'node:path';
import { afterAll, beforeAll, describe, expect, it } from 'vitest';
import { Clip, StreamDecoder, blendClips, encodeClip, initSync, loadPrimitiveDatabase } from '../../wasm/pkg/mocap_codec.js';
import { hasMocapData, mocapFile, repoRoot } from '../data-dir.ts';

const CLI = path.join(repoRoot, 'wasm', 'target', 'release', 'mocap-codec');
const WALK = 'asf-amc/02/02_01.amc';
const METADATA = path.join(repoRoot, 'public', 'cmu-clip-metadata.json');

beforeAll(() => {
  initSync({ module: readFileSync(path.join(repoRoot, 'wasm', 'pkg', 'mocap_codec_bg.wasm')) });
});

/** Samples of an AMC text in channel order (joints as written, each joint's values in order). */
function amcSamples(text: string): Float32Array {
  const values: number[] = [];
  for (const line of text.split('\n')) {
    const tokens = line.trim().split(/\s+/);
    if (tokens.length < 2 || line.startsWith('#') || line.startsWith(':')) continue;
    for (const token of tokens.slice(1)) values.push(Math.fround(Number(token)));
  }
  return Float32Array.from(values);
}

function wasmDecodeSamples(stream: Uint8Array): Float32Array {
  const decoder = new StreamDecoder(stream);
  try {
    const parts: Float32Array[] = [];
    for (let i = 0; i < decoder.segmentCount; i++) {
      const start = decoder.segmentOffset(i);
      const length = decoder.segmentLength(i);
      if (start === undefined || length === undefined) throw new Error(`segment ${i} is not in the index`);
      parts.push(new Float32Array(decoder.decodeSegment(i, stream.subarray(start, start + length))));
    }
    const out = new Float32Array(parts.reduce((n, p) => n + p.length, 0));
    let at = 0;
    for (const part of parts) {
      out.set(part, at);
      at += part.length;
    }
    return out;
  } finally {
    decoder.free();
  }
}

describe.skipIf(!hasMocapData)('primitives codec: WASM and native agree', () => {
  let scratch: string;
  let database: Uint8Array;
  beforeAll(() => {
    expect(existsSync(CLI), `${CLI} (built by \`cargo build --release\`)`).toBe(true);
    scratch = mkdtempSync(path.join(tmpdir(), 'primitives-wasm-'));
    const db = path.join(scratch, 'train.db');
    execFileSync(CLI, ['db', 'build', '--train', mocapFile('asf-amc/02/02_02.amc'), mocapFile('asf-amc/61/61_04.amc'), '--clip-metadata', METADATA, '-o', db], { stdio: 'pipe' });
    database = new Uint8Array(readFileSync(db));
  });
  afterAll(() => rmSync(scratch, { recursive: true, force: true }));

  it('refuses a corrupt database and loads a good one', () => {
    const damaged = database.slice();
    damaged[damaged.length >> 1] ^= 0x40;
    expect(() => loadPrimitiveDatabase(damaged)).toThrow(/checksum/);
    const info = JSON.parse(loadPrimitiveDatabase(database)) as { joints: number; bytes: number };
    expect(info.joints).toBe(29);
    expect(info.bytes).toBe(database.length);
  });

  it('decodes a CLI-encoded stream to the CLI-decoded samples bit for bit, and encodes the same bytes', () => {
    loadPrimitiveDatabase(database);
    const db = path.join(scratch, 'train.db');
    const streamPath = path.join(scratch, 'walk.mcs');
    const decodedPath = path.join(scratch, 'walk.amc');
    execFileSync(CLI, ['encode', mocapFile(WALK), '--codec', 'primitives', '--db', db, '--set', 'et=0.01', '-o', streamPath]);
    execFileSync(CLI, ['decode', streamPath, '--db', db, '-o', decodedPath]);
    const stream = new Uint8Array(readFileSync(streamPath));
    const web = wasmDecodeSamples(stream);
    const native = amcSamples(readFileSync(decodedPath, 'utf8'));
    expect(web.length).toBe(343 * 62);
    expect(native.length).toBe(web.length);
    let differing = 0;
    const webBits = new Uint32Array(web.buffer, web.byteOffset, web.length);
    const nativeBits = new Uint32Array(native.buffer, native.byteOffset, native.length);
    for (let i = 0; i < webBits.length; i++) if (webBits[i] !== nativeBits[i] && !(web[i] === 0 && native[i] === 0)) differing++;
    expect(differing).toBe(0);

    const clip = Clip.fromAsfAmc('02_01', readFileSync(mocapFile('asf-amc/02/02.asf'), 'utf8'), readFileSync(mocapFile(WALK), 'utf8'), 120);
    try {
      const encoded = encodeClip(clip, 'primitives', JSON.stringify({ et: 0.01 }));
      expect(Buffer.from(encoded).equals(Buffer.from(stream))).toBe(true);
    } finally {
      clip.free();
    }
  });

  it('blends a clip into another through its most similar frames', () => {
    const asf = readFileSync(mocapFile('asf-amc/02/02.asf'), 'utf8');
    const a = Clip.fromAsfAmc('02_01', asf, readFileSync(mocapFile(WALK), 'utf8'), 120);
    const b = Clip.fromAsfAmc('02_02', asf, readFileSync(mocapFile('asf-amc/02/02_02.amc'), 'utf8'), 120);
    try {
      const blended = blendClips(a, b, 16, false);
      const joined = blended.clip();
      blended.free();
      try {
        expect(joined.frameCount).toBeGreaterThan(b.frameCount);
        expect(joined.frameCount).toBeLessThan(a.frameCount + b.frameCount);
        expect(joined.positionsCm().every(Number.isFinite)).toBe(true);
      } finally {
        joined.free();
      }
    } finally {
      a.free();
      b.free();
    }
  });
});

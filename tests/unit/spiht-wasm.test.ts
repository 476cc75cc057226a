/**
 * The `spiht` codec in the WASM build against the native CLI on a real clip: identical encode,
 * identical embedded truncation, identical decode, and the streaming decoder and crowd
 * budgets the playground uses.
 */
import { execFileSync } from 'node:child_process';
import { existsSync, mkdtempSync, readFileSync, rmSync } from 'node:fs';
import { tmpdir } from 'node:os';
import path from 'node:path';
import { afterAll, beforeAll, describe, expect, it } from 'vitest';
import { Clip, StreamDecoder, crowdBudgets, decodeStream, encodeClip, initSync, truncateStream } from '../../wasm/pkg/mocap_codec.js';
import { hasMocapData, mocapFile, repoRoot } from '../data-dir.ts';

const WALK = 'asf-amc/02/02_01.amc';
const CLI = path.join(repoRoot, 'wasm', 'target', 'release', 'mocap-codec');

/** Every number of every frame of an AMC file, in file order (= the motion's channel order). */
function readAmcSamples(text: string): number[] {
  const values: number[] = [];
  for (const line of text.split('\n')) {
    const fields = line.trim().split(/\s+/);
    if (fields.length < 2 || line.startsWith('#') || line.startsWith(':')) continue;
    values.push(...fields.slice(1).map((v) => Math.fround(Number(v))));
  }
  return values;
}

beforeAll(() => {
  initSync({ module: readFileSync(path.join(repoRoot, 'wasm', 'pkg', 'mocap_codec_bg.wasm')) });
});

describe('crowd budgets', () => {
  it('shares the total by inverse distance (eqs. 6.4–6.5)', () => {
    const budgets = JSON.parse(crowdBudgets('[2, 4, 8]', 70)) as number[];
    expect(budgets).toHaveLength(3);
    [40, 20, 10].forEach((want, k) => expect(budgets[k]).toBeCloseTo(want, 9));
    expect(() => crowdBudgets('[0]', 10)).toThrow(/distance/);
    expect(() => crowdBudgets('not json', 10)).toThrow(/distances/);
  });
});

describe.skipIf(!hasMocapData)('spiht on 02_01 (walk): WASM against the native CLI', () => {
  let clip: Clip;
  let scratch: string;
  beforeAll(() => {
    clip = Clip.fromAsfAmc('02_01', readFileSync(mocapFile('asf-amc/02/02.asf'), 'utf8'), readFileSync(mocapFile(WALK), 'utf8'), 120);
    scratch = mkdtempSync(path.join(tmpdir(), 'spiht-wasm-test-'));
  });
  afterAll(() => {
    clip?.free();
    rmSync(scratch, { recursive: true, force: true });
  });

  function cli(...args: string[]): void {
    expect(existsSync(CLI), `${CLI} (built by \`cargo build --release\`)`).toBe(true);
    execFileSync(CLI, args);
  }

  it('encodes, truncates and decodes bit-identically', () => {
    const encoded = path.join(scratch, 'walk.mcs');
    const cut = path.join(scratch, 'walk-3kbps.mcs');
    const decoded = path.join(scratch, 'walk-3kbps.amc');
    cli('encode', mocapFile(WALK), '--codec', 'spiht', '--set', 'cr=40', '-o', encoded);
    cli('truncate', encoded, '--kbps', '3', '-o', cut);
    cli('decode', cut, '-o', decoded);

    const web = encodeClip(clip, 'spiht', JSON.stringify({ cr: 40 }));
    expect(Buffer.from(web).equals(readFileSync(encoded))).toBe(true);
    const webCut = truncateStream(web, 3);
    expect(webCut.length).toBeLessThan(web.length);
    expect(Buffer.from(webCut).equals(readFileSync(cut))).toBe(true);
    // Samples, not BVH text: the BVH writer's Euler conversion goes through libm, whose last
    // bits differ between platforms; the AMC writer prints the decoded f32 samples as they are.
    const native = readAmcSamples(readFileSync(decoded, 'utf8'));
    const decoder = new StreamDecoder(webCut);
    try {
      const samples: number[] = [];
      for (let i = 0; i < decoder.segmentCount; i++) {
        const offset = decoder.segmentOffset(i)!;
        samples.push(...decoder.decodeSegment(i, webCut.subarray(offset, offset + decoder.segmentLength(i)!)));
      }
      expect(samples.length).toBe(clip.frameCount * clip.channelCount);
      expect(native).toEqual(samples);
    } finally {
      decoder.free();
    }
  });

  it('streams segment by segment to the same positions as a whole decode', () => {
    const bytes = encodeClip(clip, 'spiht', JSON.stringify({ cr: 60 }));
    const whole = decodeStream(bytes);
    const decoder = new StreamDecoder(bytes);
    try {
      expect(decoder.segmentCount).toBeGreaterThan(1);
      expect(decoder.frameCount).toBe(clip.frameCount);
      const expected = whole.positionsCm();
      let at = 0;
      for (let i = 0; i < decoder.segmentCount; i++) {
        const offset = decoder.segmentOffset(i)!;
        const payload = bytes.subarray(offset, offset + decoder.segmentLength(i)!);
        const positions = decoder.decodeSegmentPositionsCm(i, payload);
        expect(positions.length).toBe(decoder.segmentFrameCount(i)! * whole.jointCount * 3);
        expect(Array.from(positions)).toEqual(Array.from(expected.subarray(at, at + positions.length)));
        at += positions.length;
      }
      expect(at).toBe(expected.length);
      expect(() => decoder.decodeSegment(0, new Uint8Array([1, 2, 3]))).toThrow(/segment 0/);
    } finally {
      decoder.free();
      whole.free();
    }
  });

  it('throws typed errors for a cut stream and a stream of another codec', () => {
    const bytes = encodeClip(clip, 'spiht', '{}');
    expect(() => truncateStream(bytes.subarray(0, 100), 3)).toThrow(/truncated|corrupt/);
    const wavelet = encodeClip(clip, 'wavelet', '{}');
    expect(() => truncateStream(wavelet, 3)).toThrow(/only `spiht`/);
  });
});

/**
 * The WASM build against real clips: it parses, encodes and decodes, its figures behave, and it
 * writes byte-for-byte the stream the native CLI writes for the same clip and settings.
 */
import { execFileSync } from 'node:child_process';
import { existsSync, mkdtempSync, readFileSync, rmSync } from 'node:fs';
import { tmpdir } from 'node:os';
import path from 'node:path';
import { afterAll, beforeAll, describe, expect, it } from 'vitest';
import { Clip, codecList, decodeStream, encodeClip, evaluateCodec, initSync, measureDecoded } from '../../wasm/pkg/mocap_codec.js';
import type { CodecDescription, EvaluationReport } from '../../web/src/codec/wasm-codec.ts';
import { hasMocapData, mocapFile, repoRoot } from '../data-dir.ts';

const WALK = 'asf-amc/02/02_01.amc';
const WALK_FRAMES = 343;
const CLI = path.join(repoRoot, 'wasm', 'target', 'release', 'mocap-codec');

beforeAll(() => {
  // Node's fetch cannot read file: URLs, so the module is instantiated from bytes.
  initSync({ module: readFileSync(path.join(repoRoot, 'wasm', 'pkg', 'mocap_codec_bg.wasm')) });
});

function loadWalk(): Clip {
  return Clip.fromAsfAmc('02_01', readFileSync(mocapFile('asf-amc/02/02.asf'), 'utf8'), readFileSync(mocapFile(WALK), 'utf8'), 120);
}

function evaluate(clip: Clip, alpha: number): EvaluationReport {
  const evaluation = evaluateCodec(clip, 'wavelet', JSON.stringify({ alpha }));
  try {
    return JSON.parse(evaluation.report()) as EvaluationReport;
  } finally {
    evaluation.free();
  }
}

describe('codec list', () => {
  it('declares the wavelet codec with alpha as its knob', () => {
    const codecs = JSON.parse(codecList()) as CodecDescription[];
    const wavelet = codecs.find((c) => c.name === 'wavelet');
    expect(wavelet?.knob).toBe('alpha');
    expect(wavelet?.params.find((p) => p.name === 'alpha')?.kind).toBe('number');
  });

  it('tells each codec\'s capabilities and knob scale, as `mocap-codec codecs --json` does', () => {
    const codecs = JSON.parse(codecList()) as CodecDescription[];
    const capabilities = Object.fromEntries(codecs.map((c) => [c.name, c.capabilities]));
    expect(capabilities.spiht).toEqual({ embedded: true, needsDatabase: false, sequential: false, errorBound: false });
    expect(capabilities.primitives).toEqual({ embedded: false, needsDatabase: true, sequential: true, errorBound: false });
    expect(capabilities.bounded).toEqual({ embedded: false, needsDatabase: false, sequential: false, errorBound: true });
    expect(codecs.find((c) => c.name === 'wavelet')?.knobScale).toBe('log');
    expect(existsSync(CLI), `${CLI} (built by \`cargo build --release\`)`).toBe(true);
    expect(JSON.parse(execFileSync(CLI, ['codecs', '--json'], { encoding: 'utf8' }))).toEqual(codecs);
  });
});

describe.skipIf(!hasMocapData)('wavelet codec on 02_01 (walk)', () => {
  let clip: Clip;
  beforeAll(() => {
    clip = loadWalk();
  });
  afterAll(() => clip?.free());

  it('parses the clip with its skeleton', () => {
    expect(clip.frameCount).toBe(WALK_FRAMES);
    expect(clip.frameRate).toBe(120);
    expect(clip.channelCount).toBe(62);
    expect(clip.jointNames()).toHaveLength(clip.jointCount);
    const parents = clip.jointParents();
    expect(parents.filter((p) => p === -1)).toHaveLength(1);
    expect(clip.positionsCm()).toHaveLength(WALK_FRAMES * clip.jointCount * 3);
  });

  it('round-trips through the bitstream', () => {
    const bytes = encodeClip(clip, 'wavelet', JSON.stringify({ alpha: 0.1 }));
    const decoded = decodeStream(bytes);
    try {
      expect(decoded.frameCount).toBe(clip.frameCount);
      expect(decoded.jointCount).toBe(clip.jointCount);
      const original = clip.positionsCm();
      const restored = decoded.positionsCm();
      expect(restored).toHaveLength(original.length);
      let maxError = 0;
      for (let i = 0; i < original.length; i += 3) {
        maxError = Math.max(maxError, Math.hypot(original[i] - restored[i], original[i + 1] - restored[i + 1], original[i + 2] - restored[i + 2]));
      }
      expect(Number.isFinite(maxError)).toBe(true);
      expect(maxError).toBeLessThan(50);
    } finally {
      decoded.free();
    }
  });

  it('compresses, and keeping more coefficients (larger alpha) costs size and lowers error', () => {
    const coarse = evaluate(clip, 0.01);
    const fine = evaluate(clip, 0.5);
    for (const report of [fine, coarse]) {
      expect(report.frames).toBe(WALK_FRAMES);
      expect(report.cr).toBeGreaterThan(1);
      expect(Number.isFinite(report.pos_err_mean_cm)).toBe(true);
      expect(report.pos_err_max_cm).toBeGreaterThanOrEqual(report.pos_err_mean_cm);
    }
    expect(coarse.cr).toBeGreaterThan(fine.cr);
    expect(coarse.pos_err_mean_cm).toBeGreaterThan(fine.pos_err_mean_cm);
  });

  it('summarises the clip as the native CLI\'s `info --json` does', () => {
    const cli = execFileSync(CLI, ['info', mocapFile(WALK), '--json'], { encoding: 'utf8' });
    expect(JSON.parse(clip.info())).toEqual(JSON.parse(cli));
  });

  it('measures a stream it did not encode itself as evaluateCodec reports it, timings apart', () => {
    const params = JSON.stringify({ alpha: 0.05 });
    const stream = encodeClip(clip, 'wavelet', params);
    const decoded = decodeStream(stream);
    try {
      const measured = JSON.parse(measureDecoded(clip, 'wavelet', params, stream, decoded, 3.43, 0)) as EvaluationReport;
      const evaluated = evaluate(clip, 0.05);
      expect(measured.encode_us_per_frame).toBeCloseTo((3.43 * 1000) / WALK_FRAMES, 9);
      const untimed = (r: EvaluationReport) => ({ ...r, encode_us_per_frame: 0, decode_us_per_frame: 0 });
      expect(untimed(measured)).toEqual(untimed(evaluated));
    } finally {
      decoded.free();
    }
  });

  it('writes the same bytes as the native CLI', () => {
    expect(existsSync(CLI), `${CLI} (built by \`cargo build --release\`)`).toBe(true);
    const scratch = mkdtempSync(path.join(tmpdir(), 'wasm-codec-test-'));
    try {
      const out = path.join(scratch, '02_01.mcs');
      execFileSync(CLI, ['encode', mocapFile(WALK), '--codec', 'wavelet', '--set', 'alpha=0.1', '-o', out]);
      const native = new Uint8Array(readFileSync(out));
      const web = encodeClip(clip, 'wavelet', JSON.stringify({ alpha: 0.1 }));
      expect(web.length).toBe(native.length);
      expect(Buffer.from(web).equals(Buffer.from(native))).toBe(true);
    } finally {
      rmSync(scratch, { recursive: true, force: true });
    }
  });
});

describe('bad input', () => {
  it('throws an Error that names the file and line for a malformed BVH', () => {
    const malformed = 'HIERARCHY\nROOT Hips\n{\n  OFFSET 0 0\n';
    // A plain Error from the crate, not a TypeError or a WebAssembly trap.
    expect(() => Clip.fromBvh('broken', malformed, 1)).toThrow(/^broken:\d+: .*OFFSET/);
  });

  it('takes a BVH frame rate that replaces a wrong Frame Time header, and refuses a bad one', () => {
    const tiny = 'HIERARCHY\nROOT Hips\n{\n  OFFSET 0 0 0\n  CHANNELS 3 Xposition Yposition Zposition\n  End Site\n  {\n    OFFSET 0 1 0\n  }\n}\nMOTION\nFrames: 2\nFrame Time: 0.1\n0 0 0\n1 0 0\n';
    for (const [fps, expected] of [[undefined, 10], [60, 60]] as const) {
      const clip = Clip.fromBvh('tiny', tiny, 1, fps);
      try {
        expect(clip.frameRate).toBeCloseTo(expected, 9);
      } finally {
        clip.free();
      }
    }
    expect(() => Clip.fromBvh('tiny', tiny, 1, 0)).toThrow(/frame rate must be positive/);
  });

  it('rejects an unknown codec and a corrupt stream', () => {
    expect(() => decodeStream(new Uint8Array([1, 2, 3, 4, 5]))).toThrow(/bitstream/);
    const clip = Clip.fromBvh('tiny', 'HIERARCHY\nROOT Hips\n{\n  OFFSET 0 0 0\n  CHANNELS 3 Xposition Yposition Zposition\n  End Site\n  {\n    OFFSET 0 1 0\n  }\n}\nMOTION\nFrames: 2\nFrame Time: 0.1\n0 0 0\n1 0 0\n', 1);
    try {
      expect(() => encodeClip(clip, 'no-such-codec', '{}')).toThrow(/no-such-codec/);
    } finally {
      clip.free();
    }
  });
});

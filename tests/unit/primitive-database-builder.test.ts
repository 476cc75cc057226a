/**
 * `PrimitiveDatabaseBuilder` (WASM) against `mocap-codec db build`: the same training clips
 * give the very same database bytes, which load and let the `primitives` codec encode; bad
 * use is a JS error, not a trap.
 */
import { execFileSync } from 'node:child_process';
import { existsSync, mkdtempSync, readFileSync, rmSync } from 'node:fs';
import { tmpdir } from 'node:os';
import path from 'node:path';
import { afterAll, beforeAll, describe, expect, it } from 'vitest';
import { Clip, PrimitiveDatabaseBuilder, encodeClip, initSync, loadPrimitiveDatabase } from '../../wasm/pkg/mocap_codec.js';
import { hasMocapData, mocapFile, repoRoot } from '../data-dir.ts';

const CLI = path.join(repoRoot, 'wasm', 'target', 'release', 'mocap-codec');
const METADATA = path.join(repoRoot, 'public', 'cmu-clip-metadata.json');
const TRAINING = ['asf-amc/02/02_02.amc', 'asf-amc/61/61_04.amc'];

beforeAll(() => {
  initSync({ module: readFileSync(path.join(repoRoot, 'wasm', 'pkg', 'mocap_codec_bg.wasm')) });
});

/** The clip the page would load: named after the file, 120 fps (the CMU AMC rate). */
function loadAmc(amc: string): Clip {
  const name = path.basename(amc, '.amc');
  const asf = path.join(path.dirname(amc), `${name.split('_')[0]}.asf`);
  return Clip.fromAsfAmc(name, readFileSync(mocapFile(asf), 'utf8'), readFileSync(mocapFile(amc), 'utf8'), 120);
}

describe('PrimitiveDatabaseBuilder: misuse', () => {
  it('refuses to build from no clips with an error naming the problem', () => {
    const builder = new PrimitiveDatabaseBuilder();
    try {
      expect(() => builder.build()).toThrow(/training clips.*at least one/);
    } finally {
      builder.free();
    }
  });
});

describe.skipIf(!hasMocapData)('PrimitiveDatabaseBuilder: same bytes as the CLI', () => {
  let scratch: string;
  beforeAll(() => {
    expect(existsSync(CLI), `${CLI} (built by \`cargo build --release\`)`).toBe(true);
    scratch = mkdtempSync(path.join(tmpdir(), 'primitive-db-builder-'));
  });
  afterAll(() => rmSync(scratch, { recursive: true, force: true }));

  it('builds the thesis training set (02_02 + 61_04) byte-identical to `mocap-codec db build`', { timeout: 120_000 }, () => {
    const db = path.join(scratch, 'train.db');
    execFileSync(CLI, ['db', 'build', '--train', ...TRAINING.map(mocapFile), '--clip-metadata', METADATA, '-o', db], { stdio: 'pipe' });
    const native = new Uint8Array(readFileSync(db));

    const builder = new PrimitiveDatabaseBuilder();
    try {
      for (const file of TRAINING) {
        const clip = loadAmc(file);
        try {
          builder.addTrainingClip(clip);
        } finally {
          clip.free();
        }
      }
      expect(builder.clipCount).toBe(2);
      const built = builder.build();
      expect(built.length).toBe(native.length);
      expect(Buffer.from(built).equals(Buffer.from(native))).toBe(true);

      const info = JSON.parse(loadPrimitiveDatabase(built)) as { training: string[]; primitives: number };
      expect(info.training).toEqual(['02_02', '61_04']);
      expect(info.primitives).toBeGreaterThan(0);
      const walk = loadAmc('asf-amc/02/02_01.amc');
      try {
        expect(encodeClip(walk, 'primitives', JSON.stringify({ et: 0.01 })).length).toBeGreaterThan(0);
      } finally {
        walk.free();
      }
    } finally {
      builder.free();
    }
  });

  it('depends on the training order, as the CLI does', { timeout: 120_000 }, () => {
    const builder = new PrimitiveDatabaseBuilder();
    try {
      for (const file of [...TRAINING].reverse()) {
        const clip = loadAmc(file);
        builder.addTrainingClip(clip);
        clip.free();
      }
      const info = JSON.parse(loadPrimitiveDatabase(builder.build())) as { training: string[] };
      expect(info.training).toEqual(['61_04', '02_02']);
    } finally {
      builder.free();
    }
  });
});

/**
 * Temporal blending (thesis ch. 4) through the WASM entry point the playground uses
 * (`blendClips` → `BlendedClip`) against the native CLI (`mocap-codec blend`): the same
 * transition (frames, eq. 4.3 distance) and the very same joined motion (the BVH each writes),
 * a seam without a pose jump, and a typed error for clips of different skeletons.
 */
import { spawnSync } from 'node:child_process';
import { existsSync, mkdtempSync, readFileSync, rmSync } from 'node:fs';
import { tmpdir } from 'node:os';
import path from 'node:path';
import { afterAll, beforeAll, describe, expect, it } from 'vitest';
import { Clip, blendClips, initSync, lastPanicMessage } from '../../wasm/pkg/mocap_codec.js';
import { hasMocapData, mocapFile, repoRoot } from '../data-dir.ts';

const CLI = path.join(repoRoot, 'wasm', 'target', 'release', 'mocap-codec');
/** The playground's default: a quarter of the `primitives` codec's 32-frame default segment. */
const FRAMES = 8;

interface Transition {
  from_frame: number;
  to_frame: number;
  distance: number;
  frames: number;
}

beforeAll(() => {
  initSync({ module: readFileSync(path.join(repoRoot, 'wasm', 'pkg', 'mocap_codec_bg.wasm')) });
});

function subject02(name: string): Clip {
  return Clip.fromAsfAmc(name, readFileSync(mocapFile('asf-amc/02/02.asf'), 'utf8'), readFileSync(mocapFile(`asf-amc/02/${name}.amc`), 'utf8'), 120);
}

/** Largest one-frame move of any joint (world positions, cm) over `frames`. */
function largestStep(positions: Float32Array, joints: number, first: number, end: number): number {
  let worst = 0;
  for (let f = Math.max(first, 1); f < end; f++) {
    for (let j = 0; j < joints; j++) {
      const at = (f * joints + j) * 3;
      const before = at - joints * 3;
      const step = Math.hypot(positions[at] - positions[before], positions[at + 1] - positions[before + 1], positions[at + 2] - positions[before + 2]);
      worst = Math.max(worst, step);
    }
  }
  return worst;
}

/** A BVH's text up to `MOTION` and every number after it. */
function splitBvh(text: string): { hierarchy: string; values: number[] } {
  const at = text.indexOf('MOTION');
  const motion = text.slice(at).split('\n').slice(3).join(' ');
  return { hierarchy: text.slice(0, at), values: motion.split(/\s+/).filter((t) => t !== '').map(Number) };
}

function largestDifference(a: number[], b: number[]): number {
  return a.reduce((worst, value, k) => Math.max(worst, Math.abs(value - b[k])), 0);
}

describe.skipIf(!hasMocapData || !existsSync(CLI))('blendClips against mocap-codec blend', () => {
  let scratch: string;
  beforeAll(() => {
    scratch = mkdtempSync(path.join(tmpdir(), 'blend-wasm-'));
  });
  afterAll(() => rmSync(scratch, { recursive: true, force: true }));

  /** The CLI's transition (from its summary line) and the BVH it writes. */
  function cliBlend(a: string, b: string, boneWeighted: boolean): { transition: Transition; frameCount: number; bvh: string } {
    const output = path.join(scratch, `${path.basename(a)}-${path.basename(b)}-${boneWeighted}.bvh`);
    const args = ['blend', mocapFile(a), mocapFile(b), '-o', output, '--frames', String(FRAMES), ...(boneWeighted ? ['--bone-weighted'] : [])];
    const run = spawnSync(CLI, args, { encoding: 'utf8' });
    if (run.status !== 0) throw new Error(`mocap-codec blend failed: ${run.stderr}`);
    const match = /A frames 0\.\.(\d+) → (\d+)-frame SLERP → B from frame (\d+) \((\d+) frames; distance ([\d.]+)\)/.exec(run.stderr);
    if (match === null) throw new Error(`unexpected CLI summary: ${run.stderr}`);
    const [from, frames, to, count, distance] = match.slice(1).map(Number);
    return { transition: { from_frame: from, to_frame: to, distance, frames }, frameCount: count, bvh: readFileSync(output, 'utf8') };
  }

  for (const [a, b, boneWeighted] of [
    ['02_01', '02_01', false],
    ['02_01', '02_02', false],
    ['02_01', '02_02', true],
  ] as const) {
    it(`${a} → ${b}${boneWeighted ? ' (bone-weighted)' : ''}: the CLI's transition and motion, no jump at the seam`, () => {
      const clipA = subject02(a);
      const clipB = a === b ? clipA : subject02(b);
      const blended = blendClips(clipA, clipB, FRAMES, boneWeighted);
      const joined = blended.clip();
      try {
        const transition = JSON.parse(blended.transition()) as Transition;
        const cli = cliBlend(`asf-amc/02/${a}.amc`, `asf-amc/02/${b}.amc`, boneWeighted);
        expect({ ...transition, distance: Number(transition.distance.toFixed(3)) }).toEqual(cli.transition);
        expect(transition.frames).toBe(FRAMES);
        // A up to the transition, then B from its frame on: i + (n_b − j) frames.
        expect(joined.frameCount).toBe(transition.from_frame + clipB.frameCount - transition.to_frame);
        expect(joined.frameCount).toBe(cli.frameCount);
        // The same motion up to float rounding (native and WASM trigonometry differ in the last bits).
        const [ours, theirs] = [joined.toBvh(), cli.bvh].map(splitBvh);
        expect(ours.hierarchy).toBe(theirs.hierarchy);
        expect(ours.values.length).toBe(theirs.values.length);
        expect(ours.values.length).toBeGreaterThanOrEqual(joined.frameCount * joined.channelCount);
        expect(largestDifference(ours.values, theirs.values)).toBeLessThan(1e-3);
        if (a === b) expect(transition.from_frame - transition.to_frame).toBeGreaterThanOrEqual(Math.floor(clipA.frameCount / 2));

        // Seam: no joint moves more in one frame than 1.5 × the largest move in either source.
        const joints = joined.jointCount;
        const source = Math.max(
          largestStep(clipA.positionsCm(), joints, 0, clipA.frameCount),
          largestStep(clipB.positionsCm(), joints, 0, clipB.frameCount),
        );
        const seam = largestStep(joined.positionsCm(), joints, transition.from_frame - 2, transition.from_frame + transition.frames + 2);
        expect(seam).toBeGreaterThan(0);
        expect(seam).toBeLessThanOrEqual(1.5 * source);
      } finally {
        joined.free();
        blended.free();
        clipA.free();
        if (clipB !== clipA) clipB.free();
      }
    });
  }
});

describe.skipIf(!hasMocapData)('blendClips refusals', () => {
  it('names the problem for clips of different skeletons and for a transition too long, without a panic', () => {
    const walk = subject02('02_01');
    const bvh = Clip.fromBvh('131_01', readFileSync(mocapFile('bvh/131_01.bvh'), 'utf8'), 5.6444, 120);
    try {
      expect(() => blendClips(walk, bvh, FRAMES, false)).toThrow(/blending `02_01` and `131_01`: their skeletons differ/);
      expect(() => blendClips(walk, walk, 200, false)).toThrow(/too short for a 200-frame transition/);
      // 2 × 2^31 + 2 wraps in 32-bit WASM: the length check compares halves, so it is refused.
      expect(() => blendClips(walk, walk, 2 ** 31 + 1, false)).toThrow(/too short for a 2147483649-frame transition/);
      expect(lastPanicMessage()).toBe('');
    } finally {
      walk.free();
      bvh.free();
    }
  });
});

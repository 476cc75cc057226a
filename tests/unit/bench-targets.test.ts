/**
 * The bench's issue-#15 lines: only error-bounded codecs get them, each figure is read from
 * the run's own tables, a line the run did not measure says so, and pooling keeps every
 * clip's worst ÷ mean.
 */
import { describe, expect, it } from 'vitest';
import { errorBoundTargets } from '../bench/error-bound-targets.mjs';
import { targetsSection } from '../bench/report-md.mjs';
import { pooledPoint } from '../bench/summary.mjs';

const clipReport = (mean: number, max: number) => ({
  raw_bytes: 1000, payload_bytes: 10, frames: 100, fps: 120, per_joint: [{}, {}],
  pos_err_mean_cm: mean, pos_err_max_cm: max, vtx_err_max_cm: max, vtx_err_p99_cm: max,
});

const report = {
  codecs: [
    { name: 'bounded', knob: 'bound_cm', capabilities: { errorBound: true } },
    { name: 'spiht', knob: 'cr', capabilities: { errorBound: false } },
  ],
  summary: {
    vs_acl: [
      { codec: 'bounded', subset: 'AMC', mean_cm: 0.25, cr: 120.04 },
      { codec: 'bounded', subset: 'AMC', mean_cm: 0.5, cr: 41.2 },
      { codec: 'bounded', subset: 'BVH', mean_cm: 0.25, cr: null },
      { codec: 'spiht', subset: 'AMC', mean_cm: 0.25, cr: 500 },
    ],
  },
  rd: [
    { codec: 'bounded', settings: { bound_cm: 1 }, pos_err_max_cm: 0.998, worst_over_mean_max: 3.7 },
    { codec: 'bounded', settings: { bound_cm: 2 }, pos_err_max_cm: 2.02, worst_over_mean_max: 5.4 },
    { codec: 'spiht', settings: { cr: 40 }, pos_err_max_cm: 9, worst_over_mean_max: 12 },
  ],
  speed: [
    { codec: 'bounded', runtime: 'native', simd: true, decode_us_per_frame: 2.5, encode_us_per_frame: 106 },
    { codec: 'bounded', runtime: 'wasm-chromium', simd: false, decode_us_per_frame: 1.58, encode_us_per_frame: 104 },
  ],
  scaling: { rows: [{ codec: 'bounded', frames: 10_000, encode_peak_heap_bytes: 5e6, decode_peak_heap_bytes: 2.5e6 }, { codec: 'bounded', frames: 100_000, encode_peak_heap_bytes: 51.4e6, decode_peak_heap_bytes: 25e6 }] },
};

describe('error-bound targets', () => {
  const rows = errorBoundTargets(report);
  const line = (start: string) => rows.find((r) => r.line.startsWith(start))!;

  it('lists only the codecs whose knob is an error bound', () => {
    expect(new Set(rows.map((r) => r.codec))).toEqual(new Set(['bounded']));
  });

  it('reads CR at each mean level per subset, and says where the run has no figure', () => {
    expect(line('CR at mean 0.25 cm, AMC')).toMatchObject({ target: '≥ 100:1', measured: '120.0:1', met: true });
    expect(line('CR at mean 0.5 cm, AMC')).toMatchObject({ target: '≥ 150:1', measured: '41.2:1', met: false });
    expect(line('CR at mean 0.25 cm, BVH')).toMatchObject({ measured: null, met: null });
    expect(line('CR at mean 0.5 cm, fps60')).toMatchObject({ measured: null, met: null });
  });

  it('holds the worst error against the bound and the clip mean over every swept setting', () => {
    expect(line('worst joint error ÷ bound_cm')).toMatchObject({ line: 'worst joint error ÷ bound_cm, every clip, 2 settings', measured: '1.010', met: false });
    expect(line('worst ÷ mean')).toMatchObject({ measured: '5.40', met: false });
  });

  it('takes speed and memory from the run, each runtime on its own line', () => {
    expect(line('decode, native')).toMatchObject({ measured: '2.50', met: false });
    expect(line('decode, WASM in headless Chromium')).toMatchObject({ measured: '1.58', met: true });
    expect(line('decode, WASM SIMD in headless Chromium')).toMatchObject({ measured: null, met: null });
    expect(line('encode, native')).toMatchObject({ measured: '106.0', met: true });
    expect(line('peak heap')).toMatchObject({ measured: '51.4 / 25.0 MB at 100000 frames', met: true });
  });

  it('prints a table row per line, and no section without an error-bounded codec', () => {
    const md = targetsSection(report).join('\n');
    expect(md).toContain('| bounded | CR at mean 0.5 cm, AMC | ≥ 150:1 | 41.2:1 | **no** |');
    expect(md).toContain('| bounded | decode, WASM SIMD in headless Chromium, µs/frame | ≤ 5 | – | – (not measured in this run) |');
    expect(targetsSection({ ...report, codecs: [report.codecs[1]] })).toEqual([]);
  });
});

describe('pooling', () => {
  it("keeps the largest of every clip's worst ÷ its own mean", () => {
    expect(pooledPoint([clipReport(0.3, 1), clipReport(0.1, 0.6)]).worst_over_mean_max).toBeCloseTo(6, 9);
  });
});

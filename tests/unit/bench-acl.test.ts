/**
 * The ACL anchor of the bench report (tests/bench/acl.mjs, tests/bench/acl-anchor.json): the
 * log–log reading at equal mean error, in and out of range, × ACL, the codec side off its own
 * Pareto front, the AMC / BVH / 60 fps subsets, and that the checked-in figures are ACL's.
 */
import { describe, expect, it } from 'vitest';
import {
  aclAt,
  aclCoverageNotes,
  aclCurve,
  aclRatioAt,
  codecAtMeanLevels,
  compareWithAcl,
  loadAclAnchor,
  logLogAt,
  poolAclClips,
  subsetPoints,
  subsetsOfClip,
} from '../bench/acl.mjs';
import { aclSection } from '../bench/report-md.mjs';

const anchor = loadAclAnchor();
const x = (p: { mean: number }) => p.mean;
const cr = { cr: (p: { cr: number }) => p.cr };

describe('log–log reading', () => {
  const pts = [
    { mean: 0.4, cr: 16 },
    { mean: 0.1, cr: 4 },
  ];

  it('interpolates log CR linearly in log mean error', () => {
    // 0.2 is halfway between 0.1 and 0.4 in log error, so halfway between 4 and 16 in log CR.
    const at = logLogAt(pts, 0.2, x, cr);
    expect(at.how).toBe('interpolated');
    expect(at.cr).toBeCloseTo(8, 12);
    expect(logLogAt(pts, 0.1, x, cr)).toEqual({ how: 'measured', cr: 4 });
  });

  it('is blank outside the measured range unless extrapolation is allowed, and then says so', () => {
    expect(logLogAt(pts, 0.05, x, cr)).toEqual({ how: 'out-of-range', cr: null });
    expect(logLogAt(pts, 0.8, x, cr)).toEqual({ how: 'out-of-range', cr: null });
    const below = logLogAt(pts, 0.05, x, cr, { extrapolate: 2 });
    expect(below.how).toBe('extrapolated');
    expect(below.cr).toBeCloseTo(2, 12);
    expect(logLogAt(pts, 0.8, x, cr, { extrapolate: 2 }).cr).toBeCloseTo(32, 12);
    expect(logLogAt(pts, 0.81, x, cr, { extrapolate: 2 })).toEqual({ how: 'out-of-range', cr: null });
    expect(logLogAt([pts[0]], 0.3, x, cr, { extrapolate: 2 }).cr).toBeNull();
  });

  it('leaves exact points (error 0) off the log axes', () => {
    expect(logLogAt([{ mean: 0, cr: 3 }, ...pts], 0.05, x, cr).cr).toBeNull();
  });
});

describe('ACL at equal mean error', () => {
  it('reads the totals rows', () => {
    expect(aclAt(0.148, 'all', anchor)).toEqual({ how: 'measured', cr: 7.75, worst_cm: 0.67 });
    const mid = Math.sqrt(0.148 * 0.224);
    const at = aclAt(mid, 'all', anchor);
    expect(at.how).toBe('interpolated');
    expect(at.cr).toBeCloseTo(Math.sqrt(7.75 * 9.82), 9);
    expect(at.worst_cm).toBeCloseTo(Math.sqrt(0.67 * 1.26), 9);
    expect(aclAt(0.158, 'AMC', anchor).cr).toBe(6.12);
    expect(aclAt(0.126, 'BVH', anchor).cr).toBe(11.4);
  });

  it('gives CR_codec / CR_ACL, blank or marked extrapolated beyond ACL’s 0.033–0.924 cm', () => {
    const mid = Math.sqrt(0.148 * 0.224);
    const r = aclRatioAt(2 * Math.sqrt(7.75 * 9.82), mid, 'all', anchor);
    expect(r.ratio).toBeCloseTo(2, 9);
    expect(r.how).toBe('interpolated');
    expect(aclRatioAt(20, 1, 'all', anchor)).toMatchObject({ ratio: null, acl_cr: null, how: 'out-of-range' });
    const ext = aclRatioAt(20, 1, 'all', anchor, { extrapolate: 1.25 });
    const t = Math.log(1 / 0.522) / Math.log(0.924 / 0.522);
    expect(ext.how).toBe('extrapolated');
    expect(ext.acl_cr).toBeCloseTo(Math.exp(Math.log(14.32) + t * Math.log(18.09 / 14.32)), 9);
    expect(aclRatioAt(20, 0.02, 'all', anchor, { extrapolate: 1.25 }).ratio).toBeNull();
  });

  it('derives the 60 fps curve from the per-clip rows (no 0.1 cm rows there)', () => {
    const c = aclCurve('fps60', anchor);
    expect(c.derived).toBe(true);
    expect(c.clips).toBe(4);
    expect(c.points.map((p) => p.threshold_cm)).toEqual([0.5, 1, 2, 4]);
    expect(c.points[0].cr).toBeCloseTo(6.9, 1);
    expect(c.points[0].mean_cm).toBeCloseTo((0.159 * 1871 + 0.158 * 1772 + 0.163 * 2575 + 0.144 * 1871) / (1871 + 1772 + 2575 + 1871), 12);
    expect(c.points[3].worst_cm).toBe(4.46);
    expect(aclAt(0.1, 'fps60', anchor).cr).toBeNull();
  });

  it('holds ACL-ANCHOR.md’s figures: the per-clip rows pool to its totals', () => {
    expect(anchor.acl.commit).toBe('0f855f01827a');
    expect(anchor.totals).toHaveLength(15);
    expect(anchor.per_clip).toHaveLength(84);
    const bvh = new Set(anchor.bvh_clips);
    const of = { all: () => true, AMC: (c: string) => !bvh.has(c), BVH: (c: string) => bvh.has(c) } as Record<string, (c: string) => boolean>;
    for (const t of anchor.totals.filter((r: { threshold_cm: number }) => r.threshold_cm >= 0.5)) {
      const pooled = poolAclClips(anchor.per_clip.filter((r: { clip: string; threshold_cm: number }) => r.threshold_cm === t.threshold_cm && of[t.subset](r.clip)));
      expect(pooled.clips).toBe(t.clips);
      expect(Math.abs(pooled.cr - t.cr)).toBeLessThan(0.02);
      expect(Math.abs(pooled.kbps - t.kbps)).toBeLessThan(0.15);
      expect(Math.abs(pooled.mean_cm - t.mean_cm)).toBeLessThan(0.0015);
      expect(pooled.worst_cm).toBe(t.worst_cm);
    }
  });
});

const sp = (kbps: number, cr: number, mean: number, worst: number) => ({ kbps, cr, pos_err_mean_fw_cm: mean, pos_err_mean_cm: 99, pos_err_max_cm: worst });

describe('codecs at mean-error levels', () => {
  // The third point is beaten by the second (cheaper and better), so it is not on the front.
  const curve = [sp(10, 20, 0.4, 2), sp(20, 10, 0.1, 0.8), sp(30, 6.67, 0.2, 1)];

  it('reads CR and worst error off the Pareto front, blank outside the swept range', () => {
    const [at02, at005, at1] = codecAtMeanLevels(curve, [0.2, 0.05, 1]);
    expect(at02.how).toBe('interpolated');
    expect(at02.cr).toBeCloseTo(Math.sqrt(200), 9);
    expect(at02.worst_cm).toBeCloseTo(Math.sqrt(1.6), 9);
    expect(at02.worst_ratio).toBeCloseTo(Math.sqrt(1.6) / 0.2, 9);
    expect(at005).toMatchObject({ cr: null, worst_cm: null, worst_ratio: null, how: 'out-of-range' });
    expect(at1.cr).toBeNull();
  });

  it('sets each codec beside ACL per subset and level', () => {
    const small = {
      ...anchor,
      totals: [
        { subset: 'all', clips: 2, threshold_cm: 1, cr: 5, mean_cm: 0.1, worst_cm: 0.5 },
        { subset: 'all', clips: 2, threshold_cm: 2, cr: 10, mean_cm: 0.4, worst_cm: 2 },
      ],
    };
    const rows = compareWithAcl({ all: { ours: curve } }, small, { levels: [0.2, 0.45], extrapolate: 1.25 });
    const [at02, at045] = rows;
    expect(at02).toMatchObject({ subset: 'all', codec: 'ours', mean_cm: 0.2, acl_how: 'interpolated' });
    expect(at02.acl_cr).toBeCloseTo(Math.sqrt(50), 9);
    expect(at02.x_acl).toBeCloseTo(2, 9);
    expect(at02.acl_worst_ratio).toBeCloseTo(1 / 0.2, 9);
    expect(at045.cr).toBeNull();
    expect(at045.x_acl).toBeNull();
    expect(at045.acl_how).toBe('extrapolated');
    expect(at045.acl_cr).toBeCloseTo(5 * Math.pow(4.5, 0.5), 9);
  });
});

describe('subsets of the clips', () => {
  const files = ['/d/asf-amc/61/61_06.amc', '/d/bvh/01_01.bvh', '/d/other/foo.amc'];
  const report = (clip: string, fps: number, frames: number, joints: number, mean: number, max: number) => ({
    clip,
    fps,
    frames,
    raw_bytes: frames * 100,
    payload_bytes: frames * 10,
    pos_err_mean_cm: mean,
    pos_err_max_cm: max,
    vtx_err_max_cm: max,
    vtx_err_p99_cm: max,
    per_joint: Array.from({ length: joints }, () => ({})),
  });
  const reports = [report('61_06', 60, 100, 10, 1, 3), report('01_01', 120, 300, 30, 2, 5), report('foo', 60, 50, 10, 9, 9)];

  it('splits by file extension and fps, ACL’s clips only', () => {
    expect(subsetsOfClip(files[0], 60, anchor)).toEqual(['all', 'AMC', 'fps60']);
    expect(subsetsOfClip(files[1], 120, anchor)).toEqual(['all', 'BVH']);
    expect(subsetsOfClip(files[2], 60, anchor)).toEqual([]);
  });

  it('pools each subset, with ACL’s frame-weighted mean beside the joint-weighted one', () => {
    const s = subsetPoints(reports, files, anchor);
    expect(Object.keys(s)).toEqual(['all', 'AMC', 'BVH', 'fps60']);
    expect(s.all.clips).toBe(2);
    expect(s.all.pos_err_mean_fw_cm).toBeCloseTo((100 * 1 + 300 * 2) / 400, 12);
    expect(s.all.pos_err_mean_cm).toBeCloseTo((1000 * 1 + 9000 * 2) / 10000, 12);
    expect(s.all.pos_err_max_cm).toBe(5);
    expect(s.fps60.clips).toBe(1);
    expect(s.BVH.cr).toBeCloseTo(10, 12);
    // Matched by name when the order differs.
    expect(subsetPoints([reports[1], reports[0]], files, anchor).AMC.frames).toBe(100);
  });

  it('notes clips ACL was not measured on and ACL clips not in the run', () => {
    const notes = aclCoverageNotes(files, anchor);
    expect(notes[0]).toMatch(/19 of ACL's 21 clips are not in this run/);
    expect(notes[1]).toMatch(/1 clips of this run .*foo/);
  });
});

describe('report section', () => {
  it('has a row per level with ACL’s CR and each codec’s CR (× ACL), and the worst errors', () => {
    const curve = [sp(10, 20, 0.4, 2), sp(20, 10, 0.1, 0.8)];
    const rows = compareWithAcl({ all: { ours: curve } }, anchor, { levels: [0.148, 1, 2], extrapolate: 1.25 });
    const md = aclSection({
      acl: { ...anchor.acl, source: anchor.source, extrapolate: 1.25, curves: { all: aclCurve('all', anchor) } },
      summary: { vs_acl: rows, vs_acl_levels_cm: [0.148, 1, 2] },
      rd: [{ subsets: { all: { clips: 21 } } }],
      speed: [],
    }).join('\n');
    expect(md).toContain('| mean cm | ACL CR | ours CR (× ACL) |');
    const cr148 = Math.exp(Math.log(20) + (Math.log(0.148 / 0.4) / Math.log(0.1 / 0.4)) * Math.log(10 / 20));
    expect(md).toContain(`| 0.15 | 7.75 | ${cr148.toFixed(2)} (${(cr148 / 7.75).toFixed(2)}×) |`);
    expect(md).toMatch(/\| 1\.00 \| [0-9.]+ extrap\. \| – \|/);
    expect(md).toContain('| 2.00 | – | – |');
    expect(md).toContain('| 0.15 | 0.67 (4.5) |');
  });
});

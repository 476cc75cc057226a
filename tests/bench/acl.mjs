/**
 * The ACL anchor of the bench report (issue #15): ACL 2.1's measured totals on the shared clips
 * (tests/bench/acl-anchor.json, copied from shared/design/ACL-ANCHOR.md), each codec's CR read
 * off its own R–D curve at equal mean joint error, and the ratio CR_codec / CR_ACL there.
 * Pure functions (apart from loading the JSON), checked by tests/unit/bench-acl.test.ts.
 *
 * Interpolation everywhere: log(CR) (and log(worst error)) linear in log(mean error) between
 * neighbouring measured points. Outside a curve's measured range the value is blank (null),
 * except that ACL's curve may be extended along its end segment by at most the factor
 * `extrapolate` in mean error, and is then marked `extrapolated`.
 */
import { readFileSync } from 'node:fs';
import path from 'node:path';
import { fileURLToPath } from 'node:url';
import { paretoFront, pooledPoint } from './summary.mjs';

export const ACL_ANCHOR_FILE = path.join(path.dirname(fileURLToPath(import.meta.url)), 'acl-anchor.json');

/** Mean joint-position error levels (cm) at which codecs are set beside ACL. */
export const MEAN_ERROR_LEVELS_CM = [0.05, 0.1, 0.15, 0.25, 0.5, 1];

/** Subsets of the clips compared with ACL: ACL's own totals (all, AMC, BVH) and the 60 fps clips. */
export const ACL_SUBSETS = ['all', 'AMC', 'BVH', 'fps60'];
export const SUBSET_LABELS = { all: 'all clips', AMC: 'AMC clips (.amc)', BVH: 'BVH clips (.bvh)', fps60: '60 fps clips' };

/** How far (factor in mean error) the report lets ACL's curve run past its measured range, marked. */
export const ACL_EXTRAPOLATE = 1.25;

let cached = null;
/** The checked-in anchor (tests/bench/acl-anchor.json), or the JSON at `file`. */
export function loadAclAnchor(file = ACL_ANCHOR_FILE) {
  if (file === ACL_ANCHOR_FILE) return (cached ??= JSON.parse(readFileSync(file, 'utf8')));
  return JSON.parse(readFileSync(file, 'utf8'));
}

/**
 * Per-clip ACL rows of one threshold pooled like ACL's totals: compressed bytes from kbit/s ×
 * duration, source bytes = CR × compressed, mean frame-weighted, worst the largest per clip.
 * (kbit/s is rounded to 0.1 in the source, so CR is good to about ±0.01.)
 */
export function poolAclClips(rows) {
  const sum = (f) => rows.reduce((s, r) => s + f(r), 0);
  const compressed = (r) => (r.kbps * 1000 * r.frames) / r.fps / 8;
  const bytes = sum(compressed);
  const seconds = sum((r) => r.frames / r.fps);
  return {
    clips: rows.length,
    threshold_cm: rows[0]?.threshold_cm ?? null,
    cr: sum((r) => r.cr * compressed(r)) / bytes,
    kbps: (bytes * 8) / seconds / 1000,
    mean_cm: sum((r) => r.mean_cm * r.frames) / sum((r) => r.frames),
    worst_cm: Math.max(...rows.map((r) => r.worst_cm)),
  };
}

/**
 * ACL's R–D curve for `subset`, sorted by mean error: the totals rows for all / AMC / BVH, and
 * for `fps60` the 60 fps clips' per-clip rows pooled per threshold (`derived`: ACL-ANCHOR.md
 * has no 60 fps total and no per-clip 0.1 cm rows, so that curve starts at threshold 0.5 cm).
 */
export function aclCurve(subset, anchor = loadAclAnchor()) {
  let points;
  let derived = false;
  if (anchor.totals.some((t) => t.subset === subset)) {
    points = anchor.totals.filter((t) => t.subset === subset);
  } else if (subset === 'fps60') {
    derived = true;
    const rows = anchor.per_clip.filter((r) => r.fps === 60);
    points = [...new Set(rows.map((r) => r.threshold_cm))].map((t) => poolAclClips(rows.filter((r) => r.threshold_cm === t)));
  } else {
    throw new Error(`ACL anchor has no subset ${subset}`);
  }
  points = [...points].sort((a, b) => a.mean_cm - b.mean_cm);
  return { subset, derived, clips: points[0]?.clips ?? 0, points };
}

/**
 * Reads `values` (name → getter) at x = `target` off `points`: log(value) linear in log(x)
 * between the neighbouring points (sorted by x; points with x or a value ≤ 0 are not on the
 * log axes and are left out). `how`: `measured` (a point sits at the target), `interpolated`,
 * `extrapolated` (along the end segment, target within the factor `extrapolate` of the range)
 * or `out-of-range` (values null).
 * @returns {{ how: string, [value: string]: any }}
 */
export function logLogAt(points, target, xOf, values, { extrapolate = 1 } = {}) {
  const names = Object.keys(values);
  const blank = { how: 'out-of-range', ...Object.fromEntries(names.map((n) => [n, null])) };
  const pts = points.filter((p) => xOf(p) > 0 && names.every((n) => values[n](p) > 0)).sort((a, b) => xOf(a) - xOf(b));
  if (pts.length === 0 || !(target > 0)) return blank;
  const exact = pts.find((p) => xOf(p) === target);
  if (exact) return { how: 'measured', ...Object.fromEntries(names.map((n) => [n, values[n](exact)])) };
  const along = (a, b, how) => {
    const t = Math.log(target / xOf(a)) / Math.log(xOf(b) / xOf(a));
    return { how, ...Object.fromEntries(names.map((n) => [n, Math.exp(Math.log(values[n](a)) + t * Math.log(values[n](b) / values[n](a)))])) };
  };
  for (let i = 0; i + 1 < pts.length; i++) {
    if (xOf(pts[i]) < target && target < xOf(pts[i + 1])) return along(pts[i], pts[i + 1], 'interpolated');
  }
  if (pts.length < 2) return blank;
  const [first, last] = [xOf(pts[0]), xOf(pts[pts.length - 1])];
  if (target < first && target * extrapolate >= first) return along(pts[0], pts[1], 'extrapolated');
  if (target > last && target <= last * extrapolate) return along(pts[pts.length - 2], pts[pts.length - 1], 'extrapolated');
  return blank;
}

/** ACL's CR and worst joint error at mean error `meanCm` on `subset` (see logLogAt for `how`). */
export function aclAt(meanCm, subset, anchor = loadAclAnchor(), { extrapolate = 1 } = {}) {
  return logLogAt(aclCurve(subset, anchor).points, meanCm, (p) => p.mean_cm, { cr: (p) => p.cr, worst_cm: (p) => p.worst_cm }, { extrapolate });
}

/**
 * × ACL at equal mean error: `codecCr` / ACL's CR at `meanCm` on `subset` (>1 = the codec's
 * stream is smaller than ACL's at the same mean error). `ratio` is null where ACL's CR is.
 */
export function aclRatioAt(codecCr, meanCm, subset, anchor = loadAclAnchor(), { extrapolate = 1 } = {}) {
  const acl = aclAt(meanCm, subset, anchor, { extrapolate });
  return { ratio: acl.cr && codecCr ? codecCr / acl.cr : null, acl_cr: acl.cr, acl_worst_cm: acl.worst_cm, how: acl.how };
}

/** Mean error of a subset point as ACL pools it (frame-weighted; the joint-weighted pooled mean otherwise). */
export const aclMean = (p) => p.pos_err_mean_fw_cm ?? p.pos_err_mean_cm;

/**
 * A codec's CR and worst joint error at each mean-error level, read off the Pareto front
 * (bitrate vs mean error) of its swept points: log–log as above, blank outside its measured
 * range (never extrapolated). `worst_ratio` = worst ÷ mean at that level.
 */
export function codecAtMeanLevels(points, levels = MEAN_ERROR_LEVELS_CM, meanOf = aclMean) {
  const front = paretoFront(points, meanOf);
  return levels.map((level) => {
    const at = logLogAt(front, level, meanOf, { cr: (p) => p.cr, worst_cm: (p) => p.pos_err_max_cm });
    return { mean_cm: level, cr: at.cr, worst_cm: at.worst_cm, worst_ratio: at.worst_cm ? at.worst_cm / level : null, how: at.how };
  });
}

/**
 * The report's ACL table data: for each subset, level and codec curve, the codec's CR / worst
 * error there and × ACL. `curvesBySubset`: subset → { curve name → subset points }.
 * ACL's own CR is in every row (`acl_cr`, `acl_how`).
 */
export function compareWithAcl(curvesBySubset, anchor = loadAclAnchor(), { levels = MEAN_ERROR_LEVELS_CM, extrapolate = ACL_EXTRAPOLATE } = {}) {
  const rows = [];
  for (const [subset, curves] of Object.entries(curvesBySubset)) {
    const acl = levels.map((l) => aclAt(l, subset, anchor, { extrapolate }));
    for (const [codec, points] of Object.entries(curves)) {
      codecAtMeanLevels(points, levels).forEach((c, i) => {
        rows.push({
          subset,
          codec,
          ...c,
          acl_cr: acl[i].cr,
          acl_worst_cm: acl[i].worst_cm,
          acl_worst_ratio: acl[i].worst_cm ? acl[i].worst_cm / c.mean_cm : null,
          acl_how: acl[i].how,
          x_acl: c.cr && acl[i].cr ? c.cr / acl[i].cr : null,
        });
      });
    }
  }
  return rows;
}

/** Clip name as the CLI reports it: the file name without its extension. */
export const clipStem = (file) => path.basename(file).replace(/\.[^.]+$/, '');

/**
 * Subsets a clip counts in: `all`, `AMC` / `BVH` by its file extension, `fps60` by the fps of
 * its report; none when ACL was not measured on it (so every subset is ACL's clip set).
 */
export function subsetsOfClip(file, fps, anchor = loadAclAnchor()) {
  if (!anchor.per_clip.some((r) => r.clip === clipStem(file))) return [];
  const ext = path.extname(file).toLowerCase();
  return ['all', ...(ext === '.amc' ? ['AMC'] : ext === '.bvh' ? ['BVH'] : []), ...(Math.round(fps) === 60 ? ['fps60'] : [])];
}

/**
 * One sweep point's per-clip `reports` (in the order of `files`, as `mocap-codec eval` prints
 * them) pooled per subset: pooledPoint plus `pos_err_mean_fw_cm` (frame-weighted, ACL's mean).
 * @returns {Record<string, any>}
 */
export function subsetPoints(reports, files, anchor = loadAclAnchor()) {
  const byStem = new Map(files.map((f) => [clipStem(f), f]));
  const members = {};
  reports.forEach((r, i) => {
    const file = files[i] && clipStem(files[i]) === r.clip ? files[i] : byStem.get(r.clip);
    if (!file) return;
    for (const s of subsetsOfClip(file, r.fps, anchor)) (members[s] ??= []).push(r);
  });
  const out = {};
  for (const s of ACL_SUBSETS) {
    const rs = members[s];
    if (!rs?.length) continue;
    const frames = rs.reduce((n, r) => n + r.frames, 0);
    out[s] = { ...pooledPoint(rs), pos_err_mean_fw_cm: rs.reduce((n, r) => n + r.pos_err_mean_cm * r.frames, 0) / frames };
  }
  return out;
}

/** Notes on how a run's clips cover ACL's: ACL clips not in the run, run clips ACL has no figures for. */
export function aclCoverageNotes(files, anchor = loadAclAnchor()) {
  const aclClips = new Set(anchor.per_clip.map((r) => r.clip));
  const stems = new Set(files.map(clipStem));
  const missing = [...aclClips].filter((c) => !stems.has(c));
  const extra = [...stems].filter((c) => !aclClips.has(c));
  const notes = [];
  if (missing.length) notes.push(`ACL anchor: ${missing.length} of ACL's ${aclClips.size} clips are not in this run (${missing.join(', ')}), so × ACL compares different clip sets`);
  if (extra.length) notes.push(`ACL anchor: ${extra.length} clips of this run are left out of the × ACL subsets (ACL was not measured on them: ${extra.join(', ')})`);
  return notes;
}

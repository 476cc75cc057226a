/**
 * The done-when lines of issue #15 for every codec whose knob is an error bound (capability
 * `errorBound`), each beside what one bench run measured. Pure, so
 * tests/unit/bench-targets.test.ts checks it; report-md.mjs prints it.
 */

/** The targets: CR at a pooled mean error, per clip subset; worst error; speed. */
export const TARGETS = {
  crAtMean: [
    { meanCm: 0.25, cr: 100 },
    { meanCm: 0.5, cr: 150 },
  ],
  /** The AMC clips are the headline set; BVH and 60 fps are reported with the same targets. */
  subsets: ['AMC', 'BVH', 'fps60'],
  worstOverMean: 5,
  decodeUsPerFrame: [
    { runtime: 'native', simd: true, max: 2, label: 'decode, native' },
    { runtime: 'wasm-chromium', simd: false, max: 5, label: 'decode, WASM in headless Chromium' },
    { runtime: 'wasm-chromium', simd: true, max: 5, label: 'decode, WASM SIMD in headless Chromium' },
  ],
  encodeUsPerFrame: { runtime: 'native', simd: true, max: 2000, label: 'encode, native' },
};

/**
 * Rows `{ codec, line, target, measured, met }` (`met` null where this run did not measure
 * the line, e.g. a skipped step) for every error-bounded codec of `report`.
 */
export function errorBoundTargets(report) {
  const rows = [];
  for (const info of report.codecs.filter((c) => c.capabilities?.errorBound)) {
    const codec = info.name;
    /** One line: `value` null when the run has no figure for it, else shown by `show` and judged by `ok`. */
    const row = (line, target, value, show, ok) =>
      rows.push({ codec, line, target, measured: value === null ? null : show(value), met: value === null ? null : ok(value) });
    for (const subset of TARGETS.subsets) {
      for (const { meanCm, cr } of TARGETS.crAtMean) {
        const at = report.summary?.vs_acl?.find((r) => r.codec === codec && r.subset === subset && r.mean_cm === meanCm);
        row(`CR at mean ${meanCm} cm, ${subset}`, `≥ ${cr}:1`, at?.cr ?? null, (v) => `${v.toFixed(1)}:1`, (v) => v >= cr);
      }
    }
    const points = (report.rd ?? []).filter((p) => p.codec === codec && !p.baseline && p.settings?.[info.knob] > 0);
    const largest = (f) => (points.length ? Math.max(...points.map(f)) : null);
    const overBound = largest((p) => p.pos_err_max_cm / p.settings[info.knob]);
    row(`worst joint error ÷ ${info.knob}, every clip, ${points.length} settings`, '≤ 1', overBound, (v) => v.toFixed(3), (v) => v <= 1);
    const overMean = largest((p) => p.worst_over_mean_max);
    row('worst ÷ mean joint error of the same clip, every clip and setting', `≤ ${TARGETS.worstOverMean}`, overMean, (v) => v.toFixed(2), (v) => v <= TARGETS.worstOverMean);
    const speedOf = ({ runtime, simd }) => report.speed?.find((s) => s.codec === codec && s.runtime === runtime && s.simd === simd);
    for (const target of TARGETS.decodeUsPerFrame) {
      row(`${target.label}, µs/frame`, `≤ ${target.max}`, speedOf(target)?.decode_us_per_frame ?? null, (v) => v.toFixed(2), (v) => v <= target.max);
    }
    const encode = TARGETS.encodeUsPerFrame;
    row(`${encode.label}, µs/frame`, `≤ ${encode.max}`, speedOf(encode)?.encode_us_per_frame ?? null, (v) => v.toFixed(1), (v) => v <= encode.max);
    const longest = (report.scaling?.rows ?? []).filter((r) => r.codec === codec).at(-1) ?? null;
    const mb = (bytes) => (bytes / 1e6).toFixed(1);
    row(
      'peak heap, encode / decode, longest clip of the scaling bench',
      'reported (100 k frames)',
      longest,
      (r) => `${mb(r.encode_peak_heap_bytes)} / ${mb(r.decode_peak_heap_bytes)} MB at ${r.frames} frames`,
      (r) => r.frames >= 100_000,
    );
  }
  return rows;
}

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
    const row = (line, target, measured, met) => rows.push({ codec, line, target, measured, met: measured === null ? null : met });
    for (const subset of TARGETS.subsets) {
      for (const { meanCm, cr } of TARGETS.crAtMean) {
        const at = report.summary?.vs_acl?.find((r) => r.codec === codec && r.subset === subset && r.mean_cm === meanCm);
        const measured = at?.cr ?? null;
        row(`CR at mean ${meanCm} cm, ${subset}`, `≥ ${cr}:1`, measured === null ? null : `${measured.toFixed(1)}:1`, measured >= cr);
      }
    }
    const points = (report.rd ?? []).filter((p) => p.codec === codec && !p.baseline && p.settings?.[info.knob] > 0);
    const overBound = points.length ? Math.max(...points.map((p) => p.pos_err_max_cm / p.settings[info.knob])) : null;
    row(
      `worst joint error ÷ ${info.knob}, every clip, ${points.length} settings`,
      '≤ 1',
      overBound === null ? null : overBound.toFixed(3),
      overBound <= 1,
    );
    const overMean = points.length ? Math.max(...points.map((p) => p.worst_over_mean_max)) : null;
    row('worst ÷ mean joint error of the same clip, every clip and setting', `≤ ${TARGETS.worstOverMean}`, overMean === null ? null : overMean.toFixed(2), overMean <= TARGETS.worstOverMean);
    const speedOf = ({ runtime, simd }) => report.speed?.find((s) => s.codec === codec && s.runtime === runtime && s.simd === simd);
    for (const target of TARGETS.decodeUsPerFrame) {
      const us = speedOf(target)?.decode_us_per_frame ?? null;
      row(`${target.label}, µs/frame`, `≤ ${target.max}`, us === null ? null : us.toFixed(2), us <= target.max);
    }
    const encode = speedOf(TARGETS.encodeUsPerFrame)?.encode_us_per_frame ?? null;
    row(`${TARGETS.encodeUsPerFrame.label}, µs/frame`, `≤ ${TARGETS.encodeUsPerFrame.max}`, encode === null ? null : encode.toFixed(1), encode <= TARGETS.encodeUsPerFrame.max);
    const longest = (report.scaling?.rows ?? []).filter((r) => r.codec === codec).at(-1);
    const memory = longest ? `${(longest.encode_peak_heap_bytes / 1e6).toFixed(1)} / ${(longest.decode_peak_heap_bytes / 1e6).toFixed(1)} MB at ${longest.frames} frames` : null;
    rows.push({ codec, line: 'peak heap, encode / decode, longest clip of the scaling bench', target: 'reported (100 k frames)', measured: memory, met: memory === null ? null : longest.frames >= 100_000 });
  }
  return rows;
}

/**
 * The arithmetic of the bench report, kept pure so tests/unit/bench-summary.test.ts checks it:
 * per-clip reports → one R–D point, bitrate at a given error on an R–D curve, ratios to the
 * best baseline, real-time crowd size.
 */

/** Max joint-position error levels (cm) at which codecs are compared. */
export const ERROR_LEVELS_CM = [0.25, 0.5, 1, 2, 4];

/**
 * One R–D point from per-clip `mocap-codec eval --json` reports, by the definition of the
 * crate's `eval::Totals` (the ALL row of `mocap-codec sweep`): sizes summed, bitrate over the
 * summed duration, mean error weighted by frames × joints, max errors the largest over clips.
 * The 99th-percentile vertex error cannot be pooled exactly; the worst clip's is reported.
 */
export function pooledPoint(reports) {
  const sum = (f) => reports.reduce((s, r) => s + f(r), 0);
  const max = (f) => reports.reduce((m, r) => Math.max(m, f(r)), 0);
  const raw = sum((r) => r.raw_bytes);
  const payload = sum((r) => r.payload_bytes);
  const seconds = sum((r) => r.frames / r.fps);
  const weight = (r) => r.frames * r.per_joint.length;
  const weights = sum(weight);
  return {
    clips: reports.length,
    frames: sum((r) => r.frames),
    raw_bytes: raw,
    payload_bytes: payload,
    cr: payload > 0 ? raw / payload : 0,
    kbps: seconds > 0 ? (payload * 8) / seconds / 1000 : 0,
    pos_err_mean_cm: weights > 0 ? sum((r) => r.pos_err_mean_cm * weight(r)) / weights : 0,
    pos_err_max_cm: max((r) => r.pos_err_max_cm),
    vtx_err_max_cm: max((r) => r.vtx_err_max_cm),
    vtx_err_p99_cm: max((r) => r.vtx_err_p99_cm),
    /** The largest of each clip's worst ÷ its own mean (the error-bounded codec's 5× line). */
    worst_over_mean_max: max((r) => (r.pos_err_mean_cm > 0 ? r.pos_err_max_cm / r.pos_err_mean_cm : 0)),
  };
}

/**
 * The points no other point beats: sorted by bitrate, each with a strictly smaller error than
 * every cheaper one. Bitrate then rises and error falls along the front.
 */
export function paretoFront(points, error = (p) => p.pos_err_max_cm) {
  const sorted = [...points].sort((a, b) => a.kbps - b.kbps || error(a) - error(b));
  const front = [];
  for (const p of sorted) {
    if (front.length === 0 || error(p) < error(front[front.length - 1])) front.push(p);
  }
  return front;
}

/**
 * Bitrate a codec needs for a max error of `targetCm`, read off its R–D curve: between the two
 * neighbouring points of the Pareto front, log(bitrate) is interpolated linearly in log(error)
 * (linearly in error when the better point is exact, error 0). `how` says what was done:
 * `interpolated`, `measured` (a point hits the target), `bound` (even the cheapest measured
 * point is within the target, so the true bitrate is at most this) or `not-reached` (kbps null).
 */
export function bitrateAtError(points, targetCm, error = (p) => p.pos_err_max_cm) {
  const front = paretoFront(points, error);
  if (front.length === 0) return { kbps: null, how: 'not-reached' };
  if (error(front[0]) <= targetCm) {
    return { kbps: front[0].kbps, how: error(front[0]) === targetCm ? 'measured' : 'bound' };
  }
  for (let i = 0; i + 1 < front.length; i++) {
    const [worse, better] = [front[i], front[i + 1]];
    if (error(better) > targetCm) continue;
    if (error(better) === targetCm) return { kbps: better.kbps, how: 'measured' };
    const t =
      error(better) > 0
        ? Math.log(error(worse) / targetCm) / Math.log(error(worse) / error(better))
        : (error(worse) - targetCm) / error(worse);
    return { kbps: Math.exp(Math.log(worse.kbps) + t * Math.log(better.kbps / worse.kbps)), how: 'interpolated' };
  }
  return { kbps: null, how: 'not-reached' };
}

/**
 * Per codec and error level: its bitrate, the best baseline's bitrate (the lowest of all
 * baselines that reach the level) and their ratio (best baseline ÷ codec: how many times
 * smaller the codec's stream is). `curves` maps a curve name to `{ baseline, points }`;
 * `error` picks the error measure (max joint error by default).
 */
export function compareAtErrorLevels(curves, levels = ERROR_LEVELS_CM, error = (p) => p.pos_err_max_cm) {
  const rows = [];
  for (const level of levels) {
    const at = Object.entries(curves).map(([name, c]) => ({ name, baseline: c.baseline, ...bitrateAtError(c.points, level, error) }));
    const bestBaseline = at
      .filter((a) => a.baseline && a.kbps !== null)
      .reduce((best, a) => (best === null || a.kbps < best.kbps ? a : best), null);
    for (const a of at) {
      rows.push({
        codec: a.name,
        baseline: a.baseline,
        error_cm: level,
        kbps: a.kbps,
        how: a.how,
        best_baseline: bestBaseline?.name ?? null,
        best_baseline_kbps: bestBaseline?.kbps ?? null,
        ratio_to_best_baseline: bestBaseline && a.kbps ? bestBaseline.kbps / a.kbps : null,
      });
    }
  }
  return rows;
}

/** Characters whose motion one core decodes in real time at `fps` (whole characters). */
export function realTimeCharacters(decodeUsPerFrame, fps = 120) {
  return decodeUsPerFrame > 0 ? Math.floor(1e6 / fps / decodeUsPerFrame) : null;
}

/**
 * Knob values for an R–D sweep from a codec's declared parameter: log-spaced when the range
 * spans more than a factor 20 (quality knobs act multiplicatively), else evenly spaced;
 * rounded to the declared step, whole numbers for integer parameters; choices one each.
 */
export function knobGrid(spec, count) {
  if (spec.kind === 'choice') return [...spec.choices];
  const { min, max, step, integer } = spec;
  const logScale = min > 0 && max / min > 20;
  const values = [];
  for (let i = 0; i < count; i++) {
    const t = count === 1 ? 0.5 : i / (count - 1);
    let v = logScale ? min * Math.pow(max / min, t) : min + t * (max - min);
    if (integer) v = Math.round(v);
    else if (step > 0) v = Number((Math.round(v / step) * step).toPrecision(12));
    v = Math.min(max, Math.max(min, v));
    if (!values.includes(v)) values.push(v);
  }
  return values;
}

/* Draws window.BENCH (bench-results/latest.json) with uPlot: R–D curves and speed bars.
   Inlined into bench-results/latest.html by tests/bench/plot-html.mjs. */
(function () {
  const report = window.BENCH;
  const root = document.getElementById('plots');
  const palette = ['#1f77b4', '#d62728', '#2ca02c', '#9467bd', '#ff7f0e', '#8c564b', '#e377c2', '#7f7f7f', '#17becf', '#bcbd22'];

  function figure(title) {
    const f = document.createElement('figure');
    const caption = document.createElement('figcaption');
    caption.textContent = title;
    f.append(caption);
    root.append(f);
    return f;
  }

  const ACL_STYLE = { stroke: '#000', dash: [6, 4], width: 2 };

  /**
   * Several curves with different x values on one log–log uPlot chart: union of x, null
   * elsewhere. `lines`: [{ label, xy: [[x, y]…], style? }]; points with x or y ≤ 0 are left out.
   */
  function xyChart(title, xLabel, yLabel, lines) {
    lines = lines.map((l) => ({ ...l, xy: l.xy.filter(([x, y]) => x > 0 && y > 0) })).filter((l) => l.xy.length);
    const xs = [...new Set(lines.flatMap((l) => l.xy.map(([x]) => x)))].sort((a, b) => a - b);
    const data = [xs];
    const series = [{ label: xLabel }];
    lines.forEach((l, i) => {
      const byX = new Map(l.xy);
      data.push(xs.map((x) => (byX.has(x) ? byX.get(x) : null)));
      series.push({ label: l.label, stroke: palette[i % palette.length], spanGaps: true, points: { show: true, size: 5 }, ...(l.style ?? {}) });
    });
    new uPlot(
      {
        width: 900,
        height: 420,
        title,
        scales: { x: { time: false, distr: 3 }, y: { distr: 3 } },
        axes: [{ label: `${xLabel} (log)` }, { label: `${yLabel} (log)` }],
        series,
      },
      data,
      figure(title),
    );
  }

  /** ACL's curve of `subset` as [x, y] pairs, keys of tests/bench/acl-anchor.json's rows. */
  function aclLine(subset, xKey, yKey) {
    const curve = report.acl?.curves?.[subset];
    if (!curve) return [];
    return [{ label: `ACL ${report.acl.version.split(' ')[0]} (${subset}, measured separately)`, xy: curve.points.map((p) => [p[xKey], p[yKey]]), style: ACL_STYLE }];
  }

  function rdChart(errorKey, title) {
    const curves = [...new Set(report.rd.map((p) => p.codec))].filter((c) =>
      report.rd.some((p) => p.codec === c && p[errorKey] > 0),
    );
    const lines = curves.map((c) => ({ label: c, xy: report.rd.filter((p) => p.codec === c).map((p) => [p.kbps, p[errorKey]]) }));
    const acl = aclLine('all', 'kbps', errorKey === 'pos_err_max_cm' ? 'worst_cm' : 'mean_cm');
    xyChart(title, 'kbit/s', errorKey, [...lines, ...acl]);
    const lossless = report.rd.filter((p) => p.pos_err_max_cm === 0).map((p) => `${p.codec} ${p.kbps.toFixed(1)} kbit/s`);
    const note = document.createElement('p');
    note.textContent = `Exact (error 0, not on a log axis): ${[...new Set(lossless)].join(', ')}.`;
    root.append(note);
  }

  /** One bar per codec × runtime (uPlot has no grouped bars; the labels name both). */
  function speedChart(key, title) {
    const rows = [...report.speed].sort((a, b) => a.codec.localeCompare(b.codec));
    const label = (s) => `${s.codec} · ${s.runtime}${s.runtime !== 'native' && s.simd ? ' simd' : ''}`;
    new uPlot(
      {
        width: 900,
        height: 420,
        title,
        scales: { x: { time: false, range: [-0.6, rows.length - 0.4] }, y: { distr: 3 } },
        axes: [
          { values: (_, ticks) => ticks.map((t) => (rows[t] ? label(rows[t]) : '')), splits: () => rows.map((_, i) => i), rotate: -40, size: 150 },
          { label: 'µs per frame (log)' },
        ],
        series: [
          { label: 'run', value: (_, i) => (rows[i] ? label(rows[i]) : '') },
          {
            label: key,
            paths: uPlot.paths.bars({ size: [0.7, 40] }),
            fill: '#1f77b4',
            points: { show: false },
            value: (_, v) => (v == null ? '–' : v.toFixed(2)),
          },
        ],
      },
      [rows.map((_, i) => i), rows.map((s) => s[key])],
      figure(title),
    );
  }

  /** CR against ACL-style (frame-weighted) mean error on one subset of clips, ACL's curve beside. */
  function aclChart(subset) {
    const pts = report.rd.filter((p) => !p.baseline && p.subsets && p.subsets[subset]);
    if (!pts.length) return;
    const curves = [...new Set(pts.map((p) => p.codec))];
    const mean = (s) => (s.pos_err_mean_fw_cm != null ? s.pos_err_mean_fw_cm : s.pos_err_mean_cm);
    const lines = curves.map((c) => ({ label: c, xy: pts.filter((p) => p.codec === c).map((p) => [mean(p.subsets[subset]), p.subsets[subset].cr]) }));
    const names = { all: 'all clips', AMC: 'AMC clips', BVH: 'BVH clips', fps60: '60 fps clips' };
    xyChart(`CR vs mean joint error against ACL: ${names[subset] || subset}`, 'mean joint-position error cm, frame-weighted', 'CR', [...lines, ...aclLine(subset, 'mean_cm', 'cr')]);
  }

  rdChart('pos_err_max_cm', 'Rate–distortion: max joint-position error (ACL: worst joint error of its threshold rows)');
  rdChart('pos_err_mean_cm', 'Rate–distortion: mean joint-position error (ACL: its frame-weighted mean)');
  for (const subset of Object.keys((report.acl && report.acl.curves) || {})) aclChart(subset);
  speedChart('decode_us_per_frame', 'Decode µs/frame by runtime');
  speedChart('encode_us_per_frame', 'Encode µs/frame by runtime');
})();

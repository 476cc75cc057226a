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

  /** Curves with different x values on one uPlot chart: union of x, null elsewhere. */
  function rdChart(errorKey, title) {
    const curves = [...new Set(report.rd.map((p) => p.codec))].filter((c) =>
      report.rd.some((p) => p.codec === c && p[errorKey] > 0),
    );
    const xs = [...new Set(report.rd.filter((p) => curves.includes(p.codec)).map((p) => p.kbps))].sort((a, b) => a - b);
    const data = [xs];
    const series = [{ label: 'kbit/s' }];
    curves.forEach((c, i) => {
      const byX = new Map(report.rd.filter((p) => p.codec === c).map((p) => [p.kbps, p[errorKey] > 0 ? p[errorKey] : null]));
      data.push(xs.map((x) => (byX.has(x) ? byX.get(x) : null)));
      series.push({ label: c, stroke: palette[i % palette.length], spanGaps: true, points: { show: true, size: 5 } });
    });
    new uPlot(
      {
        width: 900,
        height: 420,
        title,
        scales: { x: { time: false, distr: 3 }, y: { distr: 3 } },
        axes: [{ label: 'kbit/s (log)' }, { label: `${errorKey} (log)` }],
        series,
      },
      data,
      figure(title),
    );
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

  rdChart('pos_err_max_cm', 'Rate–distortion: max joint-position error');
  rdChart('pos_err_mean_cm', 'Rate–distortion: mean joint-position error');
  speedChart('decode_us_per_frame', 'Decode µs/frame by runtime');
  speedChart('encode_us_per_frame', 'Encode µs/frame by runtime');
})();

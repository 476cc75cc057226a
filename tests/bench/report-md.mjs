/** bench-results/latest.md: the readable report of one `npm run bench` run. */
import { ERROR_LEVELS_CM, paretoFront } from './summary.mjs';
import { SUBSET_LABELS } from './acl.mjs';
import { errorBoundTargets } from './error-bound-targets.mjs';

const fmt = (v, digits = 2) => (v === null || v === undefined || Number.isNaN(v) ? '–' : Number(v).toFixed(digits));
const table = (head, rows) => [`| ${head.join(' | ')} |`, `|${head.map(() => '---').join('|')}|`, ...rows.map((r) => `| ${r.join(' | ')} |`)].join('\n');

/** Thesis figures (ALGORITHMS.md digest): codec in our registry → what the thesis reports. */
const THESIS = [
  { codec: 'wavelet', chapter: 'ch. 3 wavelet', encode: 25, decode: null, cr: '≈4.5/5 user score at 25:1' },
  { codec: 'primitives', chapter: 'ch. 5 primitives', encode: 2000, decode: 120, cr: '38–62:1, mean 48:1 at Et = 0.01' },
  { codec: 'spiht', chapter: 'ch. 6 SPIHT', encode: 520, decode: 100, cr: 'DMOS < 0.2 at 60:1, ≈ 0 at 40:1 (CR 40–60:1)' },
];

function nearestCr(points, target) {
  return points.reduce((best, p) => (best === null || Math.abs(Math.log(p.cr / target)) < Math.abs(Math.log(best.cr / target)) ? p : best), null);
}

export function writeMarkdown(report) {
  const { machine: m, rd, speed, summary, scaling } = report;
  const curves = [...new Set(rd.map((p) => p.codec))];
  const codecs = report.codecs.map((c) => c.name);
  const lines = [];
  const out = (...blocks) => blocks.forEach((b) => lines.push(b, ''));
  out(
    '# Codec benchmark report',
    `- **Commit**: \`${report.commit}\``,
    `- **Machine**: ${m.cpu}, ${m.cores} cores, ${m.memory_gb} GB; ${m.os}; ${m.rustc}; Node ${m.node}; ${m.chromium}. Load average at start: ${m.load_average_at_start.join(' / ')} (other work on the machine inflates times; the reference ratios below are measured in the same run to factor that out).`,
    `- **Date**: ${report.date}, run took ${report.duration_s} s (${Object.entries(report.step_seconds).map(([k, v]) => `${k} ${v} s`).join(', ')}).`,
    `- **Codecs registered**: ${codecs.join(', ')}. **Clips**: ${report.data.clips.length} (${report.data.dirs.join(', ')}).`,
    '- Reproduce: `npm run bench` (options: `-- --data DIR`, `-- --skip build|primitives-db|rd|native|scaling|wasm-node|wasm-node-simd|chromium`, `-- --clips REGEX`, `-- --out DIR`). Plots: open `bench-results/latest.html`.',
  );

  const levelTable = (rows, what) => {
    out(
      table(
        ['curve', ...ERROR_LEVELS_CM.map((e) => `${what} ${e} cm`)],
        curves.map((c) => {
          const cells = ERROR_LEVELS_CM.map((e) => {
            const r = rows.find((x) => x.codec === c && x.error_cm === e);
            if (!r || r.kbps === null) return '–';
            return `${r.how === 'bound' ? '≤' : ''}${fmt(r.kbps, 1)} (${fmt(r.ratio_to_best_baseline, 2)}×)`;
          });
          return [`${c}${rd.find((p) => p.codec === c)?.baseline ? ' *' : ''}`, ...cells];
        }),
      ),
      `Best baseline per level: ${ERROR_LEVELS_CM.map((e) => `${e} cm → ${rows.find((x) => x.error_cm === e)?.best_baseline ?? '–'}`).join('; ')}.`,
    );
  };
  out(
    '## Bitrate at equal error',
    `kbit/s each curve needs for a given error over all clips, read off its R–D curve: between neighbouring points of the curve's Pareto front, log(kbit/s) is interpolated linearly in log(error). "≤" = even the cheapest measured point is within the level (an upper bound); "–" = the curve never gets that close. In brackets: best baseline ÷ this curve (>1 = smaller than every baseline). Baselines (*): gzip/xz/zstd of the raw float32 channels (better of frame- and channel-major order), \`lossless\`, \`wavelet\` with \`weights=uniform\`.`,
    '### At equal **max** joint-position error (the worst joint of the worst frame of any clip)',
  );
  levelTable(summary.at_error_levels, 'max');
  out('### At equal **mean** joint-position error');
  levelTable(summary.at_mean_error_levels ?? [], 'mean');

  if (report.acl && summary.vs_acl) lines.push(...aclSection(report));
  lines.push(...targetsSection(report));

  const defaults = codecs.map((c) => {
    const info = report.codecs.find((x) => x.name === c);
    const p = rd.find((x) => x.codec === c);
    const native = speed.find((s) => s.codec === c && s.runtime === 'native');
    const chromium = speed.find((s) => s.codec === c && s.runtime === 'wasm-chromium' && s.simd);
    return [c, p ? `${info.knob}=${p.value}` : '–', p ? `${fmt(p.cr, 1)}:1` : '–', fmt(p?.kbps, 1), fmt(p?.pos_err_mean_cm, 3), fmt(p?.pos_err_max_cm, 2), fmt(p?.vtx_err_max_cm, 2), fmt(native?.encode_us_per_frame), fmt(native?.decode_us_per_frame), fmt(chromium?.decode_us_per_frame), native?.realtime_characters_120fps ?? '–'];
  });
  out(
    '## Headline: default settings',
    table(['codec', 'setting', 'CR', 'kbit/s', 'mean cm', 'max cm', 'vtx max cm', 'native enc µs/f', 'native dec µs/f', 'Chromium SIMD dec µs/f', 'characters @120 fps, 1 core'], defaults),
  );

  out(
    '## Speed',
    'Criterion (native, `wasm/benches/codecs.rs`) and the same measurement in WASM (`web/src/bench/wasm-speed.js`: median of repeated whole-clip calls) on 02_01 (343 frames, 120 fps) and 61_06 (1772 frames, 60 fps), default settings, one thread. Reference = copying the clip\'s raw f32 samples in the same runtime and run; ratio = decode time ÷ copy time. Native "SIMD" is the x86-64 baseline (SSE2) the compiler always may use. Characters = clips decodable in real time at 120 fps on one core = 1e6 / (120 × decode µs/frame).',
    table(
      ['codec', 'runtime', 'SIMD', 'encode µs/f', 'decode µs/f', 'copy µs/f', 'decode ÷ copy', 'encode ÷ copy', 'characters @120 fps'],
      speed.map((s) => [s.codec, s.runtime, s.simd ? 'yes' : 'no', fmt(s.encode_us_per_frame), fmt(s.decode_us_per_frame), fmt(s.copy_us_per_frame, 3), fmt(s.reference_ratio, 1), fmt(s.encode_reference_ratio, 1), s.realtime_characters_120fps ?? '–']),
    ),
  );

  const ratioRows = [];
  for (const c of codecs) {
    const native = speed.find((s) => s.codec === c && s.runtime === 'native');
    if (!native) continue;
    const cell = (runtime, simd, key) => {
      const s = speed.find((x) => x.codec === c && x.runtime === runtime && x.simd === simd);
      return s ? fmt(s[key] / native[key]) : '–';
    };
    ratioRows.push([c, ...['encode_us_per_frame', 'decode_us_per_frame'].flatMap((k) => [cell('wasm-node', false, k), cell('wasm-node', true, k), cell('wasm-chromium', false, k), cell('wasm-chromium', true, k)])]);
  }
  out('### WASM ÷ native (time ratio, 1 = native speed)', table(['codec', 'enc Node', 'enc Node SIMD', 'enc Chromium', 'enc Chromium SIMD', 'dec Node', 'dec Node SIMD', 'dec Chromium', 'dec Chromium SIMD'], ratioRows));

  if (scaling) {
    const rows = scaling.rows.map((r) => [r.codec, r.frames, fmt(r.encode_us_per_frame), fmt(r.decode_us_per_frame), fmt(r.encode_peak_heap_bytes / 1e6, 1), fmt(r.decode_peak_heap_bytes / 1e6, 1), fmt(r.decode_peak_heap_bytes / r.frames, 0)]);
    const flatness = codecs.map((c) => {
      const rs = scaling.rows.filter((r) => r.codec === c && r.frames >= 3000);
      if (rs.length < 2) return null;
      const spread = (k) => Math.max(...rs.map((r) => r[k])) / Math.min(...rs.map((r) => r[k]));
      return `${c}: encode ${fmt(spread('encode_us_per_frame'))}×, decode ${fmt(spread('decode_us_per_frame'))}× (3 k–${Math.max(...rs.map((r) => r.frames)) / 1000} k frames)`;
    });
    out(
      '## Scaling with clip length',
      `Native, default settings, clips made in memory by looping ${scaling.source.join(', ')}. Peak heap = most live heap the call added (counting allocator), including its output (the decoded samples alone are 248 B/frame here).`,
      table(['codec', 'frames', 'encode µs/f', 'decode µs/f', 'encode peak MB', 'decode peak MB', 'decode peak B/frame'], rows),
      `Per-frame cost spread (max ÷ min): ${flatness.filter(Boolean).join('; ') || '–'}.`,
    );
  }

  const thesisRows = THESIS.map((t) => {
    const present = codecs.includes(t.codec);
    const native = speed.find((s) => s.codec === t.codec && s.runtime === 'native');
    const points = rd.filter((p) => p.codec === t.codec);
    const at = (cr) => {
      const p = nearestCr(points, cr);
      return p ? `${fmt(p.cr, 0)}:1 → max ${fmt(p.pos_err_max_cm, 2)} cm, mean ${fmt(p.pos_err_mean_cm, 2)} cm` : '–';
    };
    return [t.chapter, present ? t.codec : `${t.codec} (not registered)`, t.cr, at(40), at(60), `${t.encode} / ${t.decode ?? '–'}`, native ? `${fmt(native.encode_us_per_frame)} / ${fmt(native.decode_us_per_frame)}` : '–'];
  });
  out(
    '## Against the thesis',
    'Thesis timings are from a 2.66 GHz Core 2 Duo (Table 6.4; ch. 3 and 5 on the same class of machine), ours from the machine above, so only the order of magnitude compares. The thesis reports CR at perceptual thresholds from user studies; the error at the measured point nearest 40:1 and 60:1 is what this bench can add.',
    table(['thesis', 'our codec', 'thesis CR', 'ours near 40:1', 'ours near 60:1', 'thesis enc / dec µs/f', 'ours native enc / dec µs/f'], thesisRows),
  );

  out(
    '## All R–D points',
    table(
      ['curve', 'setting', 'clips', 'CR', 'kbit/s', 'mean cm', 'max cm', 'vtx max cm', 'vtx p99 cm (worst clip)', 'on front'],
      curves.flatMap((c) => {
        const pts = rd.filter((p) => p.codec === c).sort((a, b) => a.kbps - b.kbps);
        const front = new Set(paretoFront(pts));
        return pts.map((p) => [c, p.knob ? `${p.knob}=${p.value}` : p.layout ?? '', p.clips, `${fmt(p.cr, 1)}:1`, fmt(p.kbps, 1), fmt(p.pos_err_mean_cm, 3), fmt(p.pos_err_max_cm, 3), fmt(p.vtx_err_max_cm, 3), fmt(p.vtx_err_p99_cm, 3), front.has(p) ? '•' : '']);
      }),
    ),
  );
  if (report.baselines?.primitive_training) {
    out(`Primitive database trained on ${report.baselines.primitive_training.join(', ')}; these clips are also in the R–D set (in-sample for primitives).`);
  }
  out('## Notes', ...(report.notes.length ? report.notes.map((n) => `- ${n}`) : ['- none']));
  return lines.join('\n');
}

const extrap = (how) => (how === 'extrapolated' ? ' extrap.' : '');

/**
 * "Against ACL 2.1 at equal mean error": per subset, rows = mean-error levels, columns = ACL's
 * CR and each codec's CR (× ACL); then the worst joint error (worst ÷ mean) at the same levels.
 */
export function aclSection(report) {
  const { acl, summary, speed = [] } = report;
  const rows = summary.vs_acl;
  const levels = summary.vs_acl_levels_cm ?? [...new Set(rows.map((r) => r.mean_cm))];
  const out = [];
  const push = (...blocks) => blocks.forEach((b) => out.push(b, ''));
  const decode = acl.curves.all?.points.map((p) => p.decode_ns_per_pose).filter((v) => v > 0) ?? [];
  const ours = [...new Set(rows.map((r) => r.codec))]
    .map((c) => [c, speed.find((s) => s.codec === c && s.runtime === 'native')])
    .filter(([, s]) => s)
    .map(([c, s]) => `${c} ${fmt(s.decode_us_per_frame)}`);
  push(
    '## Against ACL 2.1 at equal mean error',
    `ACL ${acl.version}, commit ${acl.commit} (${acl.commit_date}); ${acl.build}. Its figures are measured on the shared clips, not in this run (\`tests/bench/acl-anchor.json\`, from ${acl.source}). ` +
      `CR = raw float32 channel bytes ÷ stream bytes for both; mean error = joint-position error frame-weighted over the subset's clips (ACL's pooling; for codecs from the same per-clip reports), worst = the largest per-clip max. ` +
      `Each codec's CR at a level is read off its own Pareto front (log CR linear in log mean error between neighbouring swept points, "–" outside its swept range); ACL's the same way between its threshold rows, "extrap." = up to ${acl.extrapolate}× past ACL's measured range along its end segment, "–" beyond. × ACL = codec CR ÷ ACL CR at the same mean error (> 1: smaller stream than ACL).` +
      (decode.length ? ` ACL decodes a whole pose in ${Math.min(...decode)}–${Math.max(...decode)} ns natively (${fmt(Math.min(...decode) / 1000)}–${fmt(Math.max(...decode) / 1000)} µs/frame)${ours.length ? `; native decode µs/frame at default settings here: ${ours.join(', ')}` : ''}.` : ''),
  );
  for (const subset of Object.keys(acl.curves)) {
    const sub = rows.filter((r) => r.subset === subset);
    if (!sub.length) continue;
    const codecs = [...new Set(sub.map((r) => r.codec))];
    const curve = acl.curves[subset];
    const at = (level, c) => sub.find((r) => r.mean_cm === level && r.codec === c);
    const first = (level) => sub.find((r) => r.mean_cm === level);
    const aclRange = `ACL measured mean ${fmt(curve.points[0]?.mean_cm, 3)}–${fmt(curve.points.at(-1)?.mean_cm, 3)} cm over ${curve.clips} clips${curve.derived ? ', pooled here from its per-clip rows (thresholds 0.5–4 cm only)' : ''}`;
    const clipsHere = Math.max(...(report.rd ?? []).map((p) => p.subsets?.[subset]?.clips ?? 0), 0);
    push(
      `### ${SUBSET_LABELS[subset] ?? subset} (${clipsHere || '?'} clips in this run; ${aclRange})`,
      table(
        ['mean cm', 'ACL CR', ...codecs.map((c) => `${c} CR (× ACL)`)],
        levels.map((level) => {
          const a = first(level);
          return [
            fmt(level, 2),
            a?.acl_cr ? `${fmt(a.acl_cr, 2)}${extrap(a.acl_how)}` : '–',
            ...codecs.map((c) => {
              const r = at(level, c);
              if (!r?.cr) return '–';
              return `${fmt(r.cr, 2)} (${r.x_acl ? `${fmt(r.x_acl, 2)}×${extrap(r.acl_how)}` : '–'})`;
            }),
          ];
        }),
      ),
      'Worst joint error at the same mean error, cm (worst ÷ mean):',
      table(
        ['mean cm', 'ACL worst', ...codecs.map((c) => `${c} worst`)],
        levels.map((level) => {
          const a = first(level);
          return [
            fmt(level, 2),
            a?.acl_worst_cm ? `${fmt(a.acl_worst_cm, 2)} (${fmt(a.acl_worst_ratio, 1)})${extrap(a.acl_how)}` : '–',
            ...codecs.map((c) => {
              const r = at(level, c);
              return r?.worst_cm ? `${fmt(r.worst_cm, 2)} (${fmt(r.worst_ratio, 1)})` : '–';
            }),
          ];
        }),
      ),
    );
  }
  return out;
}

/** Issue #15's done-when lines for the error-bounded codecs, met or not in this run. */
export function targetsSection(report) {
  const rows = errorBoundTargets(report);
  if (!rows.length) return [];
  const met = (m) => (m === null ? '– (not measured in this run)' : m ? 'yes' : '**no**');
  return [
    '## Targets of the error-bounded codecs (issue #15)',
    '',
    'Each done-when line beside this run\'s figure. CR is read off the codec\'s own front at that pooled mean error (as in the ACL tables above); the worst-error lines are over every clip of every swept setting; speed and memory are the tables above and below.',
    '',
    table(['codec', 'line', 'target', 'this run', 'met'], rows.map((r) => [r.codec, r.line, r.target, r.measured ?? '–', met(r.met)])),
    '',
  ];
}

/**
 * Rate–distortion sweeps: every registered codec over a grid of its knob, on every clip of the
 * data folders, measured by the CLI users run (`mocap-codec eval --json`), plus the raw-float
 * baselines (gzip/xz/zstd via wasm/benches/raw_baselines.rs).
 */
import { readdirSync, readFileSync } from 'node:fs';
import path from 'node:path';
import { knobGrid, pooledPoint } from './summary.mjs';
import { run, timed } from './process.mjs';

/** Every `.amc` (with its `SS.asf` beside it) and `.bvh` under `dir`, sorted. */
export function clipFiles(dir) {
  const found = [];
  for (const entry of readdirSync(dir, { withFileTypes: true, recursive: true })) {
    if (entry.isFile() && /\.(amc|bvh)$/i.test(entry.name)) found.push(path.join(entry.parentPath ?? entry.path, entry.name));
  }
  return found.sort();
}

/**
 * One R–D point of `codec` with `settings` (`{ name: value }`) over `clips`, from the CLI.
 * `extraArgs` carries codec resources such as `--db`.
 */
export async function evalPoint({ cli, repoRoot, clips, codec, settings, extraArgs = [] }) {
  const args = ['eval', ...clips, '--codec', codec, '--json', '--clip-metadata', path.join(repoRoot, 'public', 'cmu-clip-metadata.json'), ...extraArgs];
  for (const [k, v] of Object.entries(settings)) args.push('--set', `${k}=${v}`);
  const { result, seconds } = await timed(() => run(cli, args));
  const reports = result.trim().split('\n').map((line) => JSON.parse(line));
  return { point: pooledPoint(reports), reports, seconds };
}

/**
 * The R–D curve of one codec: the default setting first (it also times one pass), then as
 * many knob values as fit `budgetS` (between `minPoints` and `maxPoints`). A failing knob
 * value is noted in `notes` and left out; a failing default setting rejects.
 */
export async function sweepCodec({ cli, repoRoot, clips, info, fixed = {}, extraArgs = [], budgetS = 90, minPoints = 4, maxPoints = 10, log = console.log, notes = [] }) {
  const spec = info.params.find((p) => p.name === info.knob);
  if (!spec) throw new Error(`${info.name}: knob ${info.knob} is not among its parameters`);
  const probe = await evalPoint({ cli, repoRoot, clips, codec: info.name, settings: { ...fixed }, extraArgs });
  const count = Math.max(minPoints, Math.min(maxPoints, Math.floor(budgetS / Math.max(probe.seconds, 1e-3))));
  const values = knobGrid(spec, count).filter((v) => v !== spec.default);
  const rows = [{ value: spec.default, ...probe }];
  for (const value of values) {
    try {
      rows.push({ value, ...(await evalPoint({ cli, repoRoot, clips, codec: info.name, settings: { ...fixed, [info.knob]: value }, extraArgs })) });
    } catch (error) {
      notes.push(`${info.name} ${info.knob}=${value} failed: ${error.message.split('\n').pop()}`);
    }
  }
  log(`  ${info.name}${Object.keys(fixed).length ? ` ${JSON.stringify(fixed)}` : ''}: ${rows.length} points, ${rows.reduce((s, r) => s + r.seconds, 0).toFixed(1)} s`);
  return rows.map((r) => ({ value: r.value, point: r.point, reports: r.reports }));
}

/**
 * Raw-float baselines over `clips`: per compressor the better of the two sample layouts, as
 * one lossless R–D point. Frame rates come from `fpsByClip` (the CLI's reports).
 */
export async function rawBaselines({ wasmDir, clips, outFile, fpsByClip }) {
  await run('cargo', ['bench', '--quiet', '--bench', 'raw_baselines', '--', '--out', outFile, ...clips], { cwd: wasmDir });
  const lines = readFileSync(outFile, 'utf8').trim().split('\n').map((l) => JSON.parse(l));
  const missing = [...new Set(lines.filter((l) => l.error).map((l) => `${l.compressor}: ${l.error}`))];
  const byCompressor = new Map();
  for (const l of lines.filter((l) => !l.error)) {
    const key = `${l.compressor}|${l.layout}`;
    const entry = byCompressor.get(key) ?? { compressor: l.compressor, layout: l.layout, raw: 0, bytes: 0, seconds: 0, frames: 0, clips: 0 };
    entry.raw += l.raw_bytes;
    entry.bytes += l.compressed_bytes;
    entry.seconds += l.frames / (fpsByClip.get(l.clip) ?? 120);
    entry.frames += l.frames;
    entry.clips += 1;
    byCompressor.set(key, entry);
  }
  const best = new Map();
  for (const e of byCompressor.values()) {
    if (!best.has(e.compressor) || e.bytes < best.get(e.compressor).bytes) best.set(e.compressor, e);
  }
  const points = [...best.values()].map((e) => ({
    codec: e.compressor,
    layout: e.layout,
    clips: e.clips,
    frames: e.frames,
    raw_bytes: e.raw,
    payload_bytes: e.bytes,
    cr: e.raw / e.bytes,
    kbps: (e.bytes * 8) / e.seconds / 1000,
    pos_err_mean_cm: 0,
    pos_err_max_cm: 0,
    vtx_err_max_cm: 0,
    vtx_err_p99_cm: 0,
  }));
  return { points, layouts: [...byCompressor.values()], missing };
}

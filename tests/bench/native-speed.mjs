/**
 * Native speed from the criterion bench (wasm/benches/codecs.rs): runs it with its results in
 * `criterionHome` and reads criterion's estimates back (mean time per whole-clip call).
 */
import { existsSync, readdirSync, readFileSync, rmSync } from 'node:fs';
import path from 'node:path';
import { run } from './process.mjs';

/** Runs `cargo bench --bench codecs` and returns per-clip timings in the shape of wasm-speed.js. */
export async function nativeSpeed({ wasmDir, criterionHome, env = {} }) {
  rmSync(criterionHome, { recursive: true, force: true });
  await run('cargo', ['bench', '--quiet', '--bench', 'codecs'], { cwd: wasmDir, env: { ...env, CRITERION_HOME: criterionHome } });
  return readCriterion(criterionHome);
}

/** `<home>/<group>/…/new/{benchmark,estimates}.json` → per clip and codec: µs per call. */
export function readCriterion(home) {
  const found = [];
  const walk = (dir) => {
    for (const entry of readdirSync(dir, { withFileTypes: true })) {
      const full = path.join(dir, entry.name);
      if (!entry.isDirectory()) continue;
      if (entry.name === 'new' && existsSync(path.join(full, 'estimates.json'))) {
        const bench = JSON.parse(readFileSync(path.join(full, 'benchmark.json'), 'utf8'));
        const estimates = JSON.parse(readFileSync(path.join(full, 'estimates.json'), 'utf8'));
        found.push({ bench, us: estimates.mean.point_estimate / 1000 });
      } else walk(full);
    }
  };
  if (existsSync(home)) walk(home);
  const byClip = new Map();
  for (const { bench, us } of found) {
    const clip = bench.group_id;
    const entry = byClip.get(clip) ?? { frames: bench.throughput?.Elements ?? 0, copy_us: null, codecs: new Map() };
    if (bench.function_id === 'reference' || bench.function_id?.startsWith('reference')) entry.copy_us = us;
    else {
      const codec = bench.value_str;
      const c = entry.codecs.get(codec) ?? {};
      c[`${bench.function_id}_us`] = us;
      entry.codecs.set(codec, c);
    }
    byClip.set(clip, entry);
  }
  const timings = [];
  for (const [clip, e] of byClip) {
    for (const [codec, c] of e.codecs) {
      if (c.encode_us != null && c.decode_us != null) {
        timings.push({ codec, clip, frames: e.frames, encode_us: c.encode_us, decode_us: c.decode_us, copy_us: e.copy_us });
      }
    }
  }
  return { timings, skipped: [] };
}

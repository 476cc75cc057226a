/**
 * WASM speed in Node: instantiates a wasm-bindgen build (wasm/pkg or the SIMD flavour) with
 * `initSync` and runs the measurement shared with the browser page (web/src/bench/wasm-speed.js).
 * Run alone: `[MOCAP_BENCH_DB=db.mpdb] node tests/bench/wasm-node.mjs [pkgDir]` prints JSON.
 */
import { readFileSync } from 'node:fs';
import path from 'node:path';
import { fileURLToPath, pathToFileURL } from 'node:url';
import { SPEED_CLIPS, measureWasmSpeed } from '../../web/src/bench/wasm-speed.js';
import { resolveDataDir } from '../../web/server/mocap-data-dir.mjs';

const repoRoot = path.resolve(path.dirname(fileURLToPath(import.meta.url)), '..', '..');

/** `databaseFile`: a primitive database for the `primitives` codec (skipped without one). */
export async function wasmNodeSpeed({ pkgDir, dataDir, minMs = 300, databaseFile = undefined }) {
  const wasm = await import(pathToFileURL(path.join(pkgDir, 'mocap_codec.js')).href);
  wasm.initSync({ module: readFileSync(path.join(pkgDir, 'mocap_codec_bg.wasm')) });
  const clips = SPEED_CLIPS.map((c) => ({
    name: c.name,
    fps: c.fps,
    asf: readFileSync(path.join(dataDir, c.asf), 'utf8'),
    amc: readFileSync(path.join(dataDir, c.amc), 'utf8'),
  }));
  const database = databaseFile === undefined ? undefined : readFileSync(databaseFile);
  return measureWasmSpeed(wasm, clips, () => performance.now(), minMs, database);
}

if (process.argv[1] === fileURLToPath(import.meta.url)) {
  const pkgDir = path.resolve(process.argv[2] ?? path.join(repoRoot, 'wasm', 'pkg'));
  const dataDir = resolveDataDir(repoRoot).dir;
  console.log(JSON.stringify(await wasmNodeSpeed({ pkgDir, dataDir, databaseFile: process.env.MOCAP_BENCH_DB })));
}

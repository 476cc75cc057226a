#!/usr/bin/env node
/**
 * `npm run bench`: builds what it needs, measures every registered codec (R–D against the
 * baselines, native / WASM-in-Node / WASM-in-Chromium speed with and without SIMD, scaling to
 * 100 k frames) and writes bench-results/latest.{json,md,html}. Options:
 *   --data DIR     also sweep the clips of DIR (repeatable)
 *   --skip STEP    skip a step: build, primitives-db, rd, native, scaling, wasm-node,
 *                  wasm-node-simd, chromium (repeatable)
 *   --clips REGEX  R–D on only the clips whose path (relative to its data folder) matches, e.g.
 *                  a quick check: --clips '02_01|61_06|01_01' --skip build --skip native …
 *   --out DIR      write the report there instead of bench-results/ (e.g. for a quick check)
 */
import { mkdirSync, readFileSync, writeFileSync, existsSync } from 'node:fs';
import os from 'node:os';
import path from 'node:path';
import { fileURLToPath } from 'node:url';
import { clipFiles, rawBaselines, sweepCodec } from './rd.mjs';
import { nativeSpeed } from './native-speed.mjs';
import { wasmNodeSpeed } from './wasm-node.mjs';
import { run, timed } from './process.mjs';
import { compareAtErrorLevels, realTimeCharacters } from './summary.mjs';
import { ACL_EXTRAPOLATE, ACL_SUBSETS, MEAN_ERROR_LEVELS_CM, aclCoverageNotes, aclCurve, compareWithAcl, loadAclAnchor, subsetPoints } from './acl.mjs';
import { writeMarkdown } from './report-md.mjs';
import { writePlotPage } from './plot-html.mjs';
import { resolveDataDir } from '../../web/server/mocap-data-dir.mjs';

const repoRoot = path.resolve(path.dirname(fileURLToPath(import.meta.url)), '..', '..');
const wasmDir = path.join(repoRoot, 'wasm');
const cli = path.join(wasmDir, 'target', 'release', 'mocap-codec');
const dataDir = resolveDataDir(repoRoot).dir;
/** Training clips for the primitive database (the thesis trains on 02_02, 61_04, 94_01). */
const PRIMITIVE_TRAINING = ['asf-amc/02/02_02.amc', 'asf-amc/61/61_04.amc'];

const args = process.argv.slice(2);
const option = (name) => args.flatMap((a, i) => (a === name && args[i + 1] ? [args[i + 1]] : []));
const skip = new Set(option('--skip'));
const outDir = path.resolve(option('--out').at(-1) ?? path.join(repoRoot, 'bench-results'));
const tmpDir = path.join(outDir, 'tmp');
const notes = [];
const stepSeconds = {};
const log = (message) => console.log(`[bench] ${message}`);

async function step(name, work) {
  if (skip.has(name)) {
    notes.push(`step ${name} skipped (--skip)`);
    return null;
  }
  log(`${name}…`);
  try {
    const { result, seconds } = await timed(work);
    stepSeconds[name] = Number(seconds.toFixed(1));
    log(`${name} done in ${seconds.toFixed(1)} s`);
    return result;
  } catch (error) {
    notes.push(`step ${name} failed: ${error.message}`);
    log(`${name} FAILED: ${error.message}`);
    return null;
  }
}

async function machine() {
  const version = async (cmd, a) => (await run(cmd, a).catch(() => 'unknown')).trim().split('\n')[0];
  return {
    cpu: os.cpus()[0]?.model ?? 'unknown',
    cores: os.cpus().length,
    memory_gb: Number((os.totalmem() / 2 ** 30).toFixed(1)),
    os: `${os.type()} ${os.release()} ${os.arch()}`,
    node: process.version,
    rustc: await version('rustc', ['--version']),
    chromium: await version('/usr/bin/chromium', ['--version']),
    load_average_at_start: os.loadavg().map((l) => Number(l.toFixed(2))),
  };
}

async function commit() {
  const env = { GIT_OPTIONAL_LOCKS: '0' };
  const head = (await run('git', ['rev-parse', 'HEAD'], { cwd: repoRoot, env }).catch(() => 'unknown')).trim();
  const changed = (await run('git', ['status', '--porcelain', '--untracked-files=no'], { cwd: repoRoot, env }).catch(() => ''))
    .split('\n')
    .filter(Boolean).length;
  return changed > 0 ? `${head} (+${changed} uncommitted changes)` : head;
}

/** Codec descriptions from the registry, via the WASM build (the same crate as the CLI). */
async function codecList() {
  const pkg = path.join(wasmDir, 'pkg');
  const wasm = await import(path.join(pkg, 'mocap_codec.js'));
  wasm.initSync({ module: readFileSync(path.join(pkg, 'mocap_codec_bg.wasm')) });
  return JSON.parse(wasm.codecList());
}

/** Builds the primitive database if the CLI can; resolves to `--db` arguments or null. */
async function primitiveDatabase() {
  const file = path.join(tmpDir, 'primitives.db');
  const train = PRIMITIVE_TRAINING.map((c) => path.join(dataDir, c));
  const metadata = ['--clip-metadata', path.join(repoRoot, 'public', 'cmu-clip-metadata.json')];
  try {
    await run(cli, ['db', 'build', '--train', ...train, ...metadata, '-o', file]).catch(() =>
      run(cli, ['db', 'build', '--train', ...train, '-o', file]),
    );
    return existsSync(file) ? { args: ['--db', file], file } : null;
  } catch (error) {
    notes.push(`primitives: database could not be built (\`mocap-codec db build\`: ${error.message.split('\n')[0]}); primitives skipped`);
    return null;
  }
}

/** Per-clip timings → one speed row (µs/frame over all clips). */
function speedRow(codec, runtime, simd, timings) {
  const sum = (f) => timings.reduce((s, t) => s + f(t), 0);
  const frames = sum((t) => t.frames);
  const copy = sum((t) => t.copy_us ?? 0);
  const decodePerFrame = sum((t) => t.decode_us) / frames;
  return {
    codec,
    runtime,
    simd,
    clips: timings.map((t) => t.clip),
    frames,
    encode_us_per_frame: sum((t) => t.encode_us) / frames,
    decode_us_per_frame: decodePerFrame,
    copy_us_per_frame: copy / frames,
    reference_ratio: copy > 0 ? sum((t) => t.decode_us) / copy : null,
    encode_reference_ratio: copy > 0 ? sum((t) => t.encode_us) / copy : null,
    realtime_characters_120fps: realTimeCharacters(decodePerFrame, 120),
  };
}

function speedRows(measured, runtime, simd) {
  if (!measured) return [];
  for (const s of measured.skipped ?? []) notes.push(`${runtime}${simd ? ' simd' : ''}: ${s.codec} skipped: ${s.reason}`);
  const byCodec = new Map();
  for (const t of measured.timings) byCodec.set(t.codec, [...(byCodec.get(t.codec) ?? []), t]);
  return [...byCodec].map(([codec, timings]) => speedRow(codec, runtime, simd, timings));
}

const started = Date.now();
mkdirSync(tmpDir, { recursive: true });
const env = { MOCAP_DATA_DIR: dataDir };

await step('build', async () => {
  await run('cargo', ['build', '--release', '--quiet'], { cwd: wasmDir });
  await run('bash', [path.join(wasmDir, 'build-wasm.sh')]);
  await run('bash', [path.join(repoRoot, 'tests', 'bench', 'build-wasm-simd.sh')]);
  await run('cargo', ['bench', '--no-run', '--quiet', '--bench', 'codecs', '--bench', 'scaling', '--bench', 'raw_baselines'], { cwd: wasmDir });
});
const codecs = await codecList();
log(`codecs registered: ${codecs.map((c) => c.name).join(', ')}`);
const clipPattern = option('--clips').length ? new RegExp(option('--clips').join('|')) : null;
const clips = [dataDir, ...option('--data')].flatMap((dir) => clipFiles(dir).filter((f) => !clipPattern || clipPattern.test(path.relative(dir, f))));
if (clipPattern) notes.push(`R–D on the ${clips.length} clips matching --clips ${clipPattern.source} only`);
const aclAnchor = loadAclAnchor();
notes.push(...aclCoverageNotes(clips, aclAnchor));
log(`R–D clips: ${clips.length}`);

const db = codecs.some((c) => c.name === 'primitives') ? await step('primitives-db', primitiveDatabase) : null;
if (db) env.MOCAP_BENCH_DB = db.file;
const rd = [];
const baselinesInfo = {};
await step('rd', async () => {
  const fpsByClip = new Map();
  const curve = (name, baseline, info, rows, fixed = {}) => {
    for (const r of rows) {
      for (const rep of r.reports) fpsByClip.set(rep.clip, rep.fps);
      rd.push({ codec: name, registry_codec: info.name, baseline, knob: info.knob, value: r.value, settings: { ...fixed, [info.knob]: r.value }, ...r.point, subsets: subsetPoints(r.reports, clips, aclAnchor) });
    }
  };
  for (const info of codecs) {
    if (info.name === 'primitives' && !db) continue;
    const extraArgs = info.name === 'primitives' ? db.args : [];
    const sweep = async (name, baseline, fixed = {}) => {
      try {
        curve(name, baseline, info, await sweepCodec({ cli, repoRoot, clips, info, fixed, extraArgs, log, notes }), fixed);
      } catch (error) {
        notes.push(`${name}: R–D skipped, its default setting failed: ${error.message.split('\n').pop()}`);
        log(`  ${name} FAILED`);
      }
    };
    await sweep(info.name, info.name === 'lossless');
    const weights = info.params.find((p) => p.name === 'weights');
    if (weights?.choices?.includes('uniform') && weights.default !== 'uniform') {
      await sweep(`${info.name} weights=uniform`, true, { weights: 'uniform' });
    }
  }
  if (db) baselinesInfo.primitive_training = PRIMITIVE_TRAINING;
  const raw = await rawBaselines({ wasmDir, clips, outFile: path.join(tmpDir, 'raw-baselines.jsonl'), fpsByClip });
  for (const m of raw.missing) notes.push(`baseline ${m}`);
  baselinesInfo.raw_layouts = raw.layouts;
  for (const p of raw.points) rd.push({ baseline: true, knob: null, value: null, registry_codec: null, ...p });
});

const speed = [];
const nativeTimings = await step('native', () => nativeSpeed({ wasmDir, criterionHome: path.join(tmpDir, 'criterion'), env }));
speed.push(...speedRows(nativeTimings, 'native', true));
for (const c of nativeTimings ? codecs : []) {
  if (!speed.some((s) => s.codec === c.name)) notes.push(`native: ${c.name} not measured (criterion skipped it: see \`cargo bench --bench codecs\`)`);
}
const scaling = await step('scaling', async () => {
  const file = path.join(tmpDir, 'scaling.json');
  await run('cargo', ['bench', '--quiet', '--bench', 'scaling', '--', '--out', file], { cwd: wasmDir, env });
  return JSON.parse(readFileSync(file, 'utf8'));
});
for (const note of scaling?.notes ?? []) notes.push(`scaling: ${note}`);
for (const [flavour, simd] of [['', false], ['simd', true]]) {
  const pkgDir = path.join(wasmDir, 'pkg', flavour);
  speed.push(...speedRows(await step(`wasm-node${simd ? '-simd' : ''}`, () => wasmNodeSpeed({ pkgDir, dataDir, databaseFile: db?.file })), 'wasm-node', simd));
}
let chromiumAgent = null;
await step('chromium', async () => {
  await run(path.join(repoRoot, 'node_modules', '.bin', 'playwright'), ['test', '--config', 'tests/bench/chromium/playwright.bench.config.ts'], {
    cwd: repoRoot,
    env: { ...env, BENCH_OUT_DIR: tmpDir },
  });
  for (const [flavour, simd] of [['baseline', false], ['simd', true]]) {
    const result = JSON.parse(readFileSync(path.join(tmpDir, `wasm-chromium-${flavour}.json`), 'utf8'));
    chromiumAgent = result.userAgent;
    speed.push(...speedRows(result, 'wasm-chromium', simd));
  }
});

const curves = {};
for (const p of rd) (curves[p.codec] ??= { baseline: p.baseline, points: [] }).points.push(p);
/** Per ACL subset, every non-baseline curve's points pooled over that subset's clips. */
const curvesBySubset = {};
for (const s of ACL_SUBSETS) {
  for (const p of rd.filter((x) => !x.baseline && x.subsets?.[s])) ((curvesBySubset[s] ??= {})[p.codec] ??= []).push(p.subsets[s]);
}
const report = {
  machine: { ...(await machine()), chromium_user_agent: chromiumAgent },
  commit: await commit(),
  date: new Date().toISOString(),
  duration_s: Math.round((Date.now() - started) / 1000),
  step_seconds: stepSeconds,
  codecs: codecs.map((c) => ({ name: c.name, knob: c.knob, description: c.description, capabilities: c.capabilities })),
  data: { dirs: [dataDir, ...option('--data')], clips: clips.map((c) => path.relative(dataDir, c)) },
  rd,
  speed,
  summary: {
    at_error_levels: compareAtErrorLevels(curves),
    at_mean_error_levels: compareAtErrorLevels(curves, undefined, (p) => p.pos_err_mean_cm),
    interpolation: 'log(kbps) linear in log(max joint error) between neighbouring Pareto-front points',
    vs_acl_levels_cm: MEAN_ERROR_LEVELS_CM,
    vs_acl: compareWithAcl(curvesBySubset, aclAnchor, { levels: MEAN_ERROR_LEVELS_CM, extrapolate: ACL_EXTRAPOLATE }),
    vs_acl_interpolation: `per subset, log(CR) and log(worst error) linear in log(frame-weighted mean joint error) between neighbouring points: the codec's Pareto front (blank outside its range) and ACL's rows (extended along the end segment by at most ${ACL_EXTRAPOLATE}× in mean error, marked extrapolated; blank beyond)`,
  },
  acl: {
    source: aclAnchor.source,
    ...aclAnchor.acl,
    extrapolate: ACL_EXTRAPOLATE,
    curves: Object.fromEntries(ACL_SUBSETS.map((s) => [s, aclCurve(s, aclAnchor)])),
  },
  baselines: baselinesInfo,
  scaling,
  notes,
};
writeFileSync(path.join(outDir, 'latest.json'), `${JSON.stringify(report, null, 1)}\n`);
writeFileSync(path.join(outDir, 'latest.md'), writeMarkdown(report));
writeFileSync(path.join(outDir, 'latest.html'), writePlotPage(report, repoRoot));
log(`wrote ${path.relative(repoRoot, outDir) || '.'}/latest.{json,md,html} in ${report.duration_s} s`);
if (notes.length) log(`notes:\n  ${notes.join('\n  ')}`);

/**
 * Writes a self-contained site folder (web/deploy/DEPLOY.md): the app built with relative
 * URLs, the listed protocols, only the clips they (or the builder) name as `lossless`
 * streams, and each `primitives` protocol's database built here with the CLI, so no
 * participant's browser parses text clips or trains anything.
 */
import { execFile } from 'node:child_process';
import { createHash } from 'node:crypto';
import { existsSync } from 'node:fs';
import { copyFile, mkdir, readFile, readdir, rename, rm, stat, writeFile } from 'node:fs/promises';
import path from 'node:path';
import { promisify } from 'node:util';
import { build } from 'vite';
import { THESIS_TRAINING_CLIPS } from '../src/codec/primitive-database.ts';
import type { ClipMetadataFile } from '../src/library/clip-metadata.ts';
import type { LibraryIndex, LibraryIndexEntry } from '../src/library/library-index.ts';
import { SITE_KIND, type SiteManifest, type SiteProtocol } from '../src/site/site-manifest.ts';
import type { Protocol } from '../src/study/protocol.ts';
import { buildClipIndex } from '../server/clip-index.ts';
import { readProtocolFile, siteEntry } from '../server/protocol-files.ts';

const run = promisify(execFile);

export interface BuildOptions {
  repoRoot: string;
  /** The folder to write; refused when it holds anything but an earlier site build. */
  out: string;
  /** `test` adds the automation hook (as `vite build --mode test`) and allows test protocols. */
  mode: 'production' | 'test';
  protocolFiles: string[];
  /** More clips to ship (data-folder paths such as `asf-amc/02/02_01.amc`), e.g. for the playground. */
  clips?: string[];
  receiver?: SiteManifest['receiver'];
  /** Where the clips are read from. */
  dataDir: string | null;
  log?: (line: string) => void;
}

export interface SiteSummary {
  out: string;
  manifest: SiteManifest;
  clips: number;
  /** Every file of the folder. */
  totalBytes: number;
  /** Per protocol: what the page downloads before its first trial (app, codec, protocol, clips, database). */
  beforeFirstTrial: Record<string, number>;
}

/**
 * Builds into `<out>.building` and moves it to `out` only when complete, so a failed build
 * never leaves a half-written folder behind (nor destroys the previous one).
 */
export async function buildSite(options: BuildOptions): Promise<SiteSummary> {
  await checkOutDir(options.out);
  const staging = `${options.out.replace(/[\\/]+$/, '')}.building`;
  await rm(staging, { recursive: true, force: true });
  try {
    const summary = await buildInto({ ...options, out: staging });
    await rm(options.out, { recursive: true, force: true });
    await rename(staging, options.out);
    return { ...summary, out: options.out };
  } catch (error) {
    await rm(staging, { recursive: true, force: true });
    throw error;
  }
}

async function buildInto(options: BuildOptions): Promise<SiteSummary> {
  const log = options.log ?? (() => undefined);
  const { repoRoot, out } = options;
  const protocols = await readProtocols(options);
  const metadataFile = path.join(repoRoot, 'public', 'cmu-clip-metadata.json');
  const wanted = new Set(options.clips ?? []);
  // The training clips stay behind: the database is built here, from the data folder.
  for (const { protocol } of protocols) for (const clip of protocol.stimuli.clips) wanted.add(clip.file);
  const needsData = wanted.size > 0 || protocols.some(({ protocol }) => trainingClips(protocol) !== null);
  if (needsData && options.dataDir === null) throw new Error('build: the protocols need clips, but there is no data folder (set MOCAP_DATA_DIR)');

  await mkdir(out, { recursive: true });
  log('building the codec (native CLI and WASM)…');
  const cli = await buildCodec(repoRoot);
  log(`building the app (vite, mode ${options.mode})…`);
  await viteBuild(repoRoot, out, options.mode);

  const index = await writeClips(options.dataDir, [...wanted], metadataFile, cli, out, log);
  const entries: SiteProtocol[] = [];
  await mkdir(path.join(out, 'protocols'), { recursive: true });
  for (const { file, protocol } of protocols) {
    const entry = siteEntry(file);
    await writeFile(path.join(out, entry.file), await readFile(file.path));
    const training = trainingClips(protocol);
    if (training !== null) entry.database = await writeDatabase(options.dataDir!, training, metadataFile, cli, out, log);
    entries.push(entry);
  }
  const wasm = (await readdir(path.join(out, 'assets'))).find((name) => name.endsWith('.wasm'));
  const manifest: SiteManifest = {
    kind: SITE_KIND,
    version: 1,
    mode: options.mode,
    receiver: options.receiver ?? 'protocol',
    protocols: entries,
    ...(wasm === undefined ? {} : { codec: { file: `assets/${wasm}`, bytes: (await stat(path.join(out, 'assets', wasm))).size } }),
  };
  await writeFile(path.join(out, 'site.json'), `${JSON.stringify(manifest, null, 1)}\n`);

  const files = await filesBelow(out);
  const sizeOf = (relative: string) => files.get(relative) ?? 0;
  // The app and codec: every script, style and module of the folder (the playground's chunks are small beside three.js and the WASM).
  const appBytes = [...files].filter(([name]) => /^(index\.html|site\.json|assets\/)/.test(name)).reduce((sum, [, bytes]) => sum + bytes, 0);
  const beforeFirstTrial = Object.fromEntries(entries.map((entry, i) => {
    const clipBytes = protocols[i].protocol.stimuli.clips
      .map((c) => index.clips.find((e) => e.id === c.file)!.stream!.bytes)
      .reduce((a, b) => a + b, 0);
    return [entry.id, appBytes + sizeOf(entry.file) + sizeOf('mocap-data/index.json') + clipBytes + (entry.database?.bytes ?? 0)];
  }));
  return { out, manifest, clips: index.clips.length, totalBytes: [...files.values()].reduce((a, b) => a + b, 0), beforeFirstTrial };
}

/**
 * `vite build` with NODE_ENV=production whatever the calling process set (the TypeScript runner
 * and Vitest set it to development/test, which would make `import.meta.env.DEV` true and put
 * the automation hook into a production build).
 */
async function viteBuild(repoRoot: string, out: string, mode: BuildOptions['mode']): Promise<void> {
  const before = process.env.NODE_ENV;
  process.env.NODE_ENV = 'production';
  try {
    await build({ configFile: path.join(repoRoot, 'web', 'vite.config.ts'), mode, logLevel: 'warn', build: { outDir: out, emptyOutDir: true } });
  } finally {
    if (before === undefined) delete process.env.NODE_ENV;
    else process.env.NODE_ENV = before;
  }
}

/** The listed protocols, each valid; test protocols only in test builds; ids unique. */
async function readProtocols(options: BuildOptions) {
  const testDir = path.join(options.repoRoot, 'study-protocols', 'test') + path.sep;
  const read = await Promise.all(options.protocolFiles.map(async (given) => {
    const resolved = path.resolve(given);
    if (!existsSync(resolved)) throw new Error(`build: protocol file ${given} does not exist`);
    const file = await readProtocolFile(resolved);
    if (file.problems !== null) throw new Error(`build: ${file.problems}`);
    if (options.mode !== 'test' && resolved.startsWith(testDir)) throw new Error(`build: ${given} is a test protocol; build it with --mode test`);
    return { file, protocol: file.protocol! };
  }));
  const seen = new Set<string>();
  for (const { file } of read) {
    if (seen.has(file.id)) throw new Error(`build: two protocols have the id "${file.id}"`);
    seen.add(file.id);
  }
  return read;
}

/** The training clips of the protocol's primitive database, or null when its codec needs none. */
function trainingClips(protocol: Protocol): string[] | null {
  const { codec, primitiveDatabase } = protocol.stimuli;
  if (codec !== 'primitives' && primitiveDatabase === undefined) return null;
  return primitiveDatabase?.training ?? THESIS_TRAINING_CLIPS;
}

/** Only a missing or empty folder, or an earlier build (it has a site.json), is written over. */
async function checkOutDir(out: string): Promise<void> {
  if (!existsSync(out)) return;
  if (!(await stat(out)).isDirectory()) throw new Error(`build: --out ${out} is not a folder`);
  const names = await readdir(out);
  if (names.length > 0 && !names.includes('site.json')) {
    throw new Error(`build: --out ${out} is not empty and holds no earlier build (no site.json); choose an empty folder`);
  }
}

async function buildCodec(repoRoot: string): Promise<string> {
  const wasmDir = path.join(repoRoot, 'wasm');
  await run('cargo', ['build', '--release', '--quiet', '--bin', 'mocap-codec'], { cwd: wasmDir, maxBuffer: 1 << 26 });
  await run('bash', [path.join(wasmDir, 'build-wasm.sh')], { cwd: repoRoot, maxBuffer: 1 << 26 });
  return path.join(wasmDir, 'target', 'release', 'mocap-codec');
}

async function cliRun(cli: string, args: string[]): Promise<void> {
  try {
    await run(cli, args, { maxBuffer: 1 << 26 });
  } catch (error) {
    const stderr = (error as { stderr?: string }).stderr?.trim();
    throw new Error(`mocap-codec ${args[0]} failed: ${stderr || (error instanceof Error ? error.message : String(error))}`);
  }
}

/** Each clip as a lossless stream under mocap-data/clips/, and the index that lists them. */
async function writeClips(
  dataDir: string | null,
  wanted: string[],
  metadataFile: string,
  cli: string,
  out: string,
  log: (line: string) => void,
): Promise<LibraryIndex> {
  const clips: LibraryIndexEntry[] = [];
  if (dataDir !== null && wanted.length > 0) {
    const metadata = JSON.parse(await readFile(metadataFile, 'utf8')) as ClipMetadataFile;
    const listed = await buildClipIndex(dataDir, metadata);
    for (const id of wanted.sort()) {
      const entry = listed.clips.find((c) => c.id === id);
      if (entry === undefined) throw new Error(`build: clip ${id} is not in the data folder ${dataDir}${listed.problems ? ` (${listed.problems.join('; ')})` : ''}`);
      const file = `clips/${id.replace(/\.(amc|bvh)$/i, '')}.mcs`;
      const target = path.join(out, 'mocap-data', file);
      await mkdir(path.dirname(target), { recursive: true });
      await cliRun(cli, ['encode', path.join(dataDir, id), '--clip-metadata', metadataFile, '--codec', 'lossless', '-o', target]);
      const bytes = (await stat(target)).size;
      log(`clip ${id}: ${(bytes / 1024).toFixed(0)} KiB`);
      clips.push({ ...entry, stream: { file, bytes } });
    }
  }
  const index: LibraryIndex = { folder: null, clips };
  if (clips.length > 0) {
    await mkdir(path.join(out, 'mocap-data'), { recursive: true });
    await writeFile(path.join(out, 'mocap-data', 'index.json'), `${JSON.stringify(index, null, 1)}\n`);
  }
  return index;
}

async function writeDatabase(
  dataDir: string,
  training: string[],
  metadataFile: string,
  cli: string,
  out: string,
  log: (line: string) => void,
): Promise<NonNullable<SiteProtocol['database']>> {
  const scratch = path.join(out, 'primitive-db', '.building.mpdb');
  await mkdir(path.dirname(scratch), { recursive: true });
  await cliRun(cli, ['db', 'build', '--train', ...training.map((c) => path.join(dataDir, c)), '--clip-metadata', metadataFile, '-o', scratch]);
  const bytes = await readFile(scratch);
  const sha256 = createHash('sha256').update(bytes).digest('hex');
  const file = `primitive-db/${sha256}.mpdb`;
  await copyFile(scratch, path.join(out, file));
  await rm(scratch);
  log(`primitive database on ${training.join(' + ')}: ${(bytes.length / 1024).toFixed(0)} KiB, sha256 ${sha256.slice(0, 12)}…`);
  return { file, sha256, bytes: bytes.length, training };
}

/** Sizes of every file below `root`, by `/`-separated relative path. */
async function filesBelow(root: string): Promise<Map<string, number>> {
  const sizes = new Map<string, number>();
  for (const entry of await readdir(root, { recursive: true, withFileTypes: true })) {
    if (!entry.isFile()) continue;
    const full = path.join(entry.parentPath, entry.name);
    sizes.set(path.relative(root, full).split(path.sep).join('/'), (await stat(full)).size);
  }
  return sizes;
}

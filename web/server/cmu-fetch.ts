/**
 * Fetches the CMU clips the project uses into a data folder laid out like ../shared/mocap
 * (`asf-amc/SS/SS.asf`, `asf-amc/SS/SS_TT.amc`, `bvh/NAME.bvh`), for `npm run data -- fetch`
 * and the playground's "Get the CMU sample clips".
 *
 * Nothing unverified is ever in place: each file downloads into `NAME.part` (resumed with an
 * HTTP Range request when a previous run stopped), is parsed and compared with the frame and
 * joint counts of public/cmu-clip-metadata.json, and only then renamed to its real name.
 * CMU's own files are checked by parsing, not by checksum, because the copies the table was
 * made from differ from CMU's in line endings; the BVH conversions come byte-exact from
 * pinned GitHub commits, so they are also checked by MD5.
 */
import { createHash } from 'node:crypto';
import { mkdir, open, readFile, rename, rm, stat, writeFile } from 'node:fs/promises';
import path from 'node:path';
import type { ClipMetadataFile } from '../src/library/clip-metadata.ts';

/** CMU Graphics Lab Motion Capture Database: `subjects/SS/SS.asf`, `subjects/SS/SS_TT.amc`. */
export const CMU_BASE_URL = 'http://mocap.cs.cmu.edu/';
/** Where the BVH conversions' `source` entries are: `<repo>/<commit>/<path>` below this. */
export const GITHUB_RAW_BASE_URL = 'https://raw.githubusercontent.com/';

/** CMU's usage terms and acknowledgement (../shared/mocap/MANIFEST.md), shown once per fetch. */
export const CMU_TERMS = [
  'The clips come from the CMU Graphics Lab Motion Capture Database, http://mocap.cs.cmu.edu.',
  'They are free for use in research and commercial projects worldwide (CMU asks that the data not be resold directly; see mocap.cs.cmu.edu for the current wording).',
  'If you publish results obtained using this data, CMU would appreciate the citation sent to jkh+mocap@cs.cmu.edu and this acknowledgement:',
  '  "The data used in this project was obtained from mocap.cs.cmu.edu. The database was created with funding from NSF EIA-0196217."',
].join('\n');

export interface Mirrors {
  /** Base URL in CMU's layout (`subjects/SS/…`). */
  cmu: string;
  /** Base URL in raw.githubusercontent.com's layout (`<repo>/<commit>/<path>`). */
  github: string;
}

/** `MOCAP_CMU_MIRROR` / `MOCAP_BVH_MIRROR` replace the real sites (tests serve a local copy). */
export function mirrorsFromEnv(env: NodeJS.ProcessEnv = process.env): Mirrors {
  return { cmu: env.MOCAP_CMU_MIRROR || CMU_BASE_URL, github: env.MOCAP_BVH_MIRROR || GITHUB_RAW_BASE_URL };
}

/** What a downloaded file must parse to; absent fields are not checked. */
export interface Expectation {
  frames?: number;
  joints?: number;
  boneLengthSum?: number;
  md5?: string;
}

export interface PlannedFile {
  /** Path in the data folder, `/`-separated. */
  file: string;
  url: string;
  kind: 'asf' | 'amc' | 'bvh';
  expect: Expectation;
  /** An AMC's skeleton (planned before it): its joints and DOF counts check the AMC. */
  skeleton?: string;
}

/**
 * The files to fetch for `names` (none: every clip of the table). A name is a table key
 * (`asf-amc/02/02_01.amc`, `bvh/94_01.bvh`) or a CMU trial `SS_TT`; an AMC brings its
 * subject's ASF, listed first.
 */
export function planFetch(table: ClipMetadataFile, names: readonly string[], mirrors: Mirrors): PlannedFile[] {
  const keys = names.length === 0 ? Object.keys(table.clips) : names.map((name) => clipKey(table, name));
  const planned = new Map<string, PlannedFile>();
  for (const key of keys) {
    if (key.startsWith('bvh/')) {
      const source = table.clips[key]?.source;
      if (source === undefined) throw new Error(`${key}: CMU's site has no BVH files and public/cmu-clip-metadata.json names no source for this one`);
      const { frames, joints } = table.clips[key];
      planned.set(key, { file: key, url: joinUrl(mirrors.github, `${source.repo}/${source.commit}/${source.path}`), kind: 'bvh', expect: { frames, joints, md5: source.md5 } });
      continue;
    }
    const [, subject, trial] = key.split('/');
    const asf = `asf-amc/${subject}/${subject}.asf`;
    if (!planned.has(asf)) {
      const skeleton = table.skeletons?.[asf];
      planned.set(asf, { file: asf, url: cmuUrl(mirrors, subject, `${subject}.asf`), kind: 'asf', expect: { joints: skeleton?.joints, boneLengthSum: skeleton?.boneLengthSum } });
    }
    const entry = table.clips[key];
    planned.set(key, { file: key, url: cmuUrl(mirrors, subject, trial), kind: 'amc', expect: { frames: entry?.frames, joints: entry?.joints }, skeleton: asf });
  }
  return [...planned.values()];
}

function clipKey(table: ClipMetadataFile, name: string): string {
  if (table.clips[name] !== undefined || /^bvh\/[^/]+\.bvh$/.test(name)) return name;
  const trial = /^(\d+)_(\d+)$/.exec(name) ?? /^asf-amc\/(\d+)\/\1_(\d+)\.amc$/.exec(name);
  if (trial !== null) return `asf-amc/${trial[1]}/${trial[1]}_${trial[2]}.amc`;
  throw new Error(`${name}: not a clip of public/cmu-clip-metadata.json nor a CMU trial like 02_01`);
}

function cmuUrl(mirrors: Mirrors, subject: string, file: string): string {
  return joinUrl(mirrors.cmu, `subjects/${subject}/${file}`);
}

function joinUrl(base: string, relative: string): string {
  return new URL(relative.split('/').map(encodeURIComponent).join('/'), base.endsWith('/') ? base : `${base}/`).href;
}

export type FetchEvent =
  | { kind: 'start'; dir: string; files: number }
  | { kind: 'progress'; file: string; index: number; received: number; total: number | null; bytesSoFar: number }
  | { kind: 'file'; file: string; index: number; state: 'present' | 'fetched' | 'failed'; bytes: number; message?: string };

export interface FetchSummary {
  dir: string;
  fetched: string[];
  present: string[];
  failed: Array<{ file: string; message: string }>;
  /** Bytes downloaded by this run (resumed parts count what was left). */
  bytes: number;
  seconds: number;
}

/**
 * Fetches `plan` into `dir`, file by file; a failure is reported and the rest go on (an AMC
 * whose skeleton failed is skipped). Files already in place are re-checked, not re-fetched.
 */
export async function fetchInto(dir: string, plan: readonly PlannedFile[], onEvent: (event: FetchEvent) => void = () => {}): Promise<FetchSummary> {
  const started = Date.now();
  const summary: FetchSummary = { dir, fetched: [], present: [], failed: [], bytes: 0, seconds: 0 };
  const skeletons = new Map<string, AsfFacts>();
  const checked = new Map<string, FileFacts>();
  onEvent({ kind: 'start', dir, files: plan.length });
  for (const [index, item] of plan.entries()) {
    const target = path.join(dir, ...item.file.split('/'));
    let bytes = 0;
    try {
      const skeleton = item.skeleton === undefined ? undefined : skeletons.get(item.skeleton);
      if (item.skeleton !== undefined && skeleton === undefined) throw new Error(`${item.file}: skipped, its skeleton ${item.skeleton} was not fetched`);
      const check = (text: Buffer) => {
        const { asf, file } = verify(item, text, skeleton);
        if (asf !== undefined) skeletons.set(item.file, asf);
        checked.set(item.file, file);
      };
      const existing = await readIfPresent(target);
      if (existing !== undefined) {
        try {
          check(existing);
          summary.present.push(item.file);
          onEvent({ kind: 'file', file: item.file, index, state: 'present', bytes: existing.length });
          continue;
        } catch {
          // A file that no longer passes (edited, or from another source) is not used: fetch it afresh.
          await rm(target);
        }
      }
      await mkdir(path.dirname(target), { recursive: true });
      bytes = await download(item, `${target}.part`, (received, total) => {
        onEvent({ kind: 'progress', file: item.file, index, received, total, bytesSoFar: summary.bytes + received });
      });
      summary.bytes += bytes;
      const text = await readFile(`${target}.part`);
      try {
        check(text);
      } catch (error) {
        await rm(`${target}.part`, { force: true });
        throw error;
      }
      await rename(`${target}.part`, target);
      summary.fetched.push(item.file);
      onEvent({ kind: 'file', file: item.file, index, state: 'fetched', bytes: text.length });
    } catch (error) {
      const message = error instanceof Error ? error.message : String(error);
      summary.failed.push({ file: item.file, message });
      onEvent({ kind: 'file', file: item.file, index, state: 'failed', bytes, message });
    }
  }
  await writeManifest(dir, plan, checked);
  summary.seconds = (Date.now() - started) / 1000;
  return summary;
}

/**
 * `MANIFEST.md` of the fetched folder: where each file came from, what it parsed to, and CMU's
 * terms. Same columns as ../shared/mocap/MANIFEST.md, whose table the Rust tests read
 * (wasm/tests/integration/parse_real_clips.rs), so a fetched folder serves them too.
 */
async function writeManifest(dir: string, plan: readonly PlannedFile[], checked: ReadonlyMap<string, FileFacts>): Promise<void> {
  if (checked.size === 0) return;
  const rows = plan.flatMap((item) => {
    const facts = checked.get(item.file);
    if (facts === undefined) return [];
    const format = { asf: 'ASF skeleton', amc: 'AMC motion', bvh: 'BVH' }[item.kind];
    return [`| ${item.file} | ${new URL(item.url).host} | ${item.url} | - | ${format} | ${facts.frames ?? '-'} | - | ${facts.joints} | ${facts.channels} | ${facts.bytes} | ${facts.md5} |`];
  });
  const text = [
    '# CMU mocap clips (fetched)',
    '',
    'Written by `npm run data -- fetch` (web/server/cmu-fetch.ts). Every file below was parsed after download and',
    'matched the frame and joint counts of public/cmu-clip-metadata.json (the BVH conversions also their MD5)',
    'before it got its name. The table lists the files the latest run checked; url is where that run fetches each',
    'file from (files already in place were re-checked, not fetched again).',
    '',
    '## Usage note (CMU)',
    '',
    CMU_TERMS,
    '',
    '## Files',
    '',
    '| file | source | url | commit | format | frames | frame rate | joints | DOF/channels | size | md5 |',
    '|---|---|---|---|---|---|---|---|---|---|---|',
    ...rows,
    '',
  ].join('\n');
  await writeFile(path.join(dir, 'MANIFEST.md'), text);
}

async function readIfPresent(file: string): Promise<Buffer | undefined> {
  try {
    return await readFile(file);
  } catch (error) {
    if ((error as NodeJS.ErrnoException).code === 'ENOENT') return undefined;
    throw error;
  }
}

/**
 * Downloads `item.url` into `part`, resuming from the bytes already there. Returns the bytes
 * received by this call. A connection that ends early keeps the part for the next run; an
 * HTTP error leaves no file.
 */
async function download(item: PlannedFile, part: string, onBytes: (received: number, total: number | null) => void): Promise<number> {
  const have = await sizeOf(part);
  let response: Response;
  try {
    response = await fetch(item.url, { headers: have > 0 ? { Range: `bytes=${have}-` } : {}, redirect: 'follow' });
  } catch (error) {
    throw new Error(`${item.file}: cannot reach ${item.url} (${causeOf(error)})`);
  }
  if (response.status === 416 && have > 0) {
    // Nothing left to send: the part is whole if the server's size says so, else start over.
    await response.body?.cancel();
    if (/\/(\d+)$/.exec(response.headers.get('content-range') ?? '')?.[1] === String(have)) return 0;
    await rm(part, { force: true });
    return download(item, part, onBytes);
  }
  if (response.status !== 200 && response.status !== 206) {
    await response.body?.cancel();
    await rm(part, { force: true });
    throw new Error(`${item.file}: HTTP ${response.status} ${response.statusText} from ${item.url}; nothing was written`);
  }
  const resumed = response.status === 206 && new RegExp(`^bytes ${have}-`).test(response.headers.get('content-range') ?? '');
  const start = resumed ? have : 0;
  const total = totalSize(response, start);
  const handle = await open(part, resumed ? 'a' : 'w');
  let received = 0;
  try {
    const reader = response.body?.getReader();
    for (let chunk = await reader?.read(); chunk !== undefined && !chunk.done; chunk = await reader!.read()) {
      await handle.write(chunk.value);
      received += chunk.value.length;
      onBytes(start + received, total);
    }
  } catch (error) {
    throw new Error(`${item.file}: download stopped at ${start + received}${total === null ? '' : ` of ${total}`} bytes (${causeOf(error)}); run the fetch again to resume`);
  } finally {
    await handle.close();
  }
  if (total !== null && start + received !== total) {
    throw new Error(`${item.file}: download stopped at ${start + received} of ${total} bytes; run the fetch again to resume`);
  }
  return received;
}

function totalSize(response: Response, start: number): number | null {
  const range = /\/(\d+)$/.exec(response.headers.get('content-range') ?? '');
  if (range !== null) return Number(range[1]);
  const length = response.headers.get('content-length');
  return length === null ? null : start + Number(length);
}

async function sizeOf(file: string): Promise<number> {
  try {
    return (await stat(file)).size;
  } catch {
    return 0;
  }
}

function causeOf(error: unknown): string {
  if (!(error instanceof Error)) return String(error);
  const cause = (error as Error & { cause?: unknown }).cause;
  return cause instanceof Error ? `${error.message}: ${cause.message}` : error.message;
}

/** What a checked file parsed to, for the folder's MANIFEST.md. */
interface FileFacts {
  frames: number | null;
  /** As ../shared/mocap/MANIFEST.md writes it: `29 animated (root + 28)`, `31 (+7 end sites)`. */
  joints: string;
  /** DOF (ASF, values per AMC frame) or BVH channels. */
  channels: number;
  bytes: number;
  md5: string;
}

/** Checks a downloaded file; the message names the file and what is wrong. */
function verify(item: PlannedFile, bytes: Buffer, skeleton: AsfFacts | undefined): { asf?: AsfFacts; file: FileFacts } {
  const refuse = (reason: string) => new Error(`${item.file}: refused, ${reason} (from ${item.url}); it is truncated or not the file the project expects, so nothing was kept`);
  const md5 = createHash('md5').update(bytes).digest('hex');
  if (item.expect.md5 !== undefined && md5 !== item.expect.md5) throw refuse(`MD5 ${md5}, expected ${item.expect.md5}`);
  const text = bytes.toString('utf8');
  let counts: { frames?: number; joints: number; boneLengthSum?: number; channels: number; endSites?: number };
  let asf: AsfFacts | undefined;
  try {
    if (item.kind === 'asf') counts = asf = parseAsfFacts(text);
    else if (item.kind === 'amc') counts = countAmc(text, skeleton!);
    else counts = countBvh(text);
  } catch (error) {
    throw refuse(error instanceof Error ? error.message : String(error));
  }
  const { frames, joints, boneLengthSum } = item.expect;
  if (frames !== undefined && counts.frames !== frames) throw refuse(`${counts.frames} frames, expected ${frames}`);
  if (joints !== undefined && counts.joints !== joints) throw refuse(`${counts.joints} joints, expected ${joints}`);
  if (boneLengthSum !== undefined && Math.abs((counts.boneLengthSum ?? NaN) - boneLengthSum) > 1e-3) {
    throw refuse(`bone lengths sum to ${counts.boneLengthSum?.toFixed(4)}, expected ${boneLengthSum} (another subject's skeleton?)`);
  }
  const jointsCell = { asf: `${counts.joints - 1} bones + root`, amc: `${counts.joints} animated (root + ${counts.joints - 1})`, bvh: `${counts.joints} (+${counts.endSites} end sites)` }[item.kind];
  return { asf, file: { frames: counts.frames ?? null, joints: jointsCell, channels: counts.channels, bytes: bytes.length, md5 } };
}

export interface AsfFacts {
  /** Bones + root. */
  joints: number;
  /** DOF over all joints: values per AMC frame. */
  channels: number;
  boneLengthSum: number;
  /** Values per AMC line of each joint (the root's 6 included). */
  dofs: Map<string, number>;
}

const lines = (text: string) => text.split(/\r?\n/);

/** Bones, their DOF counts and lengths; throws on a file that is not a whole ASF. */
export function parseAsfFacts(text: string): AsfFacts {
  const dofs = new Map<string, number>([['root', 6]]);
  let section = '';
  let bone: { name?: string; dof: number } | null = null;
  let boneLengthSum = 0;
  let sawHierarchyEnd = false;
  for (const raw of lines(text)) {
    const line = raw.trim();
    if (line === '' || line.startsWith('#')) continue;
    if (line.startsWith(':')) {
      section = line.split(/\s+/)[0];
      continue;
    }
    const [word, ...rest] = line.split(/\s+/);
    if (section === ':root' && word === 'order') dofs.set('root', rest.length);
    else if (section === ':bonedata') {
      if (word === 'begin') bone = { dof: 0 };
      else if (word === 'end' && bone !== null) {
        if (bone.name === undefined) throw new Error('a bone without a name');
        dofs.set(bone.name, bone.dof);
        bone = null;
      } else if (bone !== null && word === 'name') bone.name = rest[0];
      else if (bone !== null && word === 'dof') bone.dof = rest.length;
      else if (bone !== null && word === 'length') boneLengthSum += Number(rest[0]);
    } else if (section === ':hierarchy' && word === 'end') sawHierarchyEnd = true;
  }
  if (dofs.size === 1) throw new Error('no :bonedata bones');
  if (bone !== null || !sawHierarchyEnd) throw new Error('the file ends before its :hierarchy is complete');
  return { joints: dofs.size, channels: [...dofs.values()].reduce((a, b) => a + b, 0), boneLengthSum, dofs };
}

/** Frames and joints per frame of an AMC, checked against its skeleton line by line. */
export function countAmc(text: string, skeleton: AsfFacts): { frames: number; joints: number; channels: number } {
  let frames = 0;
  let jointsInFrame = 0;
  let firstFrameJoints = 0;
  let firstFrameValues = 0;
  const endFrame = () => {
    if (frames === 1) firstFrameJoints = jointsInFrame;
    else if (frames > 1 && jointsInFrame !== firstFrameJoints) throw new Error(`frame ${frames} has ${jointsInFrame} joint lines, frame 1 has ${firstFrameJoints}`);
  };
  for (const raw of lines(text)) {
    const line = raw.trim();
    if (line === '' || line.startsWith('#') || line.startsWith(':')) continue;
    if (/^\d+$/.test(line)) {
      endFrame();
      if (Number(line) !== frames + 1) throw new Error(`frame ${line} follows frame ${frames}`);
      frames += 1;
      jointsInFrame = 0;
      continue;
    }
    if (frames === 0) throw new Error(`motion data before frame 1: "${line.slice(0, 40)}"`);
    const [name, ...values] = line.split(/\s+/);
    const dof = skeleton.dofs.get(name);
    if (dof === undefined) throw new Error(`frame ${frames}: joint ${name} is not in the skeleton`);
    if (values.length !== dof || values.some((v) => !Number.isFinite(Number(v)))) {
      throw new Error(`frame ${frames}: joint ${name} has ${values.length} values, its skeleton gives it ${dof}`);
    }
    jointsInFrame += 1;
    if (frames === 1) firstFrameValues += values.length;
  }
  if (frames === 0) throw new Error('no frames');
  endFrame();
  return { frames, joints: firstFrameJoints, channels: firstFrameValues };
}

/** Frames and joints (ROOT + JOINT) of a BVH whose motion lines all match its channels. */
export function countBvh(text: string): { frames: number; joints: number; channels: number; endSites: number } {
  const all = lines(text);
  const motionAt = all.findIndex((line) => line.trim() === 'MOTION');
  if (all[0]?.trim() !== 'HIERARCHY' || motionAt < 0) throw new Error('no HIERARCHY … MOTION');
  let joints = 0;
  let channels = 0;
  let endSites = 0;
  for (const line of all.slice(1, motionAt)) {
    const [word, count] = line.trim().split(/\s+/);
    if (word === 'ROOT' || word === 'JOINT') joints += 1;
    else if (word === 'End') endSites += 1;
    else if (word === 'CHANNELS') channels += Number(count);
  }
  const declared = /^\s*Frames:\s*(\d+)/.exec(all[motionAt + 1] ?? '');
  if (declared === null || !/^\s*Frame Time:/.test(all[motionAt + 2] ?? '')) throw new Error('no Frames: / Frame Time: header');
  const motion = all.slice(motionAt + 3).filter((line) => line.trim() !== '');
  for (const [i, line] of motion.entries()) {
    const values = line.trim().split(/\s+/);
    if (values.length !== channels) throw new Error(`motion line ${i + 1} has ${values.length} values, the hierarchy has ${channels} channels`);
  }
  if (motion.length !== Number(declared[1])) throw new Error(`${motion.length} motion lines, the header says Frames: ${declared[1]}`);
  return { frames: motion.length, joints, channels, endSites };
}

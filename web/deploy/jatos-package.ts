/**
 * Wraps a study build folder (build-site.ts, `receiver: "jatos"`) into a JATOS 3.x study
 * archive (`.jzip`) that JATOS's "Import study" takes as is.
 *
 * What JATOS's importer reads (JATOS 3.x, modules/common/app/utils/common/StudyUploadUnmarshaller
 * and JsonUtils.studyAsJsonForIO, ImportExportService): a zip holding exactly one `.jas` file
 * and one folder, the study assets, which JATOS moves to the study's `dirName`. The `.jas` is
 * `{ "version": "3", "data": <study> }` (Study.SERIAL_VERSION 3; the importer refuses newer).
 *
 * One JATOS component per protocol, in the listed order, all pointing at the same
 * `index.html`; each names its protocol in its JSON input (`{ "protocol": "<id>" }`). That way
 * JATOS's own study page lists every protocol, lets the researcher reorder or deactivate one
 * and shows each protocol's results as their own component results, and the page needs no
 * sequencing of its own: at the end of a protocol it calls `jatos.startNextComponent()`.
 */
import { createHash } from 'node:crypto';
import { existsSync } from 'node:fs';
import { mkdtemp, readFile, readdir, rm, writeFile } from 'node:fs/promises';
import { tmpdir } from 'node:os';
import path from 'node:path';
import { zipSync, type Zippable } from 'fflate';
import { SITE_KIND, type SiteManifest } from '../src/site/site-manifest.ts';
import { buildSite } from './build-site.ts';

/** Study.SERIAL_VERSION of JATOS 3.x; JATOS writes it as a string. */
export const JATOS_STUDY_VERSION = '3';

export interface JatosComponent {
  uuid: string;
  title: string;
  htmlFilePath: string;
  /** Reloadable: the page resumes from IndexedDB; a non-reloadable component fails the whole study run on a reload. */
  reloadable: boolean;
  active: boolean;
  comments: string;
  /** The component's JSON input as JATOS stores it (a JSON string): `{"protocol":"<id>"}`. */
  jsonData: string;
}

export interface JatosStudy {
  uuid: string;
  title: string;
  description: string;
  groupStudy: boolean;
  linearStudy: boolean;
  dirName: string;
  comments: string;
  jsonData: string | null;
  endRedirectUrl: string | null;
  componentList: JatosComponent[];
  batchList: {
    uuid: string;
    title: string;
    active: boolean;
    maxActiveMembers: null;
    maxTotalMembers: null;
    maxTotalWorkers: null;
    allowedWorkerTypes: string[];
    comments: string | null;
    jsonData: string | null;
  }[];
}

export interface JatosStudyFile {
  version: typeof JATOS_STUDY_VERSION;
  data: JatosStudy;
}

/** The script tag JATOS's component pages load jatos.js with (StudyAssets.viaStudyPath serves `jatos.js` next to the page). */
export const JATOS_SCRIPT = '<script src="jatos.js"></script>';

export interface ArchiveSummary {
  out: string;
  study: JatosStudy;
  bytes: number;
}

/**
 * A name-based UUID (RFC 4122 version 5 layout, SHA-256 instead of SHA-1): the same protocols
 * give the same study and component UUIDs, so importing a rebuilt package updates the study
 * already in JATOS (JATOS matches by UUID) and keeps its results with their components.
 */
export function nameUuid(name: string): string {
  const bytes = createHash('sha256').update(`mocap-perception-lab:${name}`).digest().subarray(0, 16);
  bytes[6] = (bytes[6] & 0x0f) | 0x50;
  bytes[8] = (bytes[8] & 0x3f) | 0x80;
  const hex = bytes.toString('hex');
  return `${hex.slice(0, 8)}-${hex.slice(8, 12)}-${hex.slice(12, 16)}-${hex.slice(16, 20)}-${hex.slice(20)}`;
}

/** Inserts jatos.js before the first module script (the app), so `window.jatos` exists when the app starts. */
export function withJatosScript(html: string): string {
  if (html.includes(JATOS_SCRIPT)) return html;
  const match = /<script\b[^>]*\btype="module"[^>]*>/i.exec(html);
  if (match === null) throw new Error('package:jatos: index.html has no module script (is this a Vite build?)');
  return `${html.slice(0, match.index)}${JATOS_SCRIPT}\n    ${html.slice(match.index)}`;
}

async function readSiteManifest(siteDir: string): Promise<SiteManifest> {
  const file = path.join(siteDir, 'site.json');
  if (!existsSync(file)) throw new Error(`package:jatos: ${siteDir} has no site.json (not a study build folder)`);
  const manifest = JSON.parse(await readFile(file, 'utf8')) as SiteManifest;
  if (manifest.kind !== SITE_KIND) throw new Error(`package:jatos: ${file} is not a Mocap Perception Lab site manifest`);
  if (manifest.receiver !== 'jatos') throw new Error(`package:jatos: ${file} has receiver "${manifest.receiver}"; build it with receiver "jatos"`);
  if (manifest.protocols.length === 0) throw new Error(`package:jatos: ${file} lists no protocols`);
  return manifest;
}

/** The `.jas` study for a site: one component per protocol, in the manifest's order. */
export async function jatosStudy(siteDir: string, manifest: SiteManifest): Promise<JatosStudy> {
  const ids = manifest.protocols.map((p) => p.id);
  const key = `study/${ids.join('+')}`;
  const uuid = nameUuid(key);
  const components = await Promise.all(manifest.protocols.map(async (entry): Promise<JatosComponent> => {
    const protocol = JSON.parse(await readFile(path.join(siteDir, entry.file), 'utf8')) as { title?: string };
    return {
      uuid: nameUuid(`${key}/component/${entry.id}`),
      title: protocol.title ?? entry.id,
      htmlFilePath: 'index.html',
      reloadable: true,
      active: true,
      comments: `Runs protocol ${entry.id} (${entry.file}, SHA-256 ${entry.hash}). Each batch of answers is appended to this component's result data as one JSON line.`,
      jsonData: JSON.stringify({ protocol: entry.id }),
    };
  }));
  return {
    uuid,
    title: components.length === 1 ? components[0].title : `Mocap Perception Lab: ${ids.join(', ')}`,
    description: `Perceptual study of compressed motion capture (${manifest.mode} build). Components run the protocols ${ids.join(', ')} in order.`,
    groupStudy: false,
    // The protocols run in order; going back would restart an already finished one.
    linearStudy: true,
    // JATOS refuses whitespace and most punctuation in folder names; protocol ids are [A-Za-z0-9_.-].
    dirName: `mocap-lab_${ids.join('_')}`.replace(/[^A-Za-z0-9_.-]/g, '-').slice(0, 100),
    comments: 'Made by `npm run package:jatos`. Re-importing a newer package of the same protocols updates this study.',
    jsonData: null,
    // The page redirects itself (jatos.endStudyAndRedirect) when a protocol names completion.redirectUrl.
    endRedirectUrl: null,
    componentList: components,
    batchList: [{
      uuid: nameUuid(`${key}/batch/default`),
      title: 'Default',
      active: true,
      maxActiveMembers: null,
      maxTotalMembers: null,
      maxTotalWorkers: null,
      allowedWorkerTypes: ['PersonalSingle', 'PersonalMultiple', 'GeneralSingle', 'GeneralMultiple'],
      comments: null,
      jsonData: null,
    }],
  };
}

async function filesBelow(root: string): Promise<string[]> {
  const entries = await readdir(root, { recursive: true, withFileTypes: true });
  return entries.filter((e) => e.isFile()).map((e) => path.relative(root, path.join(e.parentPath, e.name)).split(path.sep).join('/')).sort();
}

/** Zips an existing site folder as a JATOS study: `<dirName>/…` (index.html with jatos.js) and `<dirName>.jas`. */
export async function writeJatosArchive(siteDir: string, out: string): Promise<ArchiveSummary> {
  const manifest = await readSiteManifest(siteDir);
  const study = await jatosStudy(siteDir, manifest);
  const files: Zippable = {};
  for (const name of await filesBelow(siteDir)) {
    const bytes = await readFile(path.join(siteDir, name));
    files[`${study.dirName}/${name}`] = name === 'index.html' ? new TextEncoder().encode(withJatosScript(bytes.toString('utf8'))) : new Uint8Array(bytes);
  }
  if (files[`${study.dirName}/index.html`] === undefined) throw new Error(`package:jatos: ${siteDir} has no index.html`);
  const jas: JatosStudyFile = { version: JATOS_STUDY_VERSION, data: study };
  files[`${study.dirName}.jas`] = new TextEncoder().encode(`${JSON.stringify(jas, null, 2)}\n`);
  const zip = zipSync(files, { level: 6 });
  await writeFile(out, zip);
  return { out, study, bytes: zip.length };
}

export interface PackageOptions {
  repoRoot: string;
  /** The `.jzip` to write. */
  out: string;
  mode: 'production' | 'test';
  protocolFiles: string[];
  dataDir: string | null;
  log?: (line: string) => void;
}

/** Builds the site with `receiver: "jatos"` into a temporary folder and wraps it. */
export async function packageJatos(options: PackageOptions): Promise<ArchiveSummary> {
  if (!options.out.endsWith('.jzip')) throw new Error(`package:jatos: --out ${options.out} should end in .jzip (JATOS imports .jzip files)`);
  const siteDir = await mkdtemp(path.join(tmpdir(), 'mocap-lab-jatos-'));
  try {
    await buildSite({ repoRoot: options.repoRoot, out: siteDir, mode: options.mode, protocolFiles: options.protocolFiles, receiver: 'jatos', dataDir: options.dataDir, log: options.log });
    return await writeJatosArchive(siteDir, options.out);
  } finally {
    await rm(siteDir, { recursive: true, force: true });
  }
}

/**
 * Where the dev server finds mocap clips (the resolution of ./mocap-data-dir.mjs, shared with
 * the tests and benchmarks), and the guard that keeps `/mocap-data/…` requests inside that folder.
 */
import { existsSync, realpathSync, statSync } from 'node:fs';
import path from 'node:path';
import { missingDataAdvice, resolveDataDir } from './mocap-data-dir.mjs';

export interface DataDirChoice {
  /** Absolute path of an existing folder, or null when there is none. */
  dir: string | null;
  /** Why there is no folder; shown to the user. */
  message?: string;
  /** The folder the page's "Get the CMU sample clips" fills: set when the choice fell to the fetch cache. */
  fetchTarget?: string;
}

const RESTART = 'Restart `npm start` after changing MOCAP_DATA_DIR. You can also drop files onto this page.';

/** MOCAP_DATA_DIR, else `<repo>/../shared/mocap`, else the fetch cache (README "Data"). */
export function chooseDataDir(repoRoot: string, env: NodeJS.ProcessEnv = process.env): DataDirChoice {
  const found = resolveDataDir(repoRoot, env);
  const fetchTarget = found.source === 'cache' ? found.dir : undefined;
  if (found.exists) return { dir: found.dir, fetchTarget };
  if (found.source === 'MOCAP_DATA_DIR') {
    return { dir: null, message: `MOCAP_DATA_DIR=${env.MOCAP_DATA_DIR} is not a folder. ${missingDataAdvice(found)} ${RESTART}` };
  }
  return { dir: null, message: `${missingDataAdvice(found)} ${RESTART}`, fetchTarget };
}

/** Extensions served from the data folder; anything else there stays private. */
export const SERVED_EXTENSIONS = new Set(['.bvh', '.asf', '.amc']);

/**
 * Absolute path of the file a URL path names inside `dataDir`, or null when it would leave the
 * folder (`..`, absolute paths, NUL, symlinks pointing out) or is not a served clip file.
 */
export function resolveInsideDataDir(dataDir: string, urlPath: string): string | null {
  let relative: string;
  try {
    relative = decodeURIComponent(urlPath);
  } catch {
    return null;
  }
  if (relative.includes('\0') || relative.includes('\\')) return null;
  const root = realpathSync(dataDir);
  const candidate = path.resolve(root, '.' + path.posix.sep + relative);
  if (!isWithin(root, candidate)) return null;
  if (!SERVED_EXTENSIONS.has(path.extname(candidate).toLowerCase())) return null;
  if (!existsSync(candidate)) return null;
  const real = realpathSync(candidate);
  if (!isWithin(root, real) || !statSync(real).isFile()) return null;
  return real;
}

function isWithin(root: string, candidate: string): boolean {
  const rel = path.relative(root, candidate);
  return rel !== '' && !rel.startsWith('..') && !path.isAbsolute(rel);
}

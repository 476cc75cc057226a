/**
 * Where the dev server finds mocap clips, and the guard that keeps `/mocap-data/…` requests
 * inside that folder.
 */
import { existsSync, realpathSync, statSync } from 'node:fs';
import path from 'node:path';

export interface DataDirChoice {
  /** Absolute path of an existing folder, or null when there is none. */
  dir: string | null;
  /** Why there is no folder; shown to the user. */
  message?: string;
}

const HOW_TO =
  'Set MOCAP_DATA_DIR to a folder of .bvh files or .asf + .amc pairs and restart `npm start`, ' +
  'or put the clips in ../shared/mocap next to the repo. You can also drop files onto this page.';

/** MOCAP_DATA_DIR when set, else `<repo>/../shared/mocap` when it exists. */
export function chooseDataDir(repoRoot: string, env: NodeJS.ProcessEnv = process.env): DataDirChoice {
  const fromEnv = env.MOCAP_DATA_DIR;
  if (fromEnv !== undefined && fromEnv !== '') {
    const dir = path.resolve(repoRoot, fromEnv);
    if (!isDirectory(dir)) return { dir: null, message: `MOCAP_DATA_DIR=${fromEnv} is not a folder. ${HOW_TO}` };
    return { dir };
  }
  const shared = path.resolve(repoRoot, '..', 'shared', 'mocap');
  if (isDirectory(shared)) return { dir: shared };
  return { dir: null, message: `No mocap data folder found. ${HOW_TO}` };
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

function isDirectory(dir: string): boolean {
  try {
    return statSync(dir).isDirectory();
  } catch {
    return false;
  }
}

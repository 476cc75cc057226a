// The one place that decides which folder of mocap clips the dev server, the tests,
// tests/run-all.mjs and the benchmarks read (README "Data"). Plain JavaScript so the Node
// scripts can import it without a TypeScript loader; the TypeScript code imports it too.
//
//   1. MOCAP_DATA_DIR, when set (relative paths are taken from the repo root);
//   2. else `<repo>/../shared/mocap`, when it is a folder (skipped when MOCAP_SKIP_SHARED=1,
//      which is how a test simulates a fresh clone);
//   3. else the fetch cache, where `npm run data -- fetch` writes by default:
//      `$XDG_CACHE_HOME/mocap-perception-lab`, else `%LOCALAPPDATA%\mocap-perception-lab` on
//      Windows, else `~/.cache/mocap-perception-lab`.
import { statSync } from 'node:fs';
import os from 'node:os';
import path from 'node:path';

/** How to get the clips, for messages that find none. */
export const FETCH_COMMAND = 'npm run data -- fetch';

/**
 * @param {NodeJS.ProcessEnv} [env]
 * @returns {string} the folder `npm run data -- fetch` writes to without `--out`
 */
export function fetchCacheDir(env = process.env) {
  const base =
    nonEmpty(env.XDG_CACHE_HOME) ??
    (process.platform === 'win32' ? nonEmpty(env.LOCALAPPDATA) : undefined) ??
    path.join(os.homedir(), '.cache');
  return path.join(base, 'mocap-perception-lab');
}

/**
 * @typedef {object} DataDirResolution
 * @property {string} dir absolute path of the chosen folder (it may not exist yet)
 * @property {'MOCAP_DATA_DIR' | 'shared' | 'cache'} source which rule chose it
 * @property {boolean} exists whether `dir` is a folder now
 */

/**
 * @param {string} repoRoot
 * @param {NodeJS.ProcessEnv} [env]
 * @returns {DataDirResolution}
 */
export function resolveDataDir(repoRoot, env = process.env) {
  const fromEnv = nonEmpty(env.MOCAP_DATA_DIR);
  if (fromEnv !== undefined) {
    const dir = path.resolve(repoRoot, fromEnv);
    return { dir, source: 'MOCAP_DATA_DIR', exists: isDirectory(dir) };
  }
  const shared = path.resolve(repoRoot, '..', 'shared', 'mocap');
  if (env.MOCAP_SKIP_SHARED !== '1' && isDirectory(shared)) return { dir: shared, source: 'shared', exists: true };
  const cache = fetchCacheDir(env);
  return { dir: cache, source: 'cache', exists: isDirectory(cache) };
}

/**
 * One line for a missing data folder: which folder, and the command that fills it.
 * @param {DataDirResolution} resolution
 */
export function missingDataAdvice(resolution) {
  const fetch = resolution.source === 'MOCAP_DATA_DIR' ? `${FETCH_COMMAND} --out ${resolution.dir}` : FETCH_COMMAND;
  return `No mocap clips at ${resolution.dir} (${resolution.source === 'cache' ? 'the fetch cache' : resolution.source}). Get the CMU sample clips with \`${fetch}\`, or set MOCAP_DATA_DIR to a folder of clips.`;
}

/** @param {string | undefined} value */
function nonEmpty(value) {
  return value === undefined || value === '' ? undefined : value;
}

/** @param {string} dir */
function isDirectory(dir) {
  try {
    return statSync(dir).isDirectory();
  } catch {
    return false;
  }
}

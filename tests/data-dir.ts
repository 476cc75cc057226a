/**
 * Where the tests find the CMU clips: the project's one data-folder resolution
 * (web/server/mocap-data-dir.mjs: MOCAP_DATA_DIR, else ../shared/mocap, else the fetch cache).
 */
import { fileURLToPath } from 'node:url';
import path from 'node:path';
import { resolveDataDir } from '../web/server/mocap-data-dir.mjs';

export const repoRoot = path.resolve(path.dirname(fileURLToPath(import.meta.url)), '..');

const resolution = resolveDataDir(repoRoot);

export const mocapDataDir = resolution.dir;

export const hasMocapData = resolution.exists;

export function mocapFile(relative: string): string {
  return path.join(mocapDataDir, relative);
}

/** Where the tests find the shared CMU clips: MOCAP_DATA_DIR, else `<repo>/../shared/mocap`. */
import { existsSync } from 'node:fs';
import { fileURLToPath } from 'node:url';
import path from 'node:path';

export const repoRoot = path.resolve(path.dirname(fileURLToPath(import.meta.url)), '..');

export const mocapDataDir = path.resolve(repoRoot, process.env.MOCAP_DATA_DIR || path.join('..', 'shared', 'mocap'));

export const hasMocapData = existsSync(mocapDataDir);

export function mocapFile(relative: string): string {
  return path.join(mocapDataDir, relative);
}

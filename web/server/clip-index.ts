/**
 * Builds `/mocap-data/index.json`: every usable clip under the data folder, with the frame rate
 * and length unit the files themselves do not record.
 */
import { open, readdir } from 'node:fs/promises';
import path from 'node:path';
import { pairMotionFiles } from '../src/library/clip-pairing.ts';
import type { LibraryIndex, LibraryIndexEntry } from '../src/library/library-index.ts';
import {
  DEFAULT_AMC_FPS,
  bvhFrameRate,
  lookUpMetadata,
  type ClipMetadataFile,
} from '../src/library/clip-metadata.ts';

/** BVH headers end within a few kB; the frame time follows the hierarchy. */
const BVH_HEADER_BYTES = 64 * 1024;

export async function buildClipIndex(dataDir: string, metadata: ClipMetadataFile): Promise<LibraryIndex> {
  const paths = await listFiles(dataDir);
  const { clips, problems } = pairMotionFiles(paths);
  const entries: LibraryIndexEntry[] = [];
  for (const clip of clips) {
    const meta = lookUpMetadata(metadata, clip.id);
    let fps = meta?.fps ?? null;
    if (fps === null) {
      fps =
        clip.format === 'bvh'
          ? (bvhFrameRate(await readHead(path.join(dataDir, clip.id))) ?? null)
          : (metadata.defaults?.fps ?? DEFAULT_AMC_FPS);
    }
    entries.push({ ...clip, fps, unitCm: meta?.unitCm ?? null });
  }
  const index: LibraryIndex = { folder: path.basename(dataDir), clips: entries };
  if (problems.length > 0) index.problems = problems;
  if (entries.length === 0) {
    index.message = `No .bvh or .asf + .amc clips in the data folder “${path.basename(dataDir)}” (the dev server's terminal shows where it is). Put clips there, point MOCAP_DATA_DIR at another folder and restart, or drop files onto this page.`;
  }
  return index;
}

/** Relative `/`-separated paths of all files below `root`, hidden entries skipped. */
async function listFiles(root: string): Promise<string[]> {
  const found: string[] = [];
  async function walk(relative: string): Promise<void> {
    const entries = await readdir(path.join(root, relative), { withFileTypes: true });
    for (const entry of entries) {
      if (entry.name.startsWith('.')) continue;
      const child = relative === '' ? entry.name : `${relative}/${entry.name}`;
      if (entry.isDirectory()) await walk(child);
      else if (entry.isFile()) found.push(child);
    }
  }
  await walk('');
  return found;
}

async function readHead(file: string): Promise<string> {
  const handle = await open(file, 'r');
  try {
    const buffer = Buffer.alloc(BVH_HEADER_BYTES);
    const { bytesRead } = await handle.read(buffer, 0, buffer.length, 0);
    return buffer.subarray(0, bytesRead).toString('utf8');
  } finally {
    await handle.close();
  }
}

/**
 * The clips the page can open: those the dev server lists from the data folder, and files the
 * user drops (several at once; `.asf` + `.amc` are paired by the same rule as the listing).
 */
import type { ClipSource } from '../codec/codec-protocol.ts';
import { DEFAULT_AMC_FPS, lookUpMetadata, type ClipMetadataFile } from './clip-metadata.ts';
import { baseName, pairMotionFiles } from './clip-pairing.ts';
import type { LibraryIndex, LibraryIndexEntry } from './library-index.ts';
import { fetchBytes, type ProgressListener } from '../site/fetch-progress.ts';
import { siteUrl } from '../site/site-manifest.ts';

/** A clip the user can pick: where it came from and how to read it. */
export interface LibraryClip {
  key: string;
  label: string;
  /** Playback rate when the files' own rate is known to be wrong (e.g. a BVH header). */
  fps: number | null;
  /** The ASF an AMC clip is read with (clips with the same one share a skeleton); none for BVH. */
  skeleton?: string;
  load(): Promise<ClipSource>;
}

/** Relative to the page, so a build folder works at any sub-path. */
export const DATA_PATH = 'mocap-data/';

/** The clip listing; a site without one (a playground built with no clips) lists none. */
export async function fetchLibraryIndex(): Promise<LibraryIndex> {
  const response = await fetch(siteUrl(`${DATA_PATH}index.json`), { cache: 'no-cache' });
  if (response.status === 404) return { folder: null, clips: [], message: 'This build has no clips. Drop .bvh or .asf + .amc files onto this page.' };
  if (!response.ok) throw new Error(`clip listing failed: HTTP ${response.status}`);
  return (await response.json()) as LibraryIndex;
}

export function libraryClips(index: LibraryIndex): LibraryClip[] {
  return index.clips.map((entry) => ({
    key: `data:${entry.id}`,
    label: `${entry.name} (${entry.id})`,
    fps: entry.fps,
    skeleton: 'asf' in entry.files ? entry.files.asf : undefined,
    load: () => loadIndexedClip(entry),
  }));
}

/** Reads a listed clip; `onBytes` hears the download's progress (build folders' streams). */
export async function loadIndexedClip(entry: LibraryIndexEntry, onBytes?: ProgressListener): Promise<ClipSource> {
  if (entry.stream !== undefined) {
    return { format: 'stream', name: entry.name, bytes: await fetchBytes(DATA_PATH + encodePath(entry.stream.file), onBytes) };
  }
  if ('bvh' in entry.files) {
    return { format: 'bvh', name: entry.name, bvhText: await fetchText(entry.files.bvh), unitCm: entry.unitCm ?? 1, fps: entry.fps ?? undefined };
  }
  const [asfText, amcText] = await Promise.all([fetchText(entry.files.asf), fetchText(entry.files.amc)]);
  return { format: 'asf-amc', name: entry.name, asfText, amcText, fps: entry.fps ?? DEFAULT_AMC_FPS };
}

function encodePath(relativePath: string): string {
  return relativePath.split('/').map(encodeURIComponent).join('/');
}

async function fetchText(relativePath: string): Promise<string> {
  const response = await fetch(siteUrl(DATA_PATH + encodePath(relativePath)));
  if (!response.ok) throw new Error(`${relativePath}: HTTP ${response.status}`);
  return response.text();
}

export interface DroppedClips {
  clips: LibraryClip[];
  problems: string[];
}

/**
 * Clips made from dropped files. Dropped files have no folder, so all ASFs are candidates for
 * all AMCs. Known CMU file names take their fps/unit from the metadata; a BVH of unknown unit
 * is read as cm.
 */
export function droppedClips(files: readonly File[], metadata: ClipMetadataFile): DroppedClips {
  const byName = new Map(files.map((file) => [file.name, file]));
  const { clips, problems } = pairMotionFiles([...byName.keys()]);
  const ignored = files
    .filter((file) => !/\.(bvh|asf|amc)$/i.test(file.name))
    .map((file) => `${file.name}: not a .bvh, .asf or .amc file`);
  return {
    problems: [...problems, ...ignored],
    clips: clips.map((clip) => {
      const meta = lookUpMetadata(metadata, baseName(clip.id));
      const fileOf = (name: string): File => byName.get(name)!;
      return {
        key: `drop:${clip.id}:${fileOf(clip.id).lastModified}`,
        label: `${clip.name} (dropped)`,
        fps: meta?.fps ?? null,
        skeleton: 'asf' in clip.files ? `dropped ${clip.files.asf}` : undefined,
        load: async (): Promise<ClipSource> => {
          if ('bvh' in clip.files) {
            return { format: 'bvh', name: clip.name, bvhText: await fileOf(clip.files.bvh).text(), unitCm: meta?.unitCm ?? 1, fps: meta?.fps };
          }
          const [asfText, amcText] = await Promise.all([fileOf(clip.files.asf).text(), fileOf(clip.files.amc).text()]);
          return { format: 'asf-amc', name: clip.name, asfText, amcText, fps: meta?.fps ?? DEFAULT_AMC_FPS };
        },
      };
    }),
  };
}

export async function fetchClipMetadata(): Promise<ClipMetadataFile> {
  const response = await fetch(siteUrl('cmu-clip-metadata.json'));
  if (!response.ok) return { clips: {} };
  return (await response.json()) as ClipMetadataFile;
}

/**
 * Facts the clip files do not carry (AMC has no frame rate, BVH no length unit), recorded in
 * public/cmu-clip-metadata.json under paths relative to the data directory.
 */

export interface ClipMetadataEntry {
  fps?: number;
  /** Centimetres per file length unit. */
  unitCm?: number;
  /** The cgspeed converter prepended a T-pose frame. */
  tposeFirstFrame?: boolean;
  /** What a fetched copy must parse to (web/server/cmu-fetch.ts): motion frames, joints per frame. */
  frames?: number;
  joints?: number;
  /** Where a BVH conversion (CMU's site has none) is fetched from, byte-exact at a pinned commit. */
  source?: { repo: string; commit: string; path: string; md5: string };
}

export interface SkeletonMetadataEntry {
  /** Bones + root. */
  joints: number;
  /** Sum of the bones' `length`s: tells one subject's skeleton from another's. */
  boneLengthSum: number;
}

export interface ClipMetadataFile {
  defaults?: { fps?: number };
  clips: Record<string, ClipMetadataEntry>;
  /** Each subject's `asf-amc/SS/SS.asf`, for the fetch's checks. */
  skeletons?: Record<string, SkeletonMetadataEntry>;
}

/** CMU captured most subjects at 120 fps; used when neither file nor metadata says otherwise. */
export const DEFAULT_AMC_FPS = 120;

/** Entry for a data-dir path, or, for a dropped file with no folder, for the same file name. */
export function lookUpMetadata(meta: ClipMetadataFile, clipPath: string): ClipMetadataEntry | undefined {
  const exact = meta.clips[clipPath];
  if (exact !== undefined || clipPath.includes('/')) return exact;
  const matches = Object.keys(meta.clips).filter((key) => key.endsWith(`/${clipPath}`));
  return matches.length === 1 ? meta.clips[matches[0]] : undefined;
}

/** `Frame Time: 0.0083333` → 120; undefined when the header has no usable frame time. */
export function bvhFrameRate(headerText: string): number | undefined {
  const match = /^\s*Frame Time:\s*([0-9.eE+-]+)/m.exec(headerText);
  if (match === null) return undefined;
  const frameTime = Number(match[1]);
  if (!(frameTime > 0) || !Number.isFinite(frameTime)) return undefined;
  return Math.round(100 / frameTime) / 100;
}

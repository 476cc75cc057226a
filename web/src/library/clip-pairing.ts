/**
 * Which files make one clip: a BVH stands alone; a CMU AMC motion `SS_TT.amc` needs the
 * subject skeleton `SS.asf` from the same folder. Shared by the dev-server listing and by
 * drag-and-drop in the browser, so both pair files by the same rule.
 */

export type ClipFormat = 'bvh' | 'asf-amc';

export type ClipFiles = { bvh: string } | { asf: string; amc: string };

export interface PairedClip {
  /** Path of the motion file (the .bvh or the .amc), unique within one listing. */
  id: string;
  /** File name without folder and extension, e.g. `02_01`. */
  name: string;
  format: ClipFormat;
  files: ClipFiles;
}

export interface PairingResult {
  clips: PairedClip[];
  /** Human-readable reasons why a motion file could not be used. */
  problems: string[];
}

export function baseName(filePath: string): string {
  return filePath.slice(filePath.lastIndexOf('/') + 1);
}

export function folderOf(filePath: string): string {
  const slash = filePath.lastIndexOf('/');
  return slash < 0 ? '' : filePath.slice(0, slash);
}

export function extensionOf(filePath: string): string {
  const name = baseName(filePath);
  const dot = name.lastIndexOf('.');
  return dot < 0 ? '' : name.slice(dot + 1).toLowerCase();
}

export function stemOf(filePath: string): string {
  const name = baseName(filePath);
  const dot = name.lastIndexOf('.');
  return dot < 0 ? name : name.slice(0, dot);
}

/** CMU trial names are `<subject>_<trial>`; the subject part names the ASF. */
export function subjectOfTrial(amcPath: string): string {
  const stem = stemOf(amcPath);
  const underscore = stem.indexOf('_');
  return underscore < 0 ? stem : stem.slice(0, underscore);
}

/**
 * Pair motion files with skeletons. Paths use `/` separators. An AMC takes the ASF named after
 * its subject in its folder; failing that, the folder's only ASF (a user who drops one
 * skeleton and its motions rarely names them the CMU way).
 */
export function pairMotionFiles(paths: readonly string[]): PairingResult {
  const asfByFolder = new Map<string, string[]>();
  for (const p of paths) {
    if (extensionOf(p) !== 'asf') continue;
    const folder = folderOf(p);
    asfByFolder.set(folder, [...(asfByFolder.get(folder) ?? []), p]);
  }

  const clips: PairedClip[] = [];
  const problems: string[] = [];
  for (const p of [...paths].sort(compareNatural)) {
    const ext = extensionOf(p);
    if (ext === 'bvh') {
      clips.push({ id: p, name: stemOf(p), format: 'bvh', files: { bvh: p } });
    } else if (ext === 'amc') {
      const candidates = asfByFolder.get(folderOf(p)) ?? [];
      const subject = subjectOfTrial(p).toLowerCase();
      const asf =
        candidates.find((c) => stemOf(c).toLowerCase() === subject) ??
        (candidates.length === 1 ? candidates[0] : undefined);
      if (asf === undefined) {
        problems.push(`${baseName(p)}: no skeleton ${subjectOfTrial(p)}.asf next to it`);
        continue;
      }
      clips.push({ id: p, name: stemOf(p), format: 'asf-amc', files: { asf, amc: p } });
    }
  }
  return { clips, problems };
}

/** Orders `asf-amc/9/…` before `asf-amc/10/…`, like a person would. */
export function compareNatural(a: string, b: string): number {
  return a.localeCompare(b, 'en', { numeric: true });
}

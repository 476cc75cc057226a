/** Shape of `mocap-data/index.json`, written by the dev server or a build and read by the page. */
import type { ClipFiles, ClipFormat } from './clip-pairing.ts';

export interface LibraryIndexEntry {
  /** Path of the motion file relative to the data folder. */
  id: string;
  name: string;
  format: ClipFormat;
  /** Paths relative to the data folder, fetched as `/mocap-data/<path>`. */
  files: ClipFiles;
  fps: number | null;
  /** Centimetres per BVH file unit; null means "use the file's unit as is" (AMC: the ASF says). */
  unitCm: number | null;
  /**
   * In a build folder: the clip as a `lossless` stream (bit-exact, skeleton and frame rate
   * inside), read instead of `files`, which then only name the files it was made from.
   */
  stream?: { file: string; bytes: number };
}

export interface LibraryIndex {
  /**
   * Name of the served folder (its last path component) for messages; null when there is none,
   * and in build folders. The server's own paths stay on the server (its terminal prints them).
   */
  folder: string | null;
  clips: LibraryIndexEntry[];
  /** Why there are no clips, and what to do about it. */
  message?: string;
  /** Files that were found but could not be paired, e.g. an AMC without its ASF. */
  problems?: string[];
}

/**
 * The primitive database the `primitives` codec needs (thesis ch. 5), made in the browser:
 * trained in the worker on clips from the clip library, by default the thesis's training set,
 * and cached in IndexedDB for the next page (`primitive-database-cache.ts`).
 */
import { libraryClips } from '../library/clip-library.ts';
import { stemOf } from '../library/clip-pairing.ts';
import type { LibraryIndex } from '../library/library-index.ts';
import type { CodecClient } from './codec-client.ts';
import type { ClipSource, PrimitiveDatabaseInfo } from './codec-protocol.ts';
import { cachedDatabase, forgetDatabase, storeDatabase, trainingKey } from './primitive-database-cache.ts';

/** The thesis's training clips (CMU 02_02 and 61_04), as `mocap-codec db build --train` takes them. */
export const THESIS_TRAINING_CLIPS = ['asf-amc/02/02_02.amc', 'asf-amc/61/61_04.amc'];

/**
 * Trains (or reuses, when the worker or the cache already holds one trained on the same clips)
 * the database on `training` — library paths or clip names, in order — and makes it the
 * worker's database.
 */
export async function buildLibraryDatabase(
  client: CodecClient,
  index: LibraryIndex,
  training: readonly string[] = THESIS_TRAINING_CLIPS,
): Promise<{ info: PrimitiveDatabaseInfo; bytes: Uint8Array }> {
  const entries = training.map((wanted) => index.clips.find((e) => e.id === wanted || e.name === wanted || e.name === stemOf(wanted)));
  const missing = training.filter((_, i) => entries[i] === undefined);
  if (missing.length > 0) {
    throw new Error(
      `the primitive database is trained on ${training.join(' + ')}; not in the data folder (${index.folder ?? 'none'}): ${missing.join(', ')}`,
    );
  }
  const clips = libraryClips({ ...index, clips: entries.filter((e) => e !== undefined) });
  const sources = await Promise.all(clips.map((clip) => clip.load()));
  return trainedDatabase(client, sources);
}

/**
 * The database trained on `sources`: from the IndexedDB cache when an earlier page trained it
 * on the same clips, else trained in the worker and cached.
 */
export async function trainedDatabase(
  client: CodecClient,
  sources: ClipSource[],
): Promise<{ info: PrimitiveDatabaseInfo; bytes: Uint8Array; cached: boolean }> {
  const key = await trainingKey(sources);
  const bytes = await cachedDatabase(key);
  if (bytes !== undefined) {
    try {
      return { info: await client.call({ kind: 'loadPrimitiveDatabase', bytes }), bytes, cached: true };
    } catch (error) {
      // Written by a build whose database format this codec no longer reads: train again.
      console.warn('cached primitive database does not load; training again:', error);
      await forgetDatabase(key);
    }
  }
  const built = await client.call({ kind: 'buildPrimitiveDatabase', training: sources });
  await storeDatabase(key, built.bytes);
  return { ...built, cached: false };
}

/**
 * Primitive databases trained in the browser, kept in IndexedDB: a reload (the playground
 * again, or a participant resuming a study) loads the trained bytes in milliseconds instead
 * of training for seconds. An entry is keyed by the training clips' names and a SHA-256 of
 * their text — the build is seeded and deterministic, so the same clips give the same
 * database and different clips a different key. The cache is an optimisation only: when
 * IndexedDB is unavailable or an entry does not load, the caller trains as before.
 */
import { openDB, type DBSchema, type IDBPDatabase } from 'idb';
import { sha256Hex } from '../site/sha256.ts';
import type { ClipSource } from './codec-protocol.ts';

interface DatabaseCacheDb extends DBSchema {
  databases: { key: string; value: { key: string; bytes: Uint8Array; savedAt: string } };
}

export const DATABASE_CACHE_NAME = 'mocap-perception-lab-primitive-databases';

let opened: Promise<IDBPDatabase<DatabaseCacheDb>> | undefined;

function cache(): Promise<IDBPDatabase<DatabaseCacheDb>> {
  opened ??= openDB<DatabaseCacheDb>(DATABASE_CACHE_NAME, 1, {
    upgrade(database) {
      database.createObjectStore('databases', { keyPath: 'key' });
    },
  });
  return opened;
}

/** The cache key of a database trained on `sources`, in order. */
export async function trainingKey(sources: readonly ClipSource[]): Promise<string> {
  const hex = await sha256Hex(new TextEncoder().encode(JSON.stringify(sources)));
  return `${sources.map((s) => s.name).join('+')}:${hex}`;
}

/** The bytes stored under `key`, if any (undefined too when IndexedDB is unavailable). */
export async function cachedDatabase(key: string): Promise<Uint8Array | undefined> {
  try {
    return (await (await cache()).get('databases', key))?.bytes;
  } catch (error) {
    console.warn('primitive database cache unavailable:', error);
    return undefined;
  }
}

/** Stores `bytes` under `key`; a cache that cannot be written is reported on the console only. */
export async function storeDatabase(key: string, bytes: Uint8Array): Promise<void> {
  try {
    await (await cache()).put('databases', { key, bytes: bytes.slice(), savedAt: new Date().toISOString() });
  } catch (error) {
    console.warn('primitive database not cached:', error);
  }
}

/** Removes `key` (an entry that no longer loads). */
export async function forgetDatabase(key: string): Promise<void> {
  try {
    await (await cache()).delete('databases', key);
  } catch (error) {
    console.warn('primitive database cache unavailable:', error);
  }
}

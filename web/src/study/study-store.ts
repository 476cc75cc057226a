/**
 * IndexedDB persistence of sessions and trial records. A trial's record and the session state
 * that follows it are written in one transaction, so after a crash either both are stored or
 * neither is; records are keyed by their idempotent trial id, so writing one twice is harmless.
 */
import { openDB, type DBSchema, type IDBPDatabase } from 'idb';
import type { SessionRecord, TrialRecord } from './study-records.ts';

interface StudyDb extends DBSchema {
  sessions: { key: string; value: SessionRecord };
  trials: { key: string; value: TrialRecord; indexes: { bySession: string } };
}

export const STUDY_DB_NAME = 'mocap-perception-lab-study';

export class StudyStore {
  private constructor(private readonly db: IDBPDatabase<StudyDb>) {}

  static async open(name = STUDY_DB_NAME): Promise<StudyStore> {
    const db = await openDB<StudyDb>(name, 1, {
      upgrade(database) {
        database.createObjectStore('sessions', { keyPath: 'sessionKey' });
        database.createObjectStore('trials', { keyPath: 'trialId' }).createIndex('bySession', 'sessionKey');
      },
    });
    return new StudyStore(db);
  }

  session(sessionKey: string): Promise<SessionRecord | undefined> {
    return this.db.get('sessions', sessionKey);
  }

  sessions(): Promise<SessionRecord[]> {
    return this.db.getAll('sessions');
  }

  async saveSession(session: SessionRecord): Promise<void> {
    await this.db.put('sessions', session);
  }

  /** The record and the session state after it, atomically; resolves once durable. */
  async saveTrial(record: TrialRecord, session: SessionRecord): Promise<void> {
    const tx = this.db.transaction(['trials', 'sessions'], 'readwrite', { durability: 'strict' });
    await Promise.all([tx.objectStore('trials').put(record), tx.objectStore('sessions').put(session), tx.done]);
  }

  /** A session's records in presentation order. */
  async trials(sessionKey: string): Promise<TrialRecord[]> {
    const records = await this.db.getAllFromIndex('trials', 'bySession', sessionKey);
    return records.sort((a, b) => a.sequence - b.sequence);
  }

  close(): void {
    this.db.close();
  }
}

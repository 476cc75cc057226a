/**
 * IndexedDB persistence of sessions, trial records and the upload outbox. A trial's record,
 * the session state that follows it and the trial's outbox entry are written in one
 * transaction, so after a crash either all are stored or none is; records are keyed by their
 * idempotent ids, so writing one twice is harmless. Outbox entries leave only when a receiver
 * acknowledged them (upload-sender.ts).
 */
import { openDB, type DBSchema, type IDBPDatabase } from 'idb';
import type { SessionRecord, TrialRecord } from './study-records.ts';
import type { OutboxRecord } from './upload-wire.ts';

/** A record waiting for its receiver's acknowledgement. */
export interface OutboxEntry {
  recordId: string;
  sessionKey: string;
  /** Enqueue order within the session (trial sequence; events sort by their place). */
  order: number;
  record: OutboxRecord;
}

interface StudyDb extends DBSchema {
  sessions: { key: string; value: SessionRecord };
  trials: { key: string; value: TrialRecord; indexes: { bySession: string } };
  outbox: { key: string; value: OutboxEntry; indexes: { bySession: string } };
}

export const STUDY_DB_NAME = 'mocap-perception-lab-study';

export class StudyStore {
  private constructor(private readonly db: IDBPDatabase<StudyDb>) {}

  static async open(name = STUDY_DB_NAME): Promise<StudyStore> {
    const db = await openDB<StudyDb>(name, 2, {
      upgrade(database, oldVersion) {
        if (oldVersion < 1) {
          database.createObjectStore('sessions', { keyPath: 'sessionKey' });
          database.createObjectStore('trials', { keyPath: 'trialId' }).createIndex('bySession', 'sessionKey');
        }
        if (oldVersion < 2) database.createObjectStore('outbox', { keyPath: 'recordId' }).createIndex('bySession', 'sessionKey');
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

  /** The session state and any outbox entries that go with the change, atomically. */
  async saveSession(session: SessionRecord, queued: readonly OutboxEntry[] = []): Promise<void> {
    const tx = this.db.transaction(['sessions', 'outbox'], 'readwrite', { durability: 'strict' });
    await Promise.all([tx.objectStore('sessions').put(session), ...queued.map((e) => tx.objectStore('outbox').put(e)), tx.done]);
  }

  /** The record, the session state after it and their outbox entries, atomically; resolves once durable. */
  async saveTrial(record: TrialRecord, session: SessionRecord, queued: readonly OutboxEntry[] = []): Promise<void> {
    const tx = this.db.transaction(['trials', 'sessions', 'outbox'], 'readwrite', { durability: 'strict' });
    await Promise.all([
      tx.objectStore('trials').put(record),
      tx.objectStore('sessions').put(session),
      ...queued.map((e) => tx.objectStore('outbox').put(e)),
      tx.done,
    ]);
  }

  /** A session's records in presentation order. */
  async trials(sessionKey: string): Promise<TrialRecord[]> {
    const records = await this.db.getAllFromIndex('trials', 'bySession', sessionKey);
    return records.sort((a, b) => a.sequence - b.sequence);
  }

  /** A session's unacknowledged outbox entries, oldest first. */
  async outbox(sessionKey: string): Promise<OutboxEntry[]> {
    const entries = await this.db.getAllFromIndex('outbox', 'bySession', sessionKey);
    return entries.sort((a, b) => a.order - b.order || (a.recordId < b.recordId ? -1 : 1));
  }

  /** Drops acknowledged entries. */
  async acknowledge(recordIds: readonly string[]): Promise<void> {
    const tx = this.db.transaction('outbox', 'readwrite');
    await Promise.all([...recordIds.map((id) => tx.store.delete(id)), tx.done]);
  }

  close(): void {
    this.db.close();
  }
}

/**
 * Sends a session's outbox to its receiver while the participant goes on: started at once
 * after every durable answer (`kick`), never awaited by the trial flow, in batches within the
 * wire limits (upload-wire.ts), entries dropped only once acknowledged. Failures back off
 * (0.5 s doubling to 30 s) and retry; when the page is hidden or goes away, whatever is
 * pending goes out once more in a request that outlives the page. A reload finds the same
 * outbox in IndexedDB and sends the rest, and receivers drop what they already hold.
 */
import type { SessionRecord } from './study-records.ts';
import type { OutboxEntry, StudyStore } from './study-store.ts';
import { TransportError, type ResultsTransport } from './results-transport.ts';
import { MAX_BATCH_BYTES, MAX_BATCH_RECORDS, WIRE_VERSION, type SessionHeader, type UploadBatch } from './upload-wire.ts';

export interface UploadStatus {
  /** Entries waiting for an acknowledgement. */
  pending: number;
  /** Entries acknowledged since this page loaded. */
  acknowledged: number;
  /** Why the last attempt failed, or null after a success. */
  lastError: string | null;
  /**
   * `sending` while work remains, `idle` when all is acknowledged, `stopped` when the
   * receiver refused for good on this page (no receiver at the URL, a rejected batch): the
   * entries stay queued for the next load, and the completion page offers the files.
   */
  state: 'idle' | 'sending' | 'stopped';
}

const FIRST_DELAY_MS = 500;
const MAX_DELAY_MS = 30_000;

export function sessionHeader(session: SessionRecord): SessionHeader {
  const { sessionId, sessionKey, participant, protocolId, protocolHash, createdAt, recruitment } = session;
  return { sessionId, sessionKey, participant, protocolId, protocolHash, startedAt: createdAt, recruitment };
}

/** The oldest entries that fit one batch (at least one, so an entry is never stuck behind the limit). */
export function nextBatch(header: SessionHeader, entries: readonly OutboxEntry[]): UploadBatch {
  const batch: UploadBatch = { version: WIRE_VERSION, session: header, records: [] };
  let bytes = JSON.stringify(batch).length;
  for (const entry of entries) {
    const size = JSON.stringify(entry.record).length + 1;
    if (batch.records.length > 0 && (batch.records.length >= MAX_BATCH_RECORDS || bytes + size > MAX_BATCH_BYTES)) break;
    batch.records.push(entry.record);
    bytes += size;
  }
  return batch;
}

export class UploadSender {
  private running = false;
  private failures = 0;
  private status: UploadStatus = { pending: 0, acknowledged: 0, lastError: null, state: 'idle' };
  private wake: (() => void) | null = null;
  private readonly listeners = new Set<(status: UploadStatus) => void>();

  constructor(
    private readonly store: StudyStore,
    private readonly session: () => SessionRecord,
    private readonly transport: ResultsTransport,
    private readonly sleep: (ms: number, wake: Promise<void>) => Promise<void> = defaultSleep,
  ) {}

  get describe(): string {
    return this.transport.describe;
  }

  current(): UploadStatus {
    return this.status;
  }

  onChange(listener: (status: UploadStatus) => void): () => void {
    this.listeners.add(listener);
    return () => this.listeners.delete(listener);
  }

  /** Something was queued (or the page opened with a queue): send it, unless a run is on. */
  kick(): void {
    if (this.status.state === 'stopped') return;
    if (this.running) {
      // A run waiting out a back-off tries again now: the new entry may find the receiver back.
      this.wake?.();
      return;
    }
    this.running = true;
    void this.run().finally(() => {
      this.running = false;
    });
  }

  /** Resolves true once everything is acknowledged, false when `timeoutMs` passes or sending stopped. */
  async drain(timeoutMs: number): Promise<boolean> {
    this.kick();
    const deadline = Date.now() + timeoutMs;
    while (Date.now() < deadline) {
      await this.refreshPending();
      if (this.status.pending === 0 && !this.running) return true;
      if (this.status.state === 'stopped') return false;
      await new Promise((resolve) => setTimeout(resolve, 100));
    }
    return false;
  }

  /** The page is hidden or going away: one more send of everything pending that outlives the page. */
  async flush(): Promise<void> {
    if (this.status.state === 'stopped') return;
    const entries = await this.store.outbox(this.session().sessionKey);
    const header = sessionHeader(this.session());
    let rest = entries;
    while (rest.length > 0) {
      const batch = nextBatch(header, rest);
      rest = rest.slice(batch.records.length);
      // Not awaited in sequence: the page may have milliseconds left. Acknowledged ones leave the outbox if it does.
      void this.transport.send(batch, { final: true }).then(
        () => this.acknowledge(batch),
        () => undefined,
      );
    }
  }

  private async run(): Promise<void> {
    for (;;) {
      const entries = await this.store.outbox(this.session().sessionKey);
      this.update({ pending: entries.length });
      if (entries.length === 0) return this.update({ state: 'idle' });
      this.update({ state: 'sending' });
      const batch = nextBatch(sessionHeader(this.session()), entries);
      try {
        await this.transport.send(batch, { final: false });
        this.failures = 0;
        await this.acknowledge(batch);
        this.update({ lastError: null });
      } catch (error) {
        const message = error instanceof Error ? error.message : String(error);
        if (isFinal(error)) return this.update({ state: 'stopped', lastError: message });
        this.update({ lastError: message });
        const delay = Math.min(MAX_DELAY_MS, FIRST_DELAY_MS * 2 ** this.failures++);
        await this.sleep(delay * (0.75 + 0.5 * Math.random()), new Promise((resolve) => (this.wake = resolve)));
        this.wake = null;
      }
    }
  }

  private async acknowledge(batch: UploadBatch): Promise<void> {
    await this.store.acknowledge(batch.records.map((r) => r.recordId));
    this.update({ acknowledged: this.status.acknowledged + batch.records.length });
    await this.refreshPending();
  }

  private async refreshPending(): Promise<void> {
    this.update({ pending: (await this.store.outbox(this.session().sessionKey)).length });
  }

  private update(change: Partial<UploadStatus>): void {
    this.status = { ...this.status, ...change };
    for (const listener of this.listeners) listener(this.status);
  }
}

/**
 * Refusals that a retry on this page cannot change: no receiver at the URL (404, 405, 501: a static host), or a
 * batch it rejects (400, 403, 413, 422). Network failures, 408, 429 and 5xx are retried.
 */
function isFinal(error: unknown): boolean {
  if (!(error instanceof TransportError) || error.status === null) return false;
  return [400, 403, 404, 405, 413, 422, 501].includes(error.status);
}

function defaultSleep(ms: number, wake: Promise<void>): Promise<void> {
  return Promise.race([new Promise<void>((resolve) => setTimeout(resolve, ms)), wake]);
}

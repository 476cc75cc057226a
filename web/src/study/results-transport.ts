/**
 * Where the upload sender (upload-sender.ts) delivers result batches: an HTTP receiver or
 * JATOS (jatos.ts). A transport resolves only once the receiver has the batch durably, and
 * throws otherwise; the sender keeps the batch and tries again later.
 */
import type { UploadBatch } from './upload-wire.ts';

export interface ResultsTransport {
  /** Shown to the researcher on the results and completion pages, e.g. `POST api/records`. */
  readonly describe: string;
  /**
   * Delivers one batch. `final` marks the last chance before the page goes away
   * (`pagehide`): the transport must use a request that outlives the page (`keepalive`).
   */
  send(batch: UploadBatch, options: { final: boolean }): Promise<void>;
}

/** A receiver's refusal that names what it did not accept; kept in the outbox all the same. */
export class TransportError extends Error {
  constructor(
    message: string,
    /** HTTP status, or null for a network failure or a JATOS error. */
    readonly status: number | null,
  ) {
    super(message);
  }
}

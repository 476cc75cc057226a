/**
 * Main-thread side of the codec worker: typed, promise-returning calls. A call made with a
 * `lane` supersedes the earlier calls of that lane; those reject with `StaleRequestError`,
 * which callers ignore (a newer answer is on its way).
 */
import type { CodecAnswers, CodecRequest, CodecRequestBody, CodecResponse } from './codec-protocol.ts';

export class StaleRequestError extends Error {
  constructor() {
    super('superseded by a newer request');
    this.name = 'StaleRequestError';
  }
}

interface Pending {
  resolve(value: unknown): void;
  reject(error: Error): void;
}

export class CodecClient {
  private readonly worker: Worker;
  private readonly pending = new Map<number, Pending>();
  private readonly newestInLane = new Map<string, number>();
  private nextId = 1;

  constructor() {
    this.worker = new Worker(new URL('./codec-worker.ts', import.meta.url), { type: 'module' });
    this.worker.onmessage = (event: MessageEvent<CodecResponse>) => this.settle(event.data);
    this.worker.onerror = (event) => {
      const error = new Error(`codec worker failed: ${event.message || 'could not start'}`);
      for (const p of this.pending.values()) p.reject(error);
      this.pending.clear();
    };
  }

  call<K extends CodecRequestBody['kind']>(
    body: Extract<CodecRequestBody, { kind: K }>,
    lane?: string,
  ): Promise<CodecAnswers[K]> {
    const id = this.nextId++;
    if (lane !== undefined) this.newestInLane.set(lane, id);
    const request: CodecRequest = { ...body, id, lane };
    return new Promise<CodecAnswers[K]>((resolve, reject) => {
      this.pending.set(id, { resolve: resolve as (value: unknown) => void, reject });
      this.worker.postMessage(request);
    }).then((value) => {
      // An answer that arrives after a newer call of its lane was made is stale too.
      if (lane !== undefined && this.newestInLane.get(lane) !== id) throw new StaleRequestError();
      return value;
    });
  }

  private settle(response: CodecResponse): void {
    const pending = this.pending.get(response.id);
    if (pending === undefined) return;
    this.pending.delete(response.id);
    if ('stale' in response) pending.reject(new StaleRequestError());
    else if (response.ok) pending.resolve(response.value);
    else pending.reject(new Error(response.error));
  }
}

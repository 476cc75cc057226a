/**
 * Web Worker that owns the WASM codec: parses clips, encodes, decodes and evaluates, so the
 * page stays responsive on long clips. This file is the message loop (queue, lanes, replies);
 * worker/handlers.ts answers each request, worker/clip-session.ts holds each loaded clip.
 */
import { loadCodecModule } from './wasm-codec.ts';
import type { CodecRequest, CodecResponse } from './codec-protocol.ts';
import { ClipSessions } from './worker/clip-session.ts';
import { answerBuffers, handle } from './worker/handlers.ts';
import { LoadedDatabase } from './worker/loaded-database.ts';

/** The loaded clips, one session each, keyed by the page's clip key. */
const clips = new ClipSessions();
/** Clip-independent: the database the codec module holds for the worker's lifetime. */
const database = new LoadedDatabase();
const queue: CodecRequest[] = [];
/** Newest request id seen per lane; queued requests older than it are stale. */
const newestInLane = new Map<string, number>();
let draining = false;

self.onmessage = (event: MessageEvent<CodecRequest>) => {
  const request = event.data;
  if (request.lane !== undefined) newestInLane.set(request.lane, request.id);
  queue.push(request);
  scheduleDrain();
};

/** One request per task, so messages that arrive meanwhile can mark queued ones stale. */
function scheduleDrain(): void {
  if (draining) return;
  draining = true;
  setTimeout(drainOne, 0);
}

async function drainOne(): Promise<void> {
  // A new picture goes before the figures of an older one (those are superseded anyway).
  const picture = queue[0]?.lane === 'report' ? queue.findIndex((r) => r.lane === 'preview') : -1;
  const request = picture > 0 ? queue.splice(picture, 1)[0] : queue.shift();
  if (request !== undefined) {
    if (request.lane !== undefined && newestInLane.get(request.lane) !== request.id) {
      reply({ id: request.id, stale: true });
    } else {
      try {
        const value = handle(request, { module: await loadCodecModule(), clips, database });
        reply({ id: request.id, ok: true, value }, answerBuffers(value));
      } catch (error) {
        reply({ id: request.id, ok: false, error: error instanceof Error ? error.message : String(error) });
      }
    }
  }
  draining = false;
  if (queue.length > 0) scheduleDrain();
}

function reply(response: CodecResponse, transfer: Transferable[] = []): void {
  postMessage(response, { transfer });
}

/**
 * The HTTP side of the self-hosted receiver (web/deploy/DEPLOY.md): the results transport,
 * `POST <url>` with the batch as JSON and the session's write key as a bearer token (`final`
 * sends use `keepalive`, which lets the request finish after the page is gone), and the
 * condition assignment.
 */
import type { Assignment } from './conditions.ts';
import { TransportError, type ResultsTransport } from './results-transport.ts';
import type { SessionRecord } from './study-records.ts';
import { sessionHeader } from './upload-sender.ts';
import { WIRE_VERSION, type AssignAnswer, type AssignRequest, type UploadAck } from './upload-wire.ts';

export function httpTransport(url: string, writeKey: string, fetcher: typeof fetch = (...args) => fetch(...args)): ResultsTransport {
  return {
    describe: `POST ${url}`,
    async send(batch, { final }) {
      let response: Response;
      try {
        response = await fetcher(url, {
          method: 'POST',
          headers: { 'content-type': 'application/json', authorization: `Bearer ${writeKey}` },
          body: JSON.stringify(batch),
          keepalive: final,
        });
      } catch (error) {
        throw new TransportError(`${url}: ${error instanceof Error ? error.message : String(error)}`, null);
      }
      if (!response.ok) {
        const detail = await response.json().then((body: { error?: string }) => body.error, () => undefined);
        throw new TransportError(`${url}: HTTP ${response.status}${detail ? ` (${detail})` : ''}`, response.status);
      }
      const ack = (await response.json().catch(() => null)) as UploadAck | null;
      const answered = new Set([...(ack?.stored ?? []), ...(ack?.duplicates ?? [])]);
      const missing = batch.records.filter((r) => !answered.has(r.recordId));
      if (missing.length > 0) throw new TransportError(`${url}: the answer does not acknowledge ${missing.length} of ${batch.records.length} records`, response.status);
    },
  };
}

/**
 * Asks the self-hosted receiver for the session's condition group (`POST <url>`, upload-wire.ts
 * `AssignRequest`). Throws with the receiver's reason when it cannot answer; the caller falls
 * back to the hash rule.
 */
export async function httpAssign(url: string, session: SessionRecord, fetcher: typeof fetch = (...args) => fetch(...args)): Promise<Assignment> {
  const request: AssignRequest = { version: WIRE_VERSION, session: sessionHeader(session) };
  const response = await fetcher(url, {
    method: 'POST',
    headers: { 'content-type': 'application/json', authorization: `Bearer ${session.writeKey}` },
    body: JSON.stringify(request),
  });
  const body = (await response.json().catch(() => null)) as (AssignAnswer & { error?: string }) | null;
  if (!response.ok || typeof body?.condition !== 'string') throw new Error(`${url}: HTTP ${response.status}${body?.error ? ` (${body.error})` : ''}`);
  return { condition: body.condition, method: body.method };
}

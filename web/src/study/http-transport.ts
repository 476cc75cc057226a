/**
 * The HTTP results transport: `POST <url>` with the batch as JSON and the session's write key
 * as a bearer token (web/deploy/DEPLOY.md). `final` sends use `keepalive`, which lets the
 * request finish after the page is gone.
 */
import { TransportError, type ResultsTransport } from './results-transport.ts';
import type { UploadAck } from './upload-wire.ts';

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

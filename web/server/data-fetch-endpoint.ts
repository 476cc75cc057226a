/**
 * Dev-server side of the playground's "Get the CMU sample clips" (web/src/library/sample-fetch.ts):
 * `GET /mocap-data/fetch` says whether it is offered (only when the data-folder resolution fell
 * through to the fetch cache, so it never writes into a folder the user chose), and
 * `POST /mocap-data/fetch` runs the same fetch as `npm run data -- fetch`, streaming its
 * events as one JSON object per line.
 */
import { readFile } from 'node:fs/promises';
import type { IncomingMessage, ServerResponse } from 'node:http';
import type { ClipMetadataFile } from '../src/library/clip-metadata.ts';
import { CMU_TERMS, fetchInto, mirrorsFromEnv, planFetch, type FetchEvent } from './cmu-fetch.ts';
import { describe } from './data-fetch-cli.ts';
import { chooseDataDir } from './data-dir.ts';

export const SAMPLE_FETCH_PATH = '/mocap-data/fetch';

/** Offer: `available` false means the page shows no button. */
export interface SampleFetchOffer {
  available: boolean;
  target: string | null;
  files: number;
  terms: string;
}

/** Last line of a POST's stream. */
export type SampleFetchEnd = { kind: 'done'; ok: boolean; message: string; failed: string[] };

let running = false;

export async function handleSampleFetch(req: IncomingMessage, res: ServerResponse, options: { repoRoot: string; metadataFile: string }): Promise<void> {
  const target = chooseDataDir(options.repoRoot).fetchTarget ?? null;
  const table = JSON.parse(await readFile(options.metadataFile, 'utf8')) as ClipMetadataFile;
  const plan = planFetch(table, [], mirrorsFromEnv());
  if (req.method === 'GET') {
    const offer: SampleFetchOffer = { available: target !== null, target, files: plan.length, terms: CMU_TERMS };
    res.setHeader('Content-Type', 'application/json');
    res.setHeader('Cache-Control', 'no-store');
    return void res.end(JSON.stringify(offer));
  }
  if (req.method !== 'POST') return sendText(res, 405, 'GET or POST');
  // A page of another site must not start downloads on this machine.
  if (req.headers.origin !== undefined && req.headers.origin !== `http://${req.headers.host}`) return sendText(res, 403, 'same-origin requests only');
  if (target === null) return sendText(res, 409, 'MOCAP_DATA_DIR or ../shared/mocap is in use; fetch into it with `npm run data -- fetch --out DIR`');
  if (running) return sendText(res, 409, 'a fetch is already running');
  running = true;
  res.setHeader('Content-Type', 'application/x-ndjson');
  res.setHeader('Cache-Control', 'no-store');
  const send = (line: FetchEvent | SampleFetchEnd) => res.write(`${JSON.stringify(line)}\n`);
  try {
    const summary = await fetchInto(target, plan, send);
    const failed = summary.failed.map((f) => f.message);
    send({ kind: 'done', ok: failed.length === 0, message: describe(summary), failed });
  } catch (error) {
    send({ kind: 'done', ok: false, message: error instanceof Error ? error.message : String(error), failed: [] });
  } finally {
    running = false;
    res.end();
  }
}

function sendText(res: ServerResponse, status: number, text: string): void {
  res.statusCode = status;
  res.setHeader('Content-Type', 'text/plain; charset=utf-8');
  res.end(text);
}

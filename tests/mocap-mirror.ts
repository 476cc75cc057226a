/**
 * A local stand-in for mocap.cs.cmu.edu and raw.githubusercontent.com (neither reachable from
 * the test machines): serves the shared clips on 127.0.0.1 in CMU's layout at `/cmu/`
 * (`subjects/SS/SS.asf`, `subjects/SS/SS_TT.amc`) and the BVH conversions at `/github/` under
 * the `<repo>/<commit>/<path>` their table entries name, with HTTP Range support. `faults`
 * make it misbehave the ways a real download can.
 */
import { createServer, type Server } from 'node:http';
import { readFileSync } from 'node:fs';
import type { AddressInfo } from 'node:net';
import path from 'node:path';
import type { ClipMetadataFile } from '../web/src/library/clip-metadata.ts';

export type Fault =
  | { kind: 'status'; status: number }
  /** Serves only the first `bytes`, with a Content-Length that says so. */
  | { kind: 'truncate'; bytes: number }
  /** Serves another data-folder file's bytes under this name. */
  | { kind: 'substitute'; file: string }
  /** Announces the whole length, then drops the connection after `bytes`. */
  | { kind: 'cut'; bytes: number };

export interface Mirror {
  /** `--mirror` and `--bvh-mirror` values. */
  cmu: string;
  github: string;
  /** Keyed by data-folder path, e.g. `asf-amc/02/02_01.amc`; applied to every request for it. */
  faults: Map<string, Fault>;
  /** Every request: data-folder path and its Range header. */
  requests: Array<{ file: string | null; range?: string }>;
  close(): Promise<void>;
}

export async function startMirror(dataDir: string, table: ClipMetadataFile): Promise<Mirror> {
  const bySource = new Map<string, string>();
  for (const [key, entry] of Object.entries(table.clips)) {
    if (entry.source !== undefined) bySource.set(`${entry.source.repo}/${entry.source.commit}/${entry.source.path}`, key);
  }
  const faults = new Map<string, Fault>();
  const requests: Mirror['requests'] = [];
  const server: Server = createServer((req, res) => {
    const pathname = decodeURIComponent(new URL(req.url ?? '/', 'http://mirror').pathname);
    const cmu = /^\/cmu\/subjects\/(\d+)\/(\1(?:_\d+)?\.(?:asf|amc))$/.exec(pathname);
    const file = cmu !== null ? `asf-amc/${cmu[1]}/${cmu[2]}` : (bySource.get(pathname.replace(/^\/github\//, '')) ?? null);
    requests.push({ file, range: req.headers.range });
    const fault = file === null ? undefined : faults.get(file);
    let body: Buffer;
    try {
      if (file === null) throw new Error('not mirrored');
      if (fault?.kind === 'status') throw Object.assign(new Error('fault'), { status: fault.status });
      body = readFileSync(path.join(dataDir, fault?.kind === 'substitute' ? fault.file : file));
    } catch (error) {
      res.writeHead((error as { status?: number }).status ?? 404, { 'Content-Type': 'text/plain' });
      return void res.end('not found');
    }
    if (fault?.kind === 'truncate') body = body.subarray(0, fault.bytes);
    const range = /^bytes=(\d+)-$/.exec(req.headers.range ?? '');
    const start = range === null ? 0 : Number(range[1]);
    if (start >= body.length && range !== null) {
      res.writeHead(416, { 'Content-Range': `bytes */${body.length}` });
      return void res.end();
    }
    const headers = { 'Content-Type': 'application/octet-stream', 'Content-Length': String(body.length - start), 'Accept-Ranges': 'bytes' };
    if (range === null) res.writeHead(200, headers);
    else res.writeHead(206, { ...headers, 'Content-Range': `bytes ${start}-${body.length - 1}/${body.length}` });
    if (fault?.kind === 'cut') {
      // Close the connection cleanly (FIN) once the bytes are out: a reset could make the client's
      // kernel drop bytes it had received but not yet read, so the cut would land anywhere below them.
      res.write(body.subarray(start, Math.max(start, fault.bytes)), () => res.socket?.end());
      return;
    }
    res.end(body.subarray(start));
  });
  await new Promise<void>((resolve) => server.listen(0, '127.0.0.1', resolve));
  const base = `http://127.0.0.1:${(server.address() as AddressInfo).port}`;
  return {
    cmu: `${base}/cmu/`,
    github: `${base}/github/`,
    faults,
    requests,
    close: () => new Promise<void>((resolve) => server.close(() => resolve())),
  };
}

/**
 * Protocol files on disk as `site.json` lists them: id, hash and where the page fetches them.
 * Shared by the dev server (every file, listed even when broken so the page can say why) and
 * the study builder (only valid ones; it refuses the rest).
 */
import { readFile, readdir } from 'node:fs/promises';
import path from 'node:path';
import type { SiteProtocol } from '../src/site/site-manifest.ts';
import { protocolHash, validateProtocol, type Protocol } from '../src/study/protocol.ts';

export interface ProtocolFile {
  /** The protocol's `id`, or the file's stem when the file cannot be read as one. */
  id: string;
  path: string;
  /** The parsed JSON, as written (before schema defaults). */
  raw: unknown;
  hash: string;
  /** Null when valid; else why not, one problem per line. */
  problems: string | null;
  protocol: Protocol | null;
}

export async function readProtocolFile(file: string): Promise<ProtocolFile> {
  const stem = path.basename(file).replace(/\.json$/, '');
  let raw: unknown;
  try {
    raw = JSON.parse(await readFile(file, 'utf8'));
  } catch (error) {
    return { id: stem, path: file, raw: null, hash: '', problems: `${file}: ${error instanceof Error ? error.message : String(error)}`, protocol: null };
  }
  const result = validateProtocol(raw);
  const id = typeof (raw as { id?: unknown })?.id === 'string' ? (raw as { id: string }).id : stem;
  return {
    id,
    path: file,
    raw,
    hash: await protocolHash(raw),
    problems: result.ok ? null : `${file} is not a valid protocol:\n${result.errors.join('\n')}`,
    protocol: result.ok ? result.protocol : null,
  };
}

/** Every `*.json` protocol in `dir` (not the schema), sorted by file name. */
export async function protocolFilesIn(dir: string): Promise<ProtocolFile[]> {
  const names = (await readdir(dir)).filter((n) => n.endsWith('.json') && n !== 'protocol.schema.json').sort();
  return Promise.all(names.map((n) => readProtocolFile(path.join(dir, n))));
}

/** The manifest entry of a protocol served at `protocols/<id>.json`. */
export function siteEntry(file: ProtocolFile): SiteProtocol {
  return { id: file.id, file: `protocols/${encodeURIComponent(file.id)}.json`, hash: file.hash };
}

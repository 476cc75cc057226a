/**
 * Fetches site files while counting their bytes, for the loading screen's progress bar. The
 * expected sizes come from the manifests (Content-Length is the compressed size when a server
 * gzips), so the bar's total is known before the first byte arrives.
 */
import { siteUrl } from './site-manifest.ts';

export type ProgressListener = (bytesDone: number) => void;

/** The bytes of `path` (relative to the page); `onBytes` hears the running count. */
export async function fetchBytes(path: string, onBytes: ProgressListener = () => undefined): Promise<Uint8Array> {
  const response = await fetch(siteUrl(path));
  if (!response.ok) throw new Error(`${path}: HTTP ${response.status}`);
  if (response.body === null) {
    const bytes = new Uint8Array(await response.arrayBuffer());
    onBytes(bytes.length);
    return bytes;
  }
  const chunks: Uint8Array[] = [];
  let done = 0;
  const reader = response.body.getReader();
  for (;;) {
    const { done: finished, value } = await reader.read();
    if (finished) break;
    chunks.push(value);
    done += value.length;
    onBytes(done);
  }
  const bytes = new Uint8Array(done);
  let offset = 0;
  for (const chunk of chunks) {
    bytes.set(chunk, offset);
    offset += chunk.length;
  }
  return bytes;
}

/**
 * SHA-256 as lowercase hex (Web Crypto, in the browser and in Node): the one content hash the
 * page records and compares (protocol hashes, the database's digest, the database cache key).
 */
export async function sha256Hex(bytes: Uint8Array): Promise<string> {
  const digest = await crypto.subtle.digest('SHA-256', bytes as Uint8Array<ArrayBuffer>);
  return [...new Uint8Array(digest)].map((b) => b.toString(16).padStart(2, '0')).join('');
}

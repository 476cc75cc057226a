/**
 * The protocols this site offers, as its `site.json` lists them: a study build folder holds
 * the ones it was built with (web/deploy/), the dev server every file of study-protocols/ and,
 * in development and test builds, study-protocols/test/.
 */
import { siteManifest, siteUrl, type SiteProtocol } from '../site/site-manifest.ts';
import { protocolHash, validateProtocol, type Protocol } from './protocol.ts';

export interface LoadedProtocol {
  protocol: Protocol;
  hash: string;
  /** The manifest entry: where the file is and the database built for it. */
  site: SiteProtocol;
}

export async function loadProtocol(id: string): Promise<LoadedProtocol> {
  const { protocols } = await siteManifest();
  const site = protocols.find((p) => p.id === id);
  if (site === undefined) {
    const available = protocols.map((p) => p.id).sort();
    throw new Error(`study: no protocol "${id}"; available: ${available.length > 0 ? available.join(', ') : '(none in this build)'}`);
  }
  const response = await fetch(siteUrl(site.file), { cache: 'no-cache' });
  if (!response.ok) throw new Error(`${site.file}: HTTP ${response.status}`);
  let raw: unknown;
  try {
    raw = await response.json();
  } catch (error) {
    throw new Error(`${site.file} is not JSON: ${error instanceof Error ? error.message : String(error)}`);
  }
  const result = validateProtocol(raw);
  if (!result.ok) throw new Error(`${id}.json is not a valid protocol:\n${result.errors.join('\n')}`);
  const hash = await protocolHash(raw);
  if (hash !== site.hash) throw new Error(`${site.file}: its SHA-256 is not the one site.json lists (a half-updated deployment?); reload later`);
  return { protocol: result.protocol, hash, site };
}

/**
 * `site.json`: what a build folder (or the dev server) offers — its protocols, the primitive
 * database each needs, who receives the results, and how many bytes a participant loads.
 * Layout and fields: web/deploy/DEPLOY.md. Every URL is relative to the page, so a folder
 * works at any sub-path.
 */

export const SITE_KIND = 'mocap-perception-lab-site';

export interface SiteDatabase {
  /** Path in the folder, e.g. `primitive-db/<sha256>.mpdb`. */
  file: string;
  /** SHA-256 (hex) of the file; stored with every trial encoded with it. */
  sha256: string;
  bytes: number;
  /** The training clips, as `mocap-codec db build --train` took them. */
  training: string[];
}

export interface SiteProtocol {
  id: string;
  file: string;
  /** SHA-256 of the protocol's canonical JSON (protocol.ts `protocolHash`). */
  hash: string;
  /** Built at build time for `primitives` protocols; absent on the dev server, which trains it in the page. */
  database?: SiteDatabase;
}

export interface SiteManifest {
  kind: typeof SITE_KIND;
  version: 1;
  mode: 'development' | 'production' | 'test';
  /**
   * `protocol`: each protocol's `upload` block names the receiver (a study build); `jatos`:
   * `jatos.appendResultData` (a JATOS package); `none`: results stay in the browser (the dev server).
   */
  receiver: 'protocol' | 'jatos' | 'none';
  protocols: SiteProtocol[];
  /** The app's WASM codec module, when the build knows it (the loading screen counts its bytes). */
  codec?: { file: string; bytes: number };
}

/** A URL of the site, relative to the page (the folder's root). */
export function siteUrl(path: string): string {
  return new URL(path, document.baseURI).href;
}

let manifest: Promise<SiteManifest> | undefined;

/** The site's manifest, fetched once per page. */
export function siteManifest(): Promise<SiteManifest> {
  manifest ??= fetch(siteUrl('site.json'), { cache: 'no-cache' }).then(async (response) => {
    if (!response.ok) throw new Error(`site.json: HTTP ${response.status} (is this a study build folder?)`);
    const value = (await response.json()) as SiteManifest;
    if (value.kind !== SITE_KIND) throw new Error('site.json: not a Mocap Perception Lab site manifest');
    return value;
  });
  return manifest;
}

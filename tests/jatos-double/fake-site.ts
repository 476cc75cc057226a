/**
 * A small site folder shaped like build-site.ts's output (index.html with a Vite module
 * script, an asset, site.json with `receiver: "jatos"`, the protocol files as written), so the
 * packaging and transport unit tests run without building the app and the codec.
 */
import { createHash } from 'node:crypto';
import { mkdir, readFile, writeFile } from 'node:fs/promises';
import path from 'node:path';
import { canonicalJson } from '../../web/src/study/protocol.ts';
import { SITE_KIND, type SiteManifest } from '../../web/src/site/site-manifest.ts';

export const FAKE_INDEX_HTML = `<!doctype html>
<html lang="en">
  <head>
    <meta charset="UTF-8" />
    <title>Mocap Perception Lab</title>
    <script type="module" crossorigin src="./assets/index-Bq1x.js"></script>
    <link rel="stylesheet" crossorigin href="./assets/index-Cw2y.css">
  </head>
  <body></body>
</html>
`;

/** Writes the folder; `protocolFiles` are repo-relative paths of real protocols, in component order. */
export async function writeFakeSite(dir: string, repoRoot: string, protocolFiles: string[], receiver: SiteManifest['receiver'] = 'jatos'): Promise<SiteManifest> {
  await mkdir(path.join(dir, 'assets'), { recursive: true });
  await mkdir(path.join(dir, 'protocols'), { recursive: true });
  await writeFile(path.join(dir, 'index.html'), FAKE_INDEX_HTML);
  await writeFile(path.join(dir, 'assets', 'index-Bq1x.js'), 'console.log("app");\n');
  await writeFile(path.join(dir, 'assets', 'index-Cw2y.css'), 'body{margin:0}\n');
  const protocols = [];
  for (const file of protocolFiles) {
    const text = await readFile(path.join(repoRoot, file), 'utf8');
    const id = (JSON.parse(text) as { id: string }).id;
    await writeFile(path.join(dir, 'protocols', `${id}.json`), text);
    protocols.push({ id, file: `protocols/${id}.json`, hash: createHash('sha256').update(canonicalJson(JSON.parse(text))).digest('hex') });
  }
  const manifest: SiteManifest = { kind: SITE_KIND, version: 1, mode: 'test', receiver, protocols };
  await writeFile(path.join(dir, 'site.json'), `${JSON.stringify(manifest, null, 1)}\n`);
  return manifest;
}

/**
 * Dev-server plugin: `site.json` and `protocols/<id>.json` for every file of study-protocols/
 * and study-protocols/test/, read afresh on each request, so the page loads protocols the
 * same way from `vite` as from a study build folder (web/deploy/DEPLOY.md). No database is
 * listed: the dev page trains the primitive database itself; and no receiver: results stay in
 * the browser (run `serve:study` on a build to receive them).
 */
import { readFile } from 'node:fs/promises';
import path from 'node:path';
import type { Plugin } from 'vite';
import type { ServerResponse } from 'node:http';
import { SITE_KIND, type SiteManifest } from '../src/site/site-manifest.ts';
import { protocolFilesIn, siteEntry, type ProtocolFile } from './protocol-files.ts';

export function studySitePlugin(options: { protocolsDir: string }): Plugin {
  const all = async (): Promise<ProtocolFile[]> => [
    ...(await protocolFilesIn(options.protocolsDir)),
    ...(await protocolFilesIn(path.join(options.protocolsDir, 'test'))),
  ];
  return {
    name: 'study-site',
    configureServer(server) {
      server.middlewares.use(async (req, res, next) => {
        const { pathname } = new URL(req.url ?? '/', 'http://localhost');
        try {
          if (pathname === '/site.json') {
            const manifest: SiteManifest = { kind: SITE_KIND, version: 1, mode: 'development', receiver: 'none', protocols: (await all()).map(siteEntry) };
            return sendJson(res, JSON.stringify(manifest));
          }
          const match = /^\/protocols\/([^/]+)\.json$/.exec(pathname);
          if (match === null) return next();
          const file = (await all()).find((f) => f.id === decodeURIComponent(match[1]));
          if (file === undefined) return sendText(res, 404, 'no such protocol');
          return sendJson(res, await readFile(file.path, 'utf8'));
        } catch (error) {
          sendText(res, 500, error instanceof Error ? error.message : String(error));
        }
      });
    },
  };
}

function sendJson(res: ServerResponse, body: string): void {
  res.setHeader('Content-Type', 'application/json');
  res.setHeader('Cache-Control', 'no-store');
  res.end(body);
}

function sendText(res: ServerResponse, status: number, text: string): void {
  res.statusCode = status;
  res.setHeader('Content-Type', 'text/plain; charset=utf-8');
  res.end(text);
}

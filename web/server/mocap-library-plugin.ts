/**
 * Dev-server plugin: serves the mocap data folder read-only at `/mocap-data/…` and its
 * listing at `/mocap-data/index.json`, so the page can offer the shared clips without copying
 * them into the repo; `/mocap-data/fetch` gets the CMU clips when there are none
 * (./data-fetch-endpoint.ts).
 */
import { createReadStream } from 'node:fs';
import { readFile } from 'node:fs/promises';
import path from 'node:path';
import type { Plugin } from 'vite';
import type { ServerResponse } from 'node:http';
import { buildClipIndex } from './clip-index.ts';
import type { LibraryIndex } from '../src/library/library-index.ts';
import { chooseDataDir, resolveInsideDataDir } from './data-dir.ts';
import { SAMPLE_FETCH_PATH, handleSampleFetch } from './data-fetch-endpoint.ts';
import type { ClipMetadataFile } from '../src/library/clip-metadata.ts';

export const MOCAP_DATA_PREFIX = '/mocap-data/';

export function mocapLibraryPlugin(options: { repoRoot: string; metadataFile: string }): Plugin {
  return {
    name: 'mocap-library',
    configureServer(server) {
      const first = chooseDataDir(options.repoRoot);
      server.config.logger.info(first.dir === null ? `mocap data: none (${first.message})` : `mocap data: ${first.dir}`);

      server.middlewares.use(async (req, res, next) => {
        const url = new URL(req.url ?? '/', 'http://localhost');
        if (!url.pathname.startsWith(MOCAP_DATA_PREFIX)) return next();
        try {
          if (url.pathname === SAMPLE_FETCH_PATH) return await handleSampleFetch(req, res, options);
          if (req.method !== 'GET' && req.method !== 'HEAD') return sendText(res, 405, 'read-only');
          // Chosen per request: clips fetched from the page are served without a restart.
          const choice = chooseDataDir(options.repoRoot);
          const relative = url.pathname.slice(MOCAP_DATA_PREFIX.length);
          if (relative === 'index.json') {
            const index: LibraryIndex =
              choice.dir === null
                ? { folder: null, clips: [], message: choice.message }
                : await buildClipIndex(choice.dir, await readMetadata(options.metadataFile));
            res.setHeader('Content-Type', 'application/json');
            res.setHeader('Cache-Control', 'no-store');
            res.end(JSON.stringify(index));
            return;
          }
          const file = choice.dir === null ? null : resolveInsideDataDir(choice.dir, relative);
          if (file === null) return sendText(res, 404, 'not found');
          res.setHeader('Content-Type', 'text/plain; charset=utf-8');
          res.setHeader('Content-Disposition', `inline; filename="${path.basename(file)}"`);
          if (req.method === 'HEAD') return void res.end();
          createReadStream(file).pipe(res);
        } catch (error) {
          sendText(res, 500, error instanceof Error ? error.message : String(error));
        }
      });
    },
  };
}

async function readMetadata(file: string): Promise<ClipMetadataFile> {
  return JSON.parse(await readFile(file, 'utf8')) as ClipMetadataFile;
}

function sendText(res: ServerResponse, status: number, text: string): void {
  res.statusCode = status;
  res.setHeader('Content-Type', 'text/plain; charset=utf-8');
  res.end(text);
}

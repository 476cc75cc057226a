/** Vite app rooted at web/; static files from public/, the codec from wasm/pkg. */
import { fileURLToPath } from 'node:url';
import path from 'node:path';
import { defineConfig } from 'vite';
import { mocapLibraryPlugin } from './server/mocap-library-plugin.ts';
import { studySitePlugin } from './server/study-site-plugin.ts';

const webDir = path.dirname(fileURLToPath(import.meta.url));
const repoRoot = path.resolve(webDir, '..');

export default defineConfig({
  root: webDir,
  // Relative asset URLs: a build folder runs at any sub-path (web/deploy/DEPLOY.md).
  base: './',
  publicDir: path.join(repoRoot, 'public'),
  plugins: [
    mocapLibraryPlugin({ repoRoot, metadataFile: path.join(repoRoot, 'public', 'cmu-clip-metadata.json') }),
    studySitePlugin({ protocolsDir: path.join(repoRoot, 'study-protocols') }),
  ],
  server: {
    fs: { allow: [webDir, path.join(repoRoot, 'wasm', 'pkg'), path.join(repoRoot, 'node_modules')] },
  },
  // The codec worker imports the wasm-bindgen ES module glue, so it must be an ES worker.
  worker: { format: 'es' },
  // three.js alone is ~600 kB minified; warn only beyond that.
  build: { outDir: path.join(repoRoot, 'dist'), emptyOutDir: true, target: 'es2022', chunkSizeWarningLimit: 800 },
});

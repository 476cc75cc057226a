#!/usr/bin/env node
// Runs one of the project's TypeScript command-line modules: `node web/run-ts.mjs FILE.ts
// ARGS…` loads FILE.ts through Vite's module runner (Node 20 cannot load TypeScript itself)
// and calls its `main(args, repoRoot)`. A rejected main prints its message and exits 1.
import path from 'node:path';
import { fileURLToPath } from 'node:url';
import { runnerImport } from 'vite';

const repoRoot = path.resolve(path.dirname(fileURLToPath(import.meta.url)), '..');
const [file, ...args] = process.argv.slice(2);
if (file === undefined) {
  console.error('usage: node web/run-ts.mjs FILE.ts [ARGS…]');
  process.exit(2);
}
const { module } = await runnerImport(path.resolve(file), { root: repoRoot, configFile: false, logLevel: 'error' });
try {
  await module.main(args, repoRoot);
} catch (error) {
  console.error(error instanceof Error ? error.message : String(error));
  process.exit(1);
}

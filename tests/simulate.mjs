#!/usr/bin/env node
// Runs web/src/study/simulate-cli.ts through Vite's module runner (Node 20 cannot load
// TypeScript); `npm run simulate -- <command>`, see that file for the commands.
import path from 'node:path';
import { fileURLToPath } from 'node:url';
import { runnerImport } from 'vite';

const repoRoot = path.resolve(path.dirname(fileURLToPath(import.meta.url)), '..');
const { module } = await runnerImport(path.join(repoRoot, 'web/src/study/simulate-cli.ts'), {
  root: repoRoot,
  configFile: false,
  logLevel: 'error',
});
module.main(process.argv.slice(2), repoRoot);

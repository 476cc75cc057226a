/**
 * Deployed studies for the end-to-end tests: the test-mode study folder the global setup
 * built (`npm run build:study -- --mode test`), served the two ways a lab serves it — by the
 * self-hosted receiver (`npm run serve:study`, a real child process with a real SQLite file)
 * and by a plain static server (Python's http.server) — under a sub-path, on 127.0.0.1 only.
 */
import { spawn, type ChildProcess } from 'node:child_process';
import { mkdirSync, mkdtempSync, symlinkSync } from 'node:fs';
import { createServer } from 'node:net';
import { tmpdir } from 'node:os';
import path from 'node:path';
import type { Page } from '@playwright/test';
import { repoRoot } from '../data-dir.ts';
import type { AutomationTrial } from '../../web/src/study/automation.ts';

/** Where the global setup wrote the test-mode study folder (tests/e2e/global-setup.ts). */
export const STUDY_BUILD_DIR = path.join(repoRoot, 'test-results', 'study-build');

/** The protocols that folder holds, as the setup passes them to build:study. */
export const STUDY_BUILD_PROTOCOLS = [
  'study-protocols/2afc-staircase-et.json',
  'study-protocols/dscqs-spiht.json',
  'study-protocols/test/2afc-fast.json',
  'study-protocols/test/preflight-fast.json',
];

export async function freePort(): Promise<number> {
  return new Promise((resolve, reject) => {
    const server = createServer();
    server.once('error', reject);
    server.listen(0, '127.0.0.1', () => {
      const { port } = server.address() as { port: number };
      server.close(() => resolve(port));
    });
  });
}

/** Resolves with the first stdout line matching `pattern`; rejects if the process exits first. */
function lineFrom(child: ChildProcess, pattern: RegExp, what: string): Promise<RegExpExecArray> {
  return new Promise((resolve, reject) => {
    let out = '';
    let err = '';
    const onData = (chunk: Buffer) => {
      out += chunk.toString();
      const match = pattern.exec(out);
      if (match !== null) {
        child.stdout!.off('data', onData);
        resolve(match);
      }
    };
    child.stdout!.on('data', onData);
    child.stderr!.on('data', (chunk: Buffer) => (err += chunk.toString()));
    child.once('exit', (code) => reject(new Error(`${what} exited (${code}) before it was ready:\n${out}${err}`)));
  });
}

export interface Receiver {
  /** The study's URL under the prefix, e.g. `http://127.0.0.1:PORT/studies/et/`. */
  url: string;
  port: number;
  token: string;
  db: string;
  /** Researcher-side GET with the admin token. */
  admin(pathUnderPrefix: string): Promise<Response>;
  /** SIGTERM and wait. */
  stop(): Promise<void>;
  /** SIGKILL and wait: the receiver dies as a crashed server does. */
  kill(): Promise<void>;
}

export async function startReceiver(options: { dir?: string; db: string; prefix?: string; port?: number; token?: string }): Promise<Receiver> {
  const prefix = options.prefix ?? '/studies/et/';
  const port = options.port ?? (await freePort());
  const token = options.token ?? 'e2e-admin-token';
  const child = spawn(
    process.execPath,
    [path.join(repoRoot, 'web', 'run-ts.mjs'), 'web/server/serve-study-cli.ts', options.dir ?? STUDY_BUILD_DIR, '--port', String(port), '--db', options.db, '--prefix', prefix, '--token', token],
    { cwd: repoRoot, stdio: ['ignore', 'pipe', 'pipe'] },
  );
  const [, url] = await lineFrom(child, /^serving (\S+)$/m, 'serve:study');
  const exited = new Promise<void>((resolve) => child.once('exit', () => resolve()));
  const end = async (signal: NodeJS.Signals) => {
    if (child.exitCode === null && child.signalCode === null) child.kill(signal);
    await exited;
  };
  return {
    url,
    port,
    token,
    db: options.db,
    admin: (p) => fetch(new URL(p, url), { headers: { authorization: `Bearer ${token}` } }),
    stop: () => end('SIGTERM'),
    kill: () => end('SIGKILL'),
  };
}

export interface StaticHost {
  url: string;
  stop(): Promise<void>;
}

/** The folder at `<root>/studies/et/` of a plain static server that knows nothing of the study. */
export async function startStaticHost(dir = STUDY_BUILD_DIR): Promise<StaticHost> {
  const root = mkdtempSync(path.join(tmpdir(), 'static-host-'));
  mkdirSync(path.join(root, 'studies'));
  symlinkSync(dir, path.join(root, 'studies', 'et'));
  const port = await freePort();
  const child = spawn('python3', ['-u', '-m', 'http.server', String(port), '--bind', '127.0.0.1', '--directory', root], { stdio: ['ignore', 'pipe', 'pipe'] });
  await lineFrom(child, /Serving HTTP/, 'python3 -m http.server');
  const exited = new Promise<void>((resolve) => child.once('exit', () => resolve()));
  return {
    url: `http://127.0.0.1:${port}/studies/et/`,
    stop: async () => {
      child.kill('SIGTERM');
      await exited;
    },
  };
}

/** 2AFC: correct, correct, wrong per track, so each staircase reverses quickly and ends by its rule. */
export function twoAfcAnswerer(page: Page) {
  const perTrack = new Map<string, number>();
  return async (trial: AutomationTrial) => {
    const n = perTrack.get(trial.track ?? '') ?? 0;
    perTrack.set(trial.track ?? '', n + 1);
    const correct = trial.block !== 'test' || n % 3 !== 2;
    const side = correct ? trial.referenceSide : trial.referenceSide === 'left' ? 'right' : 'left';
    await page.getByTestId(side === 'left' ? 'choose-left' : 'choose-right').click({ timeout: 10_000 });
  };
}

/** Running the tools the bench drives, with their output kept for the error message. */
import { spawn } from 'node:child_process';
import path from 'node:path';

/** Runs a command; resolves to its stdout, rejects with the tail of stderr on failure. */
export function run(cmd, args, { cwd, env, echo = false } = {}) {
  return new Promise((resolve, reject) => {
    const child = spawn(cmd, args, { cwd, env: { ...process.env, ...env }, stdio: ['ignore', 'pipe', 'pipe'] });
    let stdout = '';
    let stderr = '';
    child.stdout.on('data', (chunk) => {
      stdout += chunk;
      if (echo) process.stdout.write(chunk);
    });
    child.stderr.on('data', (chunk) => {
      stderr += chunk;
      if (echo) process.stderr.write(chunk);
    });
    child.on('error', reject);
    child.on('close', (code) => {
      if (code === 0) resolve(stdout);
      else {
        const shown = args.length > 6 ? `${args.slice(0, 4).join(' ')} … (${args.length} args)` : args.join(' ');
        reject(new Error(`${path.basename(cmd)} ${shown} exited ${code}: ${stderr.trim().split('\n').slice(-5).join('\n')}`));
      }
    });
  });
}

/** Resolves to the result of `work` and its wall time in seconds. */
export async function timed(work) {
  const start = performance.now();
  const result = await work();
  return { result, seconds: (performance.now() - start) / 1000 };
}

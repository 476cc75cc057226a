/**
 * The protocols the app can open: every file in study-protocols/, bundled at build time so a
 * static deployment needs no server. Test variants (study-protocols/test/) exist only in
 * development and test builds.
 */
import { protocolHash, validateProtocol, type Protocol } from './protocol.ts';

const files: Record<string, () => Promise<unknown>> = {
  ...import.meta.glob<unknown>(['../../../study-protocols/*.json', '!**/protocol.schema.json'], { import: 'default' }),
  // A constant condition, so production bundles do not even contain the test variants.
  ...(import.meta.env.DEV || import.meta.env.MODE === 'test'
    ? import.meta.glob<unknown>('../../../study-protocols/test/*.json', { import: 'default' })
    : {}),
};

function idOf(path: string): string {
  return path.replace(/^.*\/study-protocols\//, '').replace(/\.json$/, '').replace(/^test\//, '');
}

export function protocolIds(): string[] {
  return Object.keys(files).map(idOf).sort();
}

export interface LoadedProtocol {
  protocol: Protocol;
  hash: string;
}

export async function loadProtocol(id: string): Promise<LoadedProtocol> {
  const path = Object.keys(files).find((p) => idOf(p) === id);
  if (path === undefined) throw new Error(`study: no protocol "${id}"; available: ${protocolIds().join(', ')}`);
  const raw = await files[path]();
  const result = validateProtocol(raw);
  if (!result.ok) throw new Error(`${id}.json is not a valid protocol:\n${result.errors.join('\n')}`);
  return { protocol: result.protocol, hash: await protocolHash(raw) };
}

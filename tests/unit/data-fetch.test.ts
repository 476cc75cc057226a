/**
 * `npm run data -- fetch` against a local mirror of CMU's layout (tests/mocap-mirror.ts; CMU
 * and GitHub are not reachable here): the whole default set lands in the contract's layout,
 * bad downloads (404, truncated, another clip's bytes, a dropped connection) leave nothing
 * under the real name, a dropped download resumes, and the CLI reads every fetched clip.
 */
import { execFileSync } from 'node:child_process';
import { existsSync, mkdtempSync, readFileSync, readdirSync, rmSync, statSync, writeFileSync } from 'node:fs';
import { tmpdir } from 'node:os';
import path from 'node:path';
import { afterAll, beforeAll, describe, expect, it, vi } from 'vitest';
import type { ClipMetadataFile } from '../../web/src/library/clip-metadata.ts';
import { fetchInto, planFetch } from '../../web/server/cmu-fetch.ts';
import { main } from '../../web/server/data-fetch-cli.ts';
import { resolveDataDir } from '../../web/server/mocap-data-dir.mjs';
import { hasMocapData, mocapDataDir, repoRoot } from '../data-dir.ts';
import { startMirror, type Mirror } from '../mocap-mirror.ts';

const table = JSON.parse(readFileSync(path.join(repoRoot, 'public', 'cmu-clip-metadata.json'), 'utf8')) as ClipMetadataFile;
const cli = path.join(repoRoot, 'wasm', 'target', 'release', 'mocap-codec');
const scratch = mkdtempSync(path.join(tmpdir(), 'mocap-fetch-'));
let mirror: Mirror;

beforeAll(async () => {
  mirror = await startMirror(mocapDataDir, table);
});
afterAll(async () => {
  await mirror?.close();
  rmSync(scratch, { recursive: true, force: true });
});

/** Every file under `dir`, relative, `/`-separated. */
function filesIn(dir: string): string[] {
  return readdirSync(dir, { recursive: true, withFileTypes: true })
    .filter((e) => e.isFile())
    .map((e) => path.relative(dir, path.join(e.parentPath, e.name)).split(path.sep).join('/'))
    .sort();
}

async function fetchOne(dir: string, clip: string) {
  return fetchInto(dir, planFetch(table, [clip], { cmu: mirror.cmu, github: mirror.github }));
}

describe('data folder resolution', () => {
  it('falls to the fetch cache under XDG_CACHE_HOME when MOCAP_DATA_DIR is unset and the sibling is skipped', () => {
    const env = { XDG_CACHE_HOME: path.join(scratch, 'xdg'), MOCAP_SKIP_SHARED: '1' };
    expect(resolveDataDir(repoRoot, env)).toEqual({ dir: path.join(scratch, 'xdg', 'mocap-perception-lab'), source: 'cache', exists: false });
    expect(resolveDataDir(repoRoot, { ...env, MOCAP_DATA_DIR: scratch })).toEqual({ dir: scratch, source: 'MOCAP_DATA_DIR', exists: true });
  });
});

describe.skipIf(!hasMocapData)('npm run data -- fetch from a local mirror', () => {
  it('fetches every clip the project uses into the contract layout, prints the terms once, and the CLI reads each', async () => {
    const out = path.join(scratch, 'all');
    const log = vi.spyOn(console, 'log').mockImplementation(() => {});
    const err = vi.spyOn(process.stderr, 'write').mockImplementation(() => true);
    const started = Date.now();
    let printed: string;
    let progress: string;
    try {
      await main(['fetch', '--out', out, '--mirror', mirror.cmu, '--bvh-mirror', mirror.github], repoRoot);
    } finally {
      printed = log.mock.calls.map((c) => String(c[0])).join('\n');
      progress = err.mock.calls.map((c) => String(c[0])).join('');
      log.mockRestore();
      err.mockRestore();
    }
    expect(printed.match(/NSF EIA-0196217/g)).toHaveLength(1);
    expect(printed).toMatch(/33 fetched, 0 already there; 2\d\.\d MB downloaded/);
    expect(progress).toMatch(/\[4\/33\] asf-amc\/02\/02_01\.amc ok \(0\.26 MB\)/);

    const expected = [...Object.keys(table.clips), ...Object.keys(table.skeletons!), 'MANIFEST.md'].sort();
    expect(filesIn(out)).toEqual(expected);
    for (const file of expected.filter((f) => f !== 'MANIFEST.md')) {
      expect(readFileSync(path.join(out, file)).equals(readFileSync(path.join(mocapDataDir, file))), file).toBe(true);
    }
    // The folder's MANIFEST.md has the shared one's columns, which the Rust tests read.
    const manifest = readFileSync(path.join(out, 'MANIFEST.md'), 'utf8');
    expect(manifest).toMatch(/^\| bvh\/61_04_daz_scaled\.bvh \|.*\| BVH \| 1871 \| - \| 43 \(\+14 end sites\) \| 132 \| 2407082 \| 17f144a803725920bc59697763dc2393 \|$/m);
    expect(manifest).toMatch(/^\| asf-amc\/02\/02_01\.amc \|.*\| AMC motion \| 343 \| - \| 29 animated \(root \+ 28\) \| 62 \| 263151 \|/m);
    console.info(`fetched ${expected.length - 1} files, ${(filesIn(out).reduce((n, f) => n + statSync(path.join(out, f)).size, 0) / 1e6).toFixed(1)} MB, in ${Date.now() - started} ms`);

    // The crate's own reader on every fetched clip: AMC through its SS.asf by CMU naming.
    expect(existsSync(cli), `${cli} (cargo build --release in wasm/)`).toBe(true);
    for (const [file, entry] of Object.entries(table.clips)) {
      const info = JSON.parse(execFileSync(cli, ['info', path.join(out, file), '--json'], { encoding: 'utf8' }));
      expect(info.frames, file).toBe(entry.frames);
    }

    // A second run finds everything in place and downloads nothing.
    const before = mirror.requests.length;
    const again = await fetchInto(out, planFetch(table, [], { cmu: mirror.cmu, github: mirror.github }));
    expect([again.present.length, again.fetched.length, mirror.requests.length - before]).toEqual([33, 0, 0]);
  });

  it.each([
    ['a 404', { kind: 'status', status: 404 }, /asf-amc\/02\/02_01\.amc: HTTP 404 Not Found from http:\/\/127\.0\.0\.1:\d+\/cmu\/subjects\/02\/02_01\.amc; nothing was written/],
    ['a truncated file', { kind: 'truncate', bytes: 150_000 }, /^asf-amc\/02\/02_01\.amc: refused, frame 196: joint lclavicle has 1 values, its skeleton gives it 2 .*truncated or not the file/],
    ["another clip's bytes", { kind: 'substitute', file: 'asf-amc/02/02_02.amc' }, /asf-amc\/02\/02_01\.amc: refused, 298 frames, expected 343/],
  ] as const)('refuses %s, naming the file, and leaves nothing in place', async (_, fault, message) => {
    const dir = path.join(scratch, `bad-${fault.kind}`);
    mirror.faults.set('asf-amc/02/02_01.amc', fault);
    try {
      const summary = await fetchOne(dir, '02_01');
      expect(summary.fetched).toEqual(['asf-amc/02/02.asf']);
      expect(summary.failed).toHaveLength(1);
      expect(summary.failed[0].message).toMatch(message);
      expect(filesIn(dir)).toEqual(['MANIFEST.md', 'asf-amc/02/02.asf']);
    } finally {
      mirror.faults.clear();
    }
  });

  it("refuses another subject's skeleton and a BVH whose bytes differ from the pinned commit", async () => {
    const dir = path.join(scratch, 'bad-skeleton');
    mirror.faults.set('asf-amc/02/02.asf', { kind: 'substitute', file: 'asf-amc/61/61.asf' });
    mirror.faults.set('bvh/131_01.bvh', { kind: 'substitute', file: 'bvh/94_01.bvh' });
    try {
      const asf = await fetchOne(dir, '02_01');
      expect(asf.failed.map((f) => f.message)).toEqual([
        expect.stringMatching(/^asf-amc\/02\/02\.asf: refused, bone lengths sum to 75\.9068, expected 83\.7023 \(another subject's skeleton\?\)/),
        'asf-amc/02/02_01.amc: skipped, its skeleton asf-amc/02/02.asf was not fetched',
      ]);
      const bvh = await fetchOne(dir, 'bvh/131_01.bvh');
      expect(bvh.failed[0].message).toMatch(/^bvh\/131_01\.bvh: refused, MD5 bb2aa8a03eec07048ff2b9fea0856ecb, expected 6b81612274481f134d28a0eebb7d6f27/);
      expect(existsSync(dir) ? filesIn(dir) : []).toEqual([]);
    } finally {
      mirror.faults.clear();
    }
  });

  it('keeps a dropped download as .part, never under its name, and resumes it with a Range request', async () => {
    const dir = path.join(scratch, 'resume');
    const file = 'asf-amc/61/61_06.amc';
    const size = statSync(path.join(mocapDataDir, file)).size;
    mirror.faults.set(file, { kind: 'cut', bytes: 500_000 });
    const first = await fetchOne(dir, file);
    mirror.faults.clear();
    expect(first.failed[0].message).toMatch(new RegExp(`^asf-amc/61/61_06\\.amc: download stopped at 500000 of ${size} bytes .*run the fetch again to resume`));
    expect(filesIn(dir)).toEqual(['MANIFEST.md', 'asf-amc/61/61.asf', `${file}.part`]);
    expect(statSync(path.join(dir, `${file}.part`)).size).toBe(500_000);
    expect(resolveDataDir(repoRoot, { MOCAP_DATA_DIR: dir }).exists).toBe(true);

    const second = await fetchOne(dir, file);
    expect([second.present, second.fetched, second.failed]).toEqual([['asf-amc/61/61.asf'], [file], []]);
    expect(second.bytes).toBe(size - 500_000);
    expect(mirror.requests.at(-1)).toEqual({ file, range: 'bytes=500000-' });
    expect(readFileSync(path.join(dir, file)).equals(readFileSync(path.join(mocapDataDir, file)))).toBe(true);
    expect(filesIn(dir)).toEqual(['MANIFEST.md', 'asf-amc/61/61.asf', file]);
  });

  it('re-fetches a file in place that no longer passes its check', async () => {
    const dir = path.join(scratch, 'stale');
    await fetchOne(dir, '09_06');
    writeFileSync(path.join(dir, 'asf-amc/09/09_06.amc'), readFileSync(path.join(mocapDataDir, 'asf-amc/02/02_01.amc')));
    const again = await fetchOne(dir, '09_06');
    expect([again.present, again.fetched]).toEqual([['asf-amc/09/09.asf'], ['asf-amc/09/09_06.amc']]);
    expect(readFileSync(path.join(dir, 'asf-amc/09/09_06.amc')).equals(readFileSync(path.join(mocapDataDir, 'asf-amc/09/09_06.amc')))).toBe(true);
  });

  it('names what it cannot fetch', () => {
    expect(() => planFetch(table, ['bvh/02_01.bvh'], { cmu: mirror.cmu, github: mirror.github })).toThrow(/bvh\/02_01\.bvh: CMU's site has no BVH files/);
    expect(() => planFetch(table, ['walk'], { cmu: mirror.cmu, github: mirror.github })).toThrow(/walk: not a clip of public\/cmu-clip-metadata\.json nor a CMU trial/);
  });
});

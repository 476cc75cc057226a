/**
 * The study builder (web/deploy/build-site.ts) on the real clips and the real CLI: what the
 * folder holds, that it holds nothing else, that its URLs are relative, and that a failed
 * build leaves nothing behind. The clips it ships are checked to be the clips: a shipped
 * stream decodes to exactly what parsing the original file gives, and encodes to the same stimuli.
 */
import { existsSync, mkdirSync, mkdtempSync, readFileSync, readdirSync, rmSync, writeFileSync } from 'node:fs';
import { tmpdir } from 'node:os';
import path from 'node:path';
import { createHash } from 'node:crypto';
import { afterAll, beforeAll, describe, expect, it } from 'vitest';
import { hasMocapData, mocapDataDir, mocapFile, repoRoot } from '../data-dir.ts';
import { buildSite, type SiteSummary } from '../../web/deploy/build-site.ts';
import type { LibraryIndex } from '../../web/src/library/library-index.ts';
import * as wasm from '../../wasm/pkg/mocap_codec.js';
import { initSync, Clip, decodeStream, encodeClip, evaluateCodec } from '../../wasm/pkg/mocap_codec.js';
import { parseClip } from '../../web/src/codec/worker/clip-conversion.ts';

const work = mkdtempSync(path.join(tmpdir(), 'build-site-'));
const protocol = (name: string) => path.join(repoRoot, 'study-protocols', name);

describe.skipIf(!hasMocapData)('build:study', () => {
  let summary: SiteSummary;
  const out = path.join(work, 'site');
  const file = (relative: string) => path.join(out, relative);

  beforeAll(async () => {
    initSync({ module: readFileSync(path.join(repoRoot, 'wasm', 'pkg', 'mocap_codec_bg.wasm')) });
    summary = await buildSite({ repoRoot, out, mode: 'production', protocolFiles: [protocol('2afc-staircase-et.json')], dataDir: mocapDataDir });
  }, 600_000);
  afterAll(() => rmSync(work, { recursive: true, force: true }));

  it('ships the protocol as written, its clips and nothing else of the data folder', () => {
    const raw = JSON.parse(readFileSync(protocol('2afc-staircase-et.json'), 'utf8')) as { stimuli: { clips: { file: string }[] } };
    expect(readFileSync(file('protocols/2afc-staircase-et.json'), 'utf8')).toBe(readFileSync(protocol('2afc-staircase-et.json'), 'utf8'));
    const index = JSON.parse(readFileSync(file('mocap-data/index.json'), 'utf8')) as LibraryIndex;
    expect(index.folder).toBeNull(); // the builder's own paths stay on the builder's machine
    expect(index.clips.map((c) => c.id).sort()).toEqual(raw.stimuli.clips.map((c) => c.file).sort());
    const shipped = readdirSync(file('mocap-data/clips'), { recursive: true }).filter((n) => String(n).endsWith('.mcs'));
    expect(shipped).toHaveLength(raw.stimuli.clips.length);
    for (const clip of index.clips) expect(readFileSync(file(`mocap-data/${clip.stream!.file}`)).length).toBe(clip.stream!.bytes);
  });

  it('ships the CLI-built primitive database under its SHA-256, and site.json lists it', () => {
    const [entry] = summary.manifest.protocols;
    expect(entry.database?.training).toEqual(['asf-amc/02/02_02.amc', 'asf-amc/61/61_04.amc']);
    const bytes = readFileSync(file(entry.database!.file));
    expect(createHash('sha256').update(bytes).digest('hex')).toBe(entry.database!.sha256);
    expect(bytes.length).toBe(entry.database!.bytes);
    expect(JSON.parse(readFileSync(file('site.json'), 'utf8'))).toEqual(summary.manifest);
  });

  it('a shipped clip decodes to exactly the parsed original and gives the same stimuli', () => {
    const index = JSON.parse(readFileSync(file('mocap-data/index.json'), 'utf8')) as LibraryIndex;
    for (const id of ['asf-amc/61/61_06.amc', 'bvh/94_01.bvh']) {
      const entry = index.clips.find((c) => c.id === id)!;
      const parsed = id.endsWith('.bvh')
        ? Clip.fromBvh(entry.name, readFileSync(mocapFile(id), 'utf8'), entry.unitCm ?? 1, entry.fps ?? undefined)
        : Clip.fromAsfAmc(entry.name, readFileSync(mocapFile(`asf-amc/61/61.asf`), 'utf8'), readFileSync(mocapFile(id), 'utf8'), entry.fps!);
      const bytes = readFileSync(file(`mocap-data/${entry.stream!.file}`));
      const shipped = decodeStream(bytes);
      // Opened as the page opens it, the clip keeps the name the index gives it (the stream has none).
      expect(parseClip(wasm, { format: 'stream', name: entry.name, bytes }).name).toBe(entry.name);
      expect(shipped.frameRate).toBe(parsed.frameRate);
      expect(shipped.jointNames()).toEqual(parsed.jointNames());
      expect(shipped.positionsCm()).toEqual(parsed.positionsCm());
      // The stimulus a trial shows: the same decoded motion and figures (the skeleton block carries the clip's name, which differs).
      const decoded = (clip: typeof parsed) => decodeStream(encodeClip(clip, 'wavelet', '{"alpha":0.2}')).positionsCm();
      expect(decoded(shipped)).toEqual(decoded(parsed));
      const figures = (clip: typeof parsed) => {
        const { cr, pos_err_mean_cm, pos_err_max_cm } = JSON.parse(evaluateCodec(clip, 'wavelet', '{"alpha":0.2}').report()) as Record<string, number>;
        return { cr, pos_err_mean_cm, pos_err_max_cm };
      };
      expect(figures(shipped)).toEqual(figures(parsed));
    }
  });

  it('every URL in the page is relative, and a production build has no automation hook', () => {
    const html = readFileSync(file('index.html'), 'utf8');
    expect(html).not.toMatch(/(src|href)="\//);
    const withHook = readdirSync(file('assets')).filter((n) => n.endsWith('.js') && readFileSync(file(`assets/${n}`), 'utf8').includes('__studyAutomation'));
    expect(withHook).toEqual([]);
    expect(summary.manifest.mode).toBe('production');
  });

  it('refuses a test protocol without --mode test, an invalid protocol, a missing clip and a folder that is not a build, naming each, and leaves nothing behind', async () => {
    const attempt = (name: string, protocolFiles: string[], target = path.join(work, name)) =>
      buildSite({ repoRoot, out: target, mode: 'production', protocolFiles, dataDir: mocapDataDir }).then(
        () => 'built',
        (error: Error) => (expect(existsSync(target)).toBe(false), expect(existsSync(`${target}.building`)).toBe(false), error.message),
      );
    expect(await attempt('test-protocol', [protocol('test/2afc-fast.json')])).toMatch(/is a test protocol; build it with --mode test/);
    const broken = path.join(work, 'broken.json');
    writeFileSync(broken, JSON.stringify({ id: 'broken' }));
    expect(await attempt('invalid', [broken])).toMatch(/broken\.json is not a valid protocol/);
    const missing = path.join(work, 'missing-clip.json');
    const raw = JSON.parse(readFileSync(protocol('test/2afc-fast.json'), 'utf8'));
    raw.stimuli.clips[0].file = 'asf-amc/99/99_99.amc';
    writeFileSync(missing, JSON.stringify(raw));
    const result = await buildSite({ repoRoot, out: path.join(work, 'missing'), mode: 'test', protocolFiles: [missing], dataDir: mocapDataDir }).catch((e: Error) => e.message);
    expect(result).toMatch(/clip asf-amc\/99\/99_99\.amc is not in the data folder/);
    expect(existsSync(path.join(work, 'missing'))).toBe(false);
    const occupied = path.join(work, 'occupied');
    mkdirSync(occupied);
    writeFileSync(path.join(occupied, 'thesis.pdf'), 'not a build');
    await expect(buildSite({ repoRoot, out: occupied, mode: 'production', protocolFiles: [], dataDir: mocapDataDir })).rejects.toThrow(/not empty and holds no earlier build/);
    expect(readdirSync(occupied)).toEqual(['thesis.pdf']);
  }, 600_000);
});

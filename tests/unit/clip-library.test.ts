import { mkdirSync, mkdtempSync, readFileSync, rmSync, symlinkSync, writeFileSync } from 'node:fs';
import { tmpdir } from 'node:os';
import path from 'node:path';
import { afterAll, describe, expect, it } from 'vitest';
import { buildClipIndex } from '../../web/server/clip-index.ts';
import { chooseDataDir, resolveInsideDataDir } from '../../web/server/data-dir.ts';
import { bvhFrameRate, lookUpMetadata, type ClipMetadataFile } from '../../web/src/library/clip-metadata.ts';
import { droppedClips } from '../../web/src/library/clip-library.ts';
import { pairMotionFiles } from '../../web/src/library/clip-pairing.ts';
import { hasMocapData, mocapDataDir, repoRoot } from '../data-dir.ts';

const metadata = JSON.parse(
  readFileSync(path.join(repoRoot, 'public', 'cmu-clip-metadata.json'), 'utf8'),
) as ClipMetadataFile;

const scratch = mkdtempSync(path.join(tmpdir(), 'clip-library-test-'));
afterAll(() => rmSync(scratch, { recursive: true, force: true }));

function writeFixture(relative: string, text: string): void {
  const file = path.join(scratch, relative);
  mkdirSync(path.dirname(file), { recursive: true });
  writeFileSync(file, text);
}

const TINY_BVH = [
  'HIERARCHY',
  'ROOT Hips',
  '{',
  '  OFFSET 0 0 0',
  '  CHANNELS 3 Xposition Yposition Zposition',
  '  End Site',
  '  {',
  '    OFFSET 0 1 0',
  '  }',
  '}',
  'MOTION',
  'Frames: 1',
  'Frame Time: 0.0333333',
  '0 0 0',
].join('\n');

describe('pairMotionFiles', () => {
  it('pairs SS_TT.amc with SS.asf in the same folder and keeps BVH alone', () => {
    const { clips, problems } = pairMotionFiles([
      'a/02/02.asf',
      'a/02/02_01.amc',
      'a/02/02_02.amc',
      'b/x.bvh',
      'a/03/02.asf',
      'a/03/03_01.amc',
      'notes.md',
    ]);
    expect(clips.map((c) => [c.id, c.format, c.files])).toEqual([
      ['a/02/02_01.amc', 'asf-amc', { asf: 'a/02/02.asf', amc: 'a/02/02_01.amc' }],
      ['a/02/02_02.amc', 'asf-amc', { asf: 'a/02/02.asf', amc: 'a/02/02_02.amc' }],
      // The folder's only ASF is taken even though its name does not match the subject.
      ['a/03/03_01.amc', 'asf-amc', { asf: 'a/03/02.asf', amc: 'a/03/03_01.amc' }],
      ['b/x.bvh', 'bvh', { bvh: 'b/x.bvh' }],
    ]);
    expect(problems).toEqual([]);
  });

  it('reports an AMC whose skeleton is missing or ambiguous', () => {
    const { clips, problems } = pairMotionFiles(['m/07_01.amc', 'n/08_01.amc', 'n/01.asf', 'n/02.asf']);
    expect(clips).toEqual([]);
    expect(problems).toEqual(['07_01.amc: no skeleton 07.asf next to it', '08_01.amc: no skeleton 08.asf next to it']);
  });

  it('sorts subjects numerically', () => {
    const { clips } = pairMotionFiles(['asf-amc/131/131.asf', 'asf-amc/131/131_04.amc', 'asf-amc/9/9.asf', 'asf-amc/9/9_06.amc']);
    expect(clips.map((c) => c.name)).toEqual(['9_06', '131_04']);
  });
});

describe('clip metadata', () => {
  it('reads the BVH frame rate from the header', () => {
    expect(bvhFrameRate(TINY_BVH)).toBe(30);
    expect(bvhFrameRate('Frame Time: 0.0083333')).toBe(120);
    expect(bvhFrameRate('MOTION\nFrames: 3\n')).toBeUndefined();
    expect(bvhFrameRate('Frame Time: 0')).toBeUndefined();
  });

  it('finds a dropped file by its bare name only when that name is unique', () => {
    expect(lookUpMetadata(metadata, '131_01.bvh')?.unitCm).toBeCloseTo(2.54 / 0.45, 12);
    expect(lookUpMetadata(metadata, '61_04.amc')?.fps).toBe(60);
    expect(lookUpMetadata(metadata, 'elsewhere/61_04.amc')).toBeUndefined();
    expect(lookUpMetadata(metadata, 'unknown.bvh')).toBeUndefined();
  });
});

describe('buildClipIndex', () => {
  it.skipIf(!hasMocapData)('lists every shared clip with fps and unit', async () => {
    const index = await buildClipIndex(mocapDataDir, metadata);
    expect(index.message).toBeUndefined();
    expect(index.problems).toBeUndefined();
    expect(index.clips.filter((c) => c.format === 'asf-amc')).toHaveLength(15);
    expect(index.clips.filter((c) => c.format === 'bvh')).toHaveLength(6);
    const walk = index.clips.find((c) => c.id === 'asf-amc/02/02_01.amc');
    expect(walk).toEqual({
      id: 'asf-amc/02/02_01.amc',
      name: '02_01',
      format: 'asf-amc',
      files: { asf: 'asf-amc/02/02.asf', amc: 'asf-amc/02/02_01.amc' },
      fps: 120,
      unitCm: null,
    });
    expect(index.clips.find((c) => c.id === 'asf-amc/61/61_04.amc')?.fps).toBe(60);
    const daz = index.clips.find((c) => c.id === 'bvh/61_04_daz_scaled.bvh');
    expect([daz?.fps, daz?.unitCm]).toEqual([60, 128]);
    // The index is served to any page: it names the folder, never the server's path to it.
    expect(index.folder).toBe(path.basename(mocapDataDir));
    expect(JSON.stringify(index)).not.toContain(path.dirname(path.resolve(mocapDataDir)));
  });

  it('falls back to the BVH frame time and the file unit for unlisted clips', async () => {
    writeFixture('lib/own/walk.bvh', TINY_BVH);
    writeFixture('lib/own/05_09.amc', ':FULLY-SPECIFIED\n1\nroot 0 0 0 0 0 0\n');
    writeFixture('lib/.hidden/secret.bvh', TINY_BVH);
    const index = await buildClipIndex(path.join(scratch, 'lib'), metadata);
    expect(index.clips).toEqual([
      { id: 'own/walk.bvh', name: 'walk', format: 'bvh', files: { bvh: 'own/walk.bvh' }, fps: 30, unitCm: null },
    ]);
    expect(index.problems).toEqual(['05_09.amc: no skeleton 05.asf next to it']);
  });

  it('says so when a folder holds no clips', async () => {
    mkdirSync(path.join(scratch, 'empty'));
    const index = await buildClipIndex(path.join(scratch, 'empty'), metadata);
    expect(index.clips).toEqual([]);
    expect(index.message).toMatch(/No \.bvh or \.asf \+ \.amc clips/);
  });
});

describe('data folder', () => {
  it('prefers MOCAP_DATA_DIR and explains a missing folder', () => {
    expect(chooseDataDir(repoRoot, { MOCAP_DATA_DIR: scratch }).dir).toBe(scratch);
    const missing = chooseDataDir(repoRoot, { MOCAP_DATA_DIR: path.join(scratch, 'nope') });
    expect(missing.dir).toBeNull();
    expect(missing.message).toMatch(/MOCAP_DATA_DIR=.*nope is not a folder/);
    // No sibling ../shared/mocap and an empty cache: the page is told to fetch, into the cache.
    const noShared = chooseDataDir(path.join(scratch, 'a', 'repo'), { XDG_CACHE_HOME: path.join(scratch, 'no-cache') });
    expect(noShared.dir).toBeNull();
    expect(noShared.message).toMatch(/npm run data -- fetch.*MOCAP_DATA_DIR/);
    expect(noShared.fetchTarget).toBe(path.join(scratch, 'no-cache', 'mocap-perception-lab'));
    expect(missing.fetchTarget).toBeUndefined();
  });

  it('serves only clip files inside the folder', () => {
    writeFixture('served/s/1.bvh', TINY_BVH);
    writeFixture('served/notes.txt', 'private');
    writeFixture('outside.bvh', TINY_BVH);
    symlinkSync(path.join(scratch, 'outside.bvh'), path.join(scratch, 'served', 'link.bvh'));
    const root = path.join(scratch, 'served');

    expect(resolveInsideDataDir(root, 's/1.bvh')).toBe(path.join(root, 's', '1.bvh'));
    expect(resolveInsideDataDir(root, 's%2F1.bvh')).toBe(path.join(root, 's', '1.bvh'));
    for (const hostile of [
      '../outside.bvh',
      '%2e%2e/outside.bvh',
      's/../../outside.bvh',
      '..%5Coutside.bvh',
      path.join(scratch, 'outside.bvh'),
      'link.bvh',
      'notes.txt',
      's/missing.bvh',
      's/1.bvh%00.txt',
      '%E0%A4%A',
      '',
    ]) {
      expect(resolveInsideDataDir(root, hostile), hostile).toBeNull();
    }
  });
});

describe('droppedClips', () => {
  it('pairs dropped files, applies known CMU facts and reports the rest', async () => {
    const files = [
      new File(['skeleton'], '61.asf'),
      new File(['motion'], '61_04.amc'),
      new File([TINY_BVH], '131_01.bvh'),
      new File(['?'], 'readme.txt'),
    ];
    const { clips, problems } = droppedClips(files, metadata);
    expect(clips.map((c) => [c.label, c.fps])).toEqual([
      ['61_04 (dropped)', 60],
      ['131_01 (dropped)', 120],
    ]);
    expect(problems).toEqual(['readme.txt: not a .bvh, .asf or .amc file']);
    expect(await clips[1].load()).toEqual({ format: 'bvh', name: '131_01', bvhText: TINY_BVH, unitCm: 2.54 / 0.45, fps: 120 });
    expect(await clips[0].load()).toEqual({ format: 'asf-amc', name: '61_04', asfText: 'skeleton', amcText: 'motion', fps: 60 });
  });
});

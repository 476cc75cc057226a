/**
 * package:jatos: the `.jzip` holds what JATOS 3.x's importer reads (one `.jas`, one study
 * assets folder named by dirName, version 3, components whose htmlFilePath exists and whose
 * JSON input names a protocol of the build), and index.html loads jatos.js before the app.
 */
import { existsSync } from 'node:fs';
import { mkdtemp, readFile, readdir, rm, writeFile } from 'node:fs/promises';
import { tmpdir } from 'node:os';
import path from 'node:path';
import { unzipSync, zipSync } from 'fflate';
import { afterAll, beforeAll, describe, expect, it } from 'vitest';
import { JATOS_SCRIPT, packageJatos, withJatosScript, writeJatosArchive, type JatosStudyFile } from '../../web/deploy/jatos-package.ts';
import { repoRoot } from '../data-dir.ts';
import { FAKE_INDEX_HTML, writeFakeSite } from '../jatos-double/fake-site.ts';
import { startJatosDouble } from '../jatos-double/server.ts';

const PROTOCOLS = ['study-protocols/test/2afc-fast.json', 'study-protocols/test/crowd-fast.json'];
const UUID = /^[0-9a-f]{8}-[0-9a-f]{4}-5[0-9a-f]{3}-[89ab][0-9a-f]{3}-[0-9a-f]{12}$/;
const decode = (bytes: Uint8Array) => new TextDecoder().decode(bytes);

let work: string;
beforeAll(async () => {
  work = await mkdtemp(path.join(tmpdir(), 'jatos-package-test-'));
});
afterAll(async () => {
  await rm(work, { recursive: true, force: true });
});

async function packageFake(name: string, protocols = PROTOCOLS) {
  const site = path.join(work, name);
  const manifest = await writeFakeSite(site, repoRoot, protocols);
  const out = path.join(work, `${name}.jzip`);
  const summary = await writeJatosArchive(site, out);
  return { site, manifest, out, summary, entries: unzipSync(new Uint8Array(await readFile(out))) };
}

describe('the JATOS archive', () => {
  it('has one .jas and one study assets folder, named by dirName, holding the whole site', async () => {
    const { site, entries, summary } = await packageFake('layout');
    const names = Object.keys(entries);
    const top = new Set(names.map((n) => n.split('/')[0]));
    const jas = names.filter((n) => n.endsWith('.jas'));
    expect(jas).toEqual([`${summary.study.dirName}.jas`]);
    expect([...top].filter((n) => !n.endsWith('.jas'))).toEqual([summary.study.dirName]);
    for (const file of ['site.json', 'assets/index-Bq1x.js', 'assets/index-Cw2y.css', 'protocols/2afc-fast.json', 'protocols/crowd-fast.json']) {
      expect(decode(entries[`${summary.study.dirName}/${file}`]), file).toBe(await readFile(path.join(site, file), 'utf8'));
    }
  });

  it('writes every .jas field the importer reads', async () => {
    const { entries, manifest, summary } = await packageFake('fields');
    const jas = JSON.parse(decode(entries[`${summary.study.dirName}.jas`])) as JatosStudyFile;
    // StudyUploadUnmarshaller: `version` ≤ Study.SERIAL_VERSION (3), read with asInt(); the study in `data`.
    expect(jas.version).toBe('3');
    const study = jas.data;
    expect(study.uuid).toMatch(UUID);
    expect(study.title).toContain('2afc-fast');
    // JATOS's IOUtils.REGEX_ILLEGAL_IN_FILENAME
    expect(study.dirName).toMatch(/^[^\s*?"\\/,`<>|:~!§$%&]{1,100}$/);
    expect(study.groupStudy).toBe(false);
    expect(study.linearStudy).toBe(true);
    expect(study.endRedirectUrl).toBeNull();
    expect(study.componentList.map((c) => JSON.parse(c.jsonData))).toEqual(manifest.protocols.map((p) => ({ protocol: p.id })));
    expect(new Set(study.componentList.map((c) => c.uuid)).size).toBe(PROTOCOLS.length);
    for (const c of study.componentList) {
      expect(c.uuid).toMatch(UUID);
      expect(entries[`${study.dirName}/${c.htmlFilePath}`], c.htmlFilePath).toBeDefined();
      const id = (JSON.parse(c.jsonData) as { protocol: string }).protocol;
      const protocol = JSON.parse(decode(entries[`${study.dirName}/protocols/${id}.json`])) as { id: string; title: string };
      expect(protocol.id).toBe(id);
      expect(c.title).toBe(protocol.title);
      expect(c.active).toBe(true);
      // A non-reloadable component fails the study run when the participant reloads; the page resumes instead.
      expect(c.reloadable).toBe(true);
    }
    expect(study.batchList).toHaveLength(1);
    expect(study.batchList[0].uuid).toMatch(UUID);
    expect(study.batchList[0].active).toBe(true);
  });

  it('loads jatos.js in index.html before the app module, and changes nothing else there', async () => {
    const { entries, summary } = await packageFake('html');
    const html = decode(entries[`${summary.study.dirName}/index.html`]);
    const jatos = html.indexOf(JATOS_SCRIPT);
    const app = html.indexOf('<script type="module"');
    expect(jatos).toBeGreaterThan(-1);
    expect(jatos).toBeLessThan(app);
    expect(html.replace(`${JATOS_SCRIPT}\n    `, '')).toBe(FAKE_INDEX_HTML);
    expect(withJatosScript(html)).toBe(html);
    expect(() => withJatosScript('<html><script src="x.js"></script></html>')).toThrow(/no module script/);
  });

  it('keeps UUIDs across rebuilds of the same protocols, so a re-import updates the study', async () => {
    const a = await packageFake('again-1');
    const b = await packageFake('again-2');
    const other = await packageFake('other', PROTOCOLS.slice(0, 1));
    expect(b.summary.study.uuid).toBe(a.summary.study.uuid);
    expect(b.summary.study.componentList.map((c) => c.uuid)).toEqual(a.summary.study.componentList.map((c) => c.uuid));
    expect(other.summary.study.uuid).not.toBe(a.summary.study.uuid);
    expect(other.summary.study.dirName).not.toBe(a.summary.study.dirName);
  });

  it('imports into the JATOS double (its importer checks what JATOS checks)', async () => {
    const { out, summary } = await packageFake('import');
    const jatos = await startJatosDouble(out);
    try {
      expect(jatos.study.uuid).toBe(summary.study.uuid);
      expect(jatos.study.componentList.map((c) => c.title)).toEqual(summary.study.componentList.map((c) => c.title));
    } finally {
      await jatos.close();
    }
    const broken = path.join(work, 'broken.jzip');
    await writeFile(broken, zipSync({ 'a.jas': new TextEncoder().encode('{"version":"4","data":{}}'), 'a/index.html': new Uint8Array(1) }));
    await expect(startJatosDouble(broken)).rejects.toThrow(/too new/);
  });

  it('refuses a folder that is no JATOS build, naming why', async () => {
    const protocolSite = path.join(work, 'protocol-receiver');
    await writeFakeSite(protocolSite, repoRoot, PROTOCOLS.slice(0, 1), 'protocol');
    await expect(writeJatosArchive(protocolSite, path.join(work, 'x.jzip'))).rejects.toThrow(/receiver "protocol"/);
    await expect(writeJatosArchive(path.join(work, 'nothing-here'), path.join(work, 'y.jzip'))).rejects.toThrow(/no site\.json/);
  });

  it('packageJatos reports a missing protocol file or a wrong file name, and leaves no temporary folder', async () => {
    const out = path.join(work, 'missing.jzip');
    const options = { repoRoot, out, mode: 'test' as const, protocolFiles: [path.join(work, 'no-such-protocol.json')], dataDir: null };
    const temporary = async () => (await readdir(tmpdir())).filter((n) => n.startsWith('mocap-lab-jatos-')).sort();
    const before = await temporary();
    await expect(packageJatos(options)).rejects.toThrow(/no-such-protocol\.json does not exist/);
    expect(existsSync(out)).toBe(false);
    expect(await temporary()).toEqual(before);
    await expect(packageJatos({ ...options, out: path.join(work, 'study.zip') })).rejects.toThrow(/should end in \.jzip/);
  });
});

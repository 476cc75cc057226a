/**
 * Files in and out of the playground: drag-and-drop of real BVH and ASF + AMC files (several
 * at once), a bad file that must not break the page, BVH export re-imported, the bitstream
 * download, a shared link restoring clip/codec/knob, the R–D sweep, and the no-data page.
 */
import { readFileSync } from 'node:fs';
import { expect, test } from '@playwright/test';
import { hasMocapData } from '../data-dir.ts';
import { PORTS } from '../playwright.config.ts';
import { dropFiles, figures, openLibraryClip, sharedFile, watchForErrors } from './playground-helpers.ts';

test.describe('with the shared clips', () => {
  test.skip(!hasMocapData, 'needs MOCAP_DATA_DIR');

  test('drops a BVH, then an ASF with two AMCs; exports BVH and re-imports it', async ({ page }) => {
    const errors = watchForErrors(page);
    await page.goto('/');
    await expect(page.getByTestId('clip-select')).toBeEnabled();
    await dropFiles(page, [sharedFile('bvh/131_01.bvh')]);
    await expect(page.getByTestId('clip-select').locator('option:checked')).toHaveText('131_01 (dropped)');
    await expect(page.getByTestId('status')).toContainText('131_01: 994 frames');
    await expect(page.getByTestId('figure-cr')).toHaveText(/^\d+(\.\d+)?:1$/);

    await dropFiles(page, ['asf-amc/02/02.asf', 'asf-amc/02/02_01.amc', 'asf-amc/02/02_02.amc'].map(sharedFile));
    await expect(page.getByTestId('clip-select').locator('option:checked')).toHaveText('02_01 (dropped)');
    await expect(page.getByTestId('clip-select').locator('option', { hasText: '02_02 (dropped)' })).toHaveCount(1);
    await expect(page.getByTestId('status')).toContainText('02_01: 343 frames');
    await expect(page.getByTestId('status')).toContainText('wavelet alpha=');

    const [bvhDownload] = await Promise.all([page.waitForEvent('download'), page.getByTestId('export-bvh').click()]);
    expect(bvhDownload.suggestedFilename()).toMatch(/^02_01\.wavelet-alpha[0-9.]+\.bvh$/);
    const exported = readFileSync(await bvhDownload.path(), 'utf8');
    expect(exported).toMatch(/^HIERARCHY/);
    await dropFiles(page, [{ name: 'decoded-02_01.bvh', text: exported }]);
    await expect(page.getByTestId('clip-select').locator('option:checked')).toHaveText('decoded-02_01 (dropped)');
    await expect(page.getByTestId('status')).toContainText('decoded-02_01: 343 frames');
    await expect(page.getByTestId('figure-cr')).toHaveText(/^\d+(\.\d+)?:1$/);
    // The export keeps the ASF's length unit (bit-exact lengths); dropped back without a unit it
    // reads as centimetres, and the page says so instead of showing errors 5.6× too small.
    await expect(page.getByTestId('error-message')).toHaveText(/^Units: rest height 27\.\d+ cm is implausible/);

    const [glb] = await Promise.all([page.waitForEvent('download'), page.getByTestId('export-gltf').click()]);
    const glbBytes = readFileSync(await glb.path());
    expect(glbBytes.subarray(0, 4).toString('latin1')).toBe('glTF');
    // GLB: 12-byte header, then the JSON chunk (length, type, text). One node per bone, one
    // rotation channel per bone plus the root's translation.
    const gltf = JSON.parse(glbBytes.subarray(20, 20 + glbBytes.readUInt32LE(12)).toString('utf8'));
    const boneNodes = gltf.nodes.filter((n: { name?: string }) => n.name && !n.name.startsWith('decoded-02_01'));
    expect(gltf.nodes.map((n: { name?: string }) => n.name)).toContain('root');
    expect(gltf.animations).toHaveLength(1);
    const paths = gltf.animations[0].channels.map((c: { target: { path: string } }) => c.target.path);
    expect(paths.filter((p: string) => p === 'rotation').length).toBeGreaterThanOrEqual(30);
    expect(paths).toContain('translation');
    expect(boneNodes.length).toBeGreaterThanOrEqual(30);
    const [stream] = await Promise.all([page.waitForEvent('download'), page.getByTestId('download-stream').click()]);
    expect(readFileSync(await stream.path()).length).toBeGreaterThan(100);
    await expect(page.getByTestId('error-message')).toHaveText(/^Units: [^\n]*$/);
    expect(errors).toEqual([]);
  });

  test('a bad file shows an error and the page keeps working', async ({ page }) => {
    const errors = watchForErrors(page);
    await page.goto('/');
    // The page opens the library's first clip by itself; wait for it, so that the bad file
    // always lands on a clip on screen (dropped earlier, it would race that first open).
    const status = page.getByTestId('status');
    const clipSelect = page.getByTestId('clip-select');
    await expect(status).toContainText(/: \d+ frames/);
    const firstClip = await clipSelect.inputValue();
    expect(firstClip).toMatch(/^data:/);
    await dropFiles(page, [
      { name: 'broken.bvh', text: 'HIERARCHY\nROOT Hips\n{\n  OFFSET 0 0\n' },
      { name: 'lonely_01.amc', text: '1\nroot 0 0 0 0 0 0\n' },
      { name: 'notes.txt', text: 'hello' },
    ]);
    const message = page.getByTestId('error-message');
    await expect(message).toBeVisible();
    await expect(message).toContainText('lonely_01.amc: no skeleton lonely.asf');
    await expect(message).toContainText('notes.txt: not a .bvh, .asf or .amc file');
    await expect(message).toContainText('Could not open broken (dropped): broken:4:');
    await expect(status).toContainText(/Could not open broken \(dropped\); still showing \S+\./);
    await expect(clipSelect).toHaveValue(firstClip);

    await openLibraryClip(page, 'asf-amc/02/02_01.amc', 343);
    await expect(message).toBeHidden();
    // Bad input is reported on the page, never as an uncaught error.
    expect(errors).toEqual([]);
  });

  test('a BVH in metres is flagged: rest height and the unit to set', async ({ page }) => {
    const errors = watchForErrors(page);
    await page.goto('/');
    await openLibraryClip(page, 'asf-amc/02/02_01.amc', 343);
    await expect(page.getByTestId('status')).toContainText(/fps, rest height 1[2-6]\d cm/);
    const metres = readFileSync(new URL('../../wasm/tests/fixtures/units/standing-1.7m-in-metres.bvh', import.meta.url), 'utf8');
    await dropFiles(page, [{ name: 'standing-metres.bvh', text: metres }]);
    await expect(page.getByTestId('status')).toContainText('rest height 2 cm');
    const message = page.getByTestId('error-message');
    await expect(message).toContainText('implausible for a human');
    await expect(message).toContainText('--unit-cm');
    await openLibraryClip(page, 'asf-amc/02/02_01.amc', 343);
    await expect(message).toBeHidden();
    expect(errors).toEqual([]);
  });

  test('a shared link restores clip, codec and knob; the R–D sweep fills the plots', async ({ page }) => {
    const errors = watchForErrors(page);
    await page.goto('/?clip=data:asf-amc/02/02_01.amc&codec=wavelet&knob=0.05');
    await expect(page.getByTestId('status')).toContainText('02_01: 343 frames');
    await expect(page.getByTestId('knob-value')).toHaveText('0.05');
    await expect(page.getByTestId('status')).toContainText('wavelet alpha=0.05');
    await expect(page.getByTestId('share-link')).toHaveAttribute('href', /clip=data%3Aasf-amc%2F02%2F02_01\.amc&codec=wavelet&knob=0\.05/);

    await page.getByTestId('sweep-start').click();
    await expect(page.getByTestId('sweep-status')).toContainText('Done:', { timeout: 60_000 });
    await expect(page.getByTestId('sweep-progress')).toHaveJSProperty('value', 1);
    await expect(page.getByTestId('plot-err-cr').locator('canvas')).toHaveCount(1);
    await expect(page.getByTestId('plot-cr-knob').locator('canvas')).toHaveCount(1);
    await expect(page.getByTestId('plot-joint-error').locator('canvas')).toHaveCount(1);
    const legend = await page.getByTestId('plot-err-cr').locator('.u-legend .u-label').allTextContents();
    expect(legend).toEqual(expect.arrayContaining(['wavelet', 'lossless']));
    expect((await figures(page)).cr).toMatch(/:1$/);
    expect(errors).toEqual([]);
  });
});

test('without data the page explains how to add clips and offers the drop zone', async ({ page }) => {
  const errors = watchForErrors(page);
  await page.goto(`http://127.0.0.1:${PORTS.withoutData}/`);
  await expect(page.getByTestId('status')).toContainText('No .bvh or .asf + .amc clips');
  await expect(page.getByTestId('status')).toContainText('MOCAP_DATA_DIR');
  await expect(page.getByTestId('drop-zone')).toBeVisible();
  await expect(page.getByTestId('clip-select')).toBeDisabled();
  const listing = await page.request.get(`http://127.0.0.1:${PORTS.withoutData}/mocap-data/index.json`);
  expect(await listing.json()).toMatchObject({ clips: [], message: expect.stringContaining('No .bvh') });
  const outside = await page.request.get(`http://127.0.0.1:${PORTS.withoutData}/mocap-data/..%2f..%2fpackage.json`);
  expect(outside.status()).toBe(404);
  expect(errors).toEqual([]);
});

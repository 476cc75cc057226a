#!/usr/bin/env node
/**
 * Playground benchmark (not a test): slider-to-picture latency on a 5 000-frame clip, per
 * codec, in headless Debian Chromium against a Vite dev server this script starts and stops.
 * The clip is CMU 01_04 (4 298 frames) with its first 702 frames appended, dropped onto the
 * page as ASF + AMC. Baseline in the same run: the same codec's encodeClip + decodeStream in
 * Node on the same clip and knob values (the codec work behind one picture), so
 * `latency / baseline` is what the page adds (bone data, transfer, clip build, render wait).
 * While the knob moves the page shows approximations, then the direct encode 200 ms after the
 * knob rests (`dragEndToDirectEncodePictureMs`: the drag's last input to that picture): a codec
 * whose whole-clip picture is too slow (on this clip all of them) shows a window of frames at the
 * playhead spliced into its previous whole-clip picture (window-preview.ts), `spiht` as a cut of
 * one encode (embedded-cuts.ts) decoded in that window only: `picturesAreWindowPreviews` with
 * the last window's length, `picturesAreCutsOfOneEncode`. Their latency is below the baseline.
 * The browser's frame interval (`renderFrameIntervalMs`, SwiftShader on the CPU here) bounds
 * every latency from below: a picture waits for the next frame and then renders in it.
 * `pictureFloorMedianMs` measures that floor: the viewer handed the motion it already shows
 * (no codec work, no worker) until the render showing it ends. Per codec,
 * `pageAfterAnswerMs` is the slider-to-picture median less the worker round trip's: the
 * page's share (bone data into tracks, the wait for the frame, the render).
 * `primitives` gets the thesis database (02_02 + 61_04) built by the release CLI and loaded
 * through the page's database file input.
 *
 *   npm run bench:playground            # prints one JSON object
 *   MOVES=20 npm run bench:playground   # more knob moves per codec
 */
import { execFileSync } from 'node:child_process';
import { existsSync, mkdtempSync, readFileSync } from 'node:fs';
import { tmpdir } from 'node:os';
import path from 'node:path';
import { fileURLToPath } from 'node:url';
import { chromium } from '@playwright/test';
import { createServer } from 'vite';
import { resolveDataDir } from '../../web/server/mocap-data-dir.mjs';

const repoRoot = path.resolve(path.dirname(fileURLToPath(import.meta.url)), '..', '..');
const dataDir = resolveDataDir(repoRoot).dir;
const PORT = Number(process.env.BENCH_PORT || 5191);
const TARGET_FRAMES = 5000;
const MOVES = Number(process.env.MOVES || 12);
const FPS = 120;

/** AMC text with frames appended from the start until it has `frames` frames, renumbered. */
export function lengthenAmc(text, frames) {
  const lines = text.split(/\r?\n/);
  const firstFrame = lines.findIndex((line) => /^\d+\s*$/.test(line));
  const header = lines.slice(0, firstFrame);
  const blocks = [];
  for (const line of lines.slice(firstFrame)) {
    if (/^\d+\s*$/.test(line)) blocks.push([]);
    else if (line.trim() !== '') blocks[blocks.length - 1].push(line);
  }
  const out = [...header];
  for (let f = 0; f < frames; f++) out.push(String(f + 1), ...blocks[f % blocks.length]);
  return { text: `${out.join('\n')}\n`, sourceFrames: blocks.length };
}

/**
 * The dev server (the test hook needs a dev build), in this process and without a file
 * watcher: other people's edits during a run must not reload the page mid-measurement.
 */
async function startServer() {
  process.env.MOCAP_DATA_DIR = dataDir;
  const server = await createServer({
    configFile: path.join(repoRoot, 'web', 'vite.config.ts'),
    logLevel: 'info',
    server: { host: '127.0.0.1', port: PORT, strictPort: true, watch: null, hmr: false },
  });
  await server.listen();
  return { server: { kill: () => void server.close() }, url: `http://127.0.0.1:${PORT}/` };
}

/** The page's crowd view on the loaded clip: 8 characters sharing 40 kbit/s. */
async function crowdRealTime(page) {
  const available = await page.getByTestId('crowd-start').isEnabled();
  if (!available) return { skipped: await page.getByTestId('streaming-availability').textContent() };
  await page.getByTestId('crowd-section').locator('summary').click();
  await page.getByTestId('crowd-count').fill('8');
  await page.getByTestId('crowd-kbps').fill('40');
  const started = Date.now();
  await page.getByTestId('crowd-start').click();
  await page.getByTestId('crowd-realtime').filter({ hasText: 'real time' }).waitFor({ timeout: 120_000 });
  const text = await page.getByTestId('crowd-realtime').textContent();
  const rows = await page.getByTestId('crowd-table').locator('tbody tr').evaluateAll((trs) => trs.map((tr) => [...tr.cells].map((td) => Number(td.textContent))));
  return {
    characters: rows.length,
    totalKbps: 40,
    perCharacter: rows.map(([k, distanceM, kbps, errMeanCm, decodeMs]) => ({ k, distanceM, kbps, errMeanCm, decodeMs })),
    realTimeCharactersPerCore: Number(/decodes (\d+) such/.exec(text)?.[1]),
    firstAnswerMs: Date.now() - started,
  };
}

/**
 * The thesis's primitive database (trained on 02_02 + 61_04) built by the CLI into a
 * temporary file, for the `primitives` codec; undefined when the CLI is not built.
 */
function primitiveDatabaseFile() {
  const cli = path.join(repoRoot, 'wasm', 'target', 'release', 'mocap-codec');
  if (!existsSync(cli)) return undefined;
  const file = path.join(mkdtempSync(path.join(tmpdir(), 'playground-bench-')), 'thesis.mpdb');
  const train = ['asf-amc/02/02_02.amc', 'asf-amc/61/61_04.amc'].map((c) => path.join(dataDir, c));
  const metadata = path.join(repoRoot, 'public', 'cmu-clip-metadata.json');
  execFileSync(cli, ['db', 'build', '--train', ...train, '--clip-metadata', metadata, '-o', file]);
  return file;
}

/** Codec-only time in Node for the same clip and knob values: encode + decode (the baseline). */
async function nodeBaseline(asf, amc, codec, params, databaseFile) {
  const wasm = await import(path.join(repoRoot, 'wasm', 'pkg', 'mocap_codec.js'));
  wasm.initSync({ module: readFileSync(path.join(repoRoot, 'wasm', 'pkg', 'mocap_codec_bg.wasm')) });
  if (codec === 'primitives') wasm.loadPrimitiveDatabase(readFileSync(databaseFile));
  const clip = wasm.Clip.fromAsfAmc('long', asf, amc, FPS);
  const times = [];
  for (const p of params) {
    const started = performance.now();
    const decoded = wasm.decodeStream(wasm.encodeClip(clip, codec, JSON.stringify(p)));
    times.push(performance.now() - started);
    decoded.free();
  }
  clip.free();
  return median(times);
}

/**
 * Decode throughput of `codec` streams at several rates on the long clip, in Node (the same
 * WASM the page's worker runs): how many characters' streams one core decodes, with the bone
 * data the viewer needs, in real time, i.e. clip duration / that time. This is the decode
 * budget a crowd view has per core (rendering not included).
 */
async function realTimeDecodes(asf, amc, codec, paramsList) {
  const wasm = await import(path.join(repoRoot, 'wasm', 'pkg', 'mocap_codec.js'));
  wasm.initSync({ module: readFileSync(path.join(repoRoot, 'wasm', 'pkg', 'mocap_codec_bg.wasm')) });
  const clip = wasm.Clip.fromAsfAmc('long', asf, amc, FPS);
  const seconds = clip.frameCount / FPS;
  const rows = [];
  for (const params of paramsList) {
    const stream = wasm.encodeClip(clip, codec, JSON.stringify(params));
    const times = [];
    for (let i = 0; i < 5; i++) {
      // Decode plus the bone data a character on screen needs (what the worker sends the viewer).
      const started = performance.now();
      const decoded = wasm.decodeStream(stream);
      decoded.localRotations();
      decoded.localPositionsCm();
      times.push(performance.now() - started);
      decoded.free();
    }
    const decodeMs = median(times);
    rows.push({ params, streamBytes: stream.length, decodeWithBonesMs: round(decodeMs), realTimeCharactersPerCore: Math.floor((seconds * 1000) / decodeMs) });
  }
  clip.free();
  return { codec, clipSeconds: round(seconds), rows };
}

function median(values) {
  const sorted = [...values].sort((a, b) => a - b);
  return sorted[Math.floor(sorted.length / 2)];
}

async function main() {
  const asf = readFileSync(path.join(dataDir, 'asf-amc/01/01.asf'), 'utf8');
  const { text: amc, sourceFrames } = lengthenAmc(readFileSync(path.join(dataDir, 'asf-amc/01/01_04.amc'), 'utf8'), TARGET_FRAMES);
  const databaseFile = primitiveDatabaseFile();
  const { server, url } = await startServer();
  const browser = await chromium.launch({
    executablePath: '/usr/bin/chromium',
    args: ['--no-sandbox', '--use-angle=swiftshader', '--enable-unsafe-swiftshader', '--disable-background-networking'],
  });
  try {
    const page = await browser.newPage({ viewport: { width: 1280, height: 720 } });
    await page.goto(url);
    await page.getByTestId('codec-select').waitFor();
    await page.waitForFunction(() => !document.querySelector('[data-testid=codec-select]').disabled);
    const transfer = await page.evaluateHandle(
      ([asfText, amcText]) => {
        const data = new DataTransfer();
        data.items.add(new File([asfText], '01.asf'));
        data.items.add(new File([amcText], '01_99.amc'));
        return data;
      },
      [asf, amc],
    );
    await page.getByTestId('drop-zone').dispatchEvent('drop', { dataTransfer: transfer });
    await page.getByTestId('status').filter({ hasText: `${TARGET_FRAMES} frames` }).waitFor({ timeout: 60_000 });
    await page.getByTestId('figure-cr').filter({ hasText: ':1' }).waitFor({ timeout: 60_000 });

    // How long one displayed frame takes on this machine (SwiftShader renders on the CPU).
    const frameIntervalMs = await page.evaluate(
      () =>
        new Promise((resolve) => {
          const stamps = [];
          const tick = (t) => {
            stamps.push(t);
            if (stamps.length < 31) requestAnimationFrame(tick);
            else resolve((stamps[30] - stamps[0]) / 30);
          };
          requestAnimationFrame(tick);
        }),
    );
    const pictureFloorMs = await page.evaluate(async () => {
      const samples = [];
      for (let i = 0; i < 15; i++) samples.push(await window.__playground.pictureFloorMs());
      return samples.sort((a, b) => a - b)[7];
    });
    const codecs = await page.getByTestId('codec-select').locator('option').allTextContents();
    const results = {};
    for (const codec of codecs) {
      await page.getByTestId('codec-select').selectOption(codec);
      if (await page.getByTestId('primitive-db-build').isVisible()) {
        // The primitives codec waits for a database: load the one the CLI built, as a user would.
        if (databaseFile === undefined) {
          results[codec] = { skipped: 'no primitive database: build the CLI (npm test or cargo build --release) first' };
          continue;
        }
        await page.getByTestId('primitive-db-file').setInputFiles(databaseFile);
      }
      const usable = await page
        .getByTestId('status')
        .filter({ hasText: ` ${codec} ` })
        .waitFor({ timeout: 30_000 })
        .then(() => true, () => false);
      if (!usable) {
        results[codec] = { skipped: (await page.getByTestId('error-message').textContent()) || 'no result' };
        continue;
      }
      const run = await page.evaluate(async (moves) => {
        const slider = document.querySelector('[data-testid=alpha-slider]');
        const hook = window.__playground;
        const waitForSample = async (count) => {
          const given = performance.now() + 120_000;
          while ((hook.latency()?.count ?? 0) < count) {
            if (performance.now() > given) throw new Error(`no picture for knob ${document.querySelector('[data-testid=knob-value]').textContent}`);
            await new Promise((r) => setTimeout(r, 5));
          }
        };
        const knobs = [];
        const start = hook.latency()?.count ?? 0;
        // Discrete moves: one input, wait for its picture.
        for (let i = 0; i < moves; i++) {
          slider.value = String(Math.round(150 + (700 * i) / Math.max(moves - 1, 1)));
          slider.dispatchEvent(new Event('input', { bubbles: true }));
          knobs.push(Number(document.querySelector('[data-testid=knob-value]').textContent));
          await waitForSample(start + i + 1);
        }
        const single = hook.latency();
        const workerRoundTrip = hook.roundTrip();
        // A drag: 20 inputs 16 ms apart (one per display frame); stale requests are dropped,
        // the sample is the latency of the last position's picture.
        for (let i = 0; i < 20; i++) {
          slider.value = String(300 + i * 10);
          slider.dispatchEvent(new Event('input', { bubbles: true }));
          await new Promise((r) => setTimeout(r, 16));
        }
        await waitForSample(start + moves + 1);
        const after = hook.latency();
        // spiht: a moving knob shows cuts of one encode, primitives windows of frames; the direct
        // encode follows once it rests.
        const shownAs = document.querySelector('[data-testid=status]').textContent;
        const windowFrames = /preview of frames (\d+)–(\d+)/.exec(shownAs);
        const cut = shownAs.includes('cut of one encode');
        let exact;
        if (hook.exactLatency !== undefined && (cut || windowFrames !== null)) {
          const given = performance.now() + 120_000;
          while ((hook.exactLatency()?.count ?? 0) < 1 && performance.now() < given) await new Promise((r) => setTimeout(r, 5));
          exact = hook.exactLatency();
        }
        const windowLength = windowFrames ? Number(windowFrames[2]) - Number(windowFrames[1]) + 1 : undefined;
        return { single, workerRoundTrip, dragLastMs: after.lastMs, knobs, cut, exact, windowLength };
      }, MOVES);
      const knobName = await page.locator('#knob-label').textContent();
      const baselineMs = await nodeBaseline(asf, amc, codec, run.knobs.map((k) => ({ [knobName]: k })), databaseFile);
      results[codec] = {
        knob: knobName,
        moves: run.single.count,
        sliderToPictureMedianMs: round(run.single.medianMs),
        sliderToPictureMaxMs: round(run.single.maxMs),
        workerRoundTripMedianMs: round(run.workerRoundTrip.medianMs),
        pageAfterAnswerMs: round(run.single.medianMs - run.workerRoundTrip.medianMs),
        dragLastPictureMs: round(run.dragLastMs),
        nodeEncodeDecodeMedianMs: round(baselineMs),
        ratioToNodeEncodeDecode: round(run.single.medianMs / baselineMs),
        under100ms: run.single.medianMs < 100,
        ...(run.cut ? { picturesAreCutsOfOneEncode: true } : {}),
        ...(run.windowLength !== undefined ? { picturesAreWindowPreviews: true, lastWindowFrames: run.windowLength } : {}),
        ...(run.exact ? { dragEndToDirectEncodePictureMs: round(run.exact.lastMs) } : {}),
      };
      console.error(`${codec}: ${JSON.stringify(results[codec])}`);
    }
    const crowdView = await crowdRealTime(page);
    const throughput = await realTimeDecodes(asf, amc, 'spiht', [{ kbps: 2 }, { kbps: 8 }, { kbps: 32 }]);
    console.log(
      JSON.stringify(
        {
          clip: { frames: TARGET_FRAMES, builtFrom: `asf-amc/01/01_04.amc (${sourceFrames} frames, repeated from the start)`, fps: FPS },
          browser: `Debian chromium ${browser.version()} headless, SwiftShader WebGL`,
          renderFrameIntervalMs: round(frameIntervalMs),
          pictureFloorMedianMs: round(pictureFloorMs),
          latency: results,
          decodeThroughput: throughput,
          crowdView,
        },
        null,
        2,
      ),
    );
  } finally {
    await browser.close();
    server.kill();
  }
}

const round = (v) => Math.round(v * 10) / 10;

// Run only as a script: importing lengthenAmc must not start a bench.
if (process.argv[1] !== undefined && path.resolve(process.argv[1]) === fileURLToPath(import.meta.url)) {
  main().catch((error) => {
    console.error(error);
    process.exit(1);
  });
}

/**
 * The in-browser speed page: loads a wasm-bindgen build of the codec (the default one, or the
 * SIMD flavour given by `?pkg=`), fetches the benchmark clips from the dev server's
 * `/mocap-data/` (and the primitive database given by `?db=`, if any) and prints the
 * measurements as JSON for the bench driver to read.
 */
import { SPEED_CLIPS, measureWasmSpeed } from './wasm-speed.js';

type WasmModule = typeof import('../../../wasm/pkg/mocap_codec.js');

async function fetchText(relative: string): Promise<string> {
  const response = await fetch(`/mocap-data/${relative}`);
  if (!response.ok) throw new Error(`${relative}: HTTP ${response.status}`);
  return response.text();
}

async function fetchDatabase(url: string | null): Promise<Uint8Array | undefined> {
  if (url === null) return undefined;
  const response = await fetch(url);
  if (!response.ok) throw new Error(`primitive database ${url}: HTTP ${response.status}`);
  return new Uint8Array(await response.arrayBuffer());
}

async function loadWasm(pkgUrl: string | null): Promise<WasmModule> {
  const wasm: WasmModule = pkgUrl
    ? await import(/* @vite-ignore */ pkgUrl)
    : await import('../../../wasm/pkg/mocap_codec.js');
  await wasm.default();
  return wasm;
}

async function run(): Promise<void> {
  const query = new URLSearchParams(location.search);
  const wasm = await loadWasm(query.get('pkg'));
  const clips = await Promise.all(
    SPEED_CLIPS.map(async (c) => ({ name: c.name, fps: c.fps, asf: await fetchText(c.asf), amc: await fetchText(c.amc) })),
  );
  const database = await fetchDatabase(query.get('db'));
  const result = measureWasmSpeed(wasm, clips, () => performance.now(), Number(query.get('ms') ?? 300), database);
  const output = { userAgent: navigator.userAgent, simd: WebAssembly.validate(SIMD_PROBE), ...result };
  document.querySelector('[data-testid="bench-result"]')!.textContent = JSON.stringify(output);
  document.querySelector('[data-testid="bench-status"]')!.textContent = 'Done';
}

/** A module using one v128 instruction: whether this engine runs SIMD at all. */
const SIMD_PROBE = new Uint8Array([
  0, 97, 115, 109, 1, 0, 0, 0, 1, 5, 1, 96, 0, 1, 123, 3, 2, 1, 0, 10, 10, 1, 8, 0, 65, 0, 253, 15, 253, 98, 11,
]);

run().catch((error: unknown) => {
  document.querySelector('[data-testid="bench-status"]')!.textContent = `Failed: ${String(error)}`;
});

/**
 * WASM codec speed, one implementation for both places it runs: Node (tests/bench/wasm-node.mjs)
 * and headless Chromium (web/bench.html, driven by tests/bench/chromium/). Plain JavaScript so
 * Node 20 can import it without a TypeScript step.
 *
 * Every codec in `codecList()` encodes and decodes each clip with its default parameters
 * (`primitives` only when a primitive database is given; otherwise it is listed as skipped). The
 * reference, measured in the same run, is copying the clip's raw f32 samples (the native
 * criterion bench clones them), so `decode ÷ copy` survives a noisy machine.
 */

/**
 * @typedef {{ name: string, asf: string, amc: string, fps: number }} BenchClip ASF + AMC text.
 * @typedef {{ codec: string, clip: string, frames: number, encode_us: number, decode_us: number,
 *   copy_us: number }} ClipTiming Median wall time of one whole-clip call, µs.
 * @typedef {{ timings: ClipTiming[], skipped: { codec: string, reason: string }[] }} WasmSpeed
 */

/** The clips of the native criterion bench (wasm/benches/codecs.rs), so runtimes compare. */
export const SPEED_CLIPS = [
  { name: '02_01', asf: 'asf-amc/02/02.asf', amc: 'asf-amc/02/02_01.amc', fps: 120 },
  { name: '61_06', asf: 'asf-amc/61/61.asf', amc: 'asf-amc/61/61_06.amc', fps: 60 },
];

/**
 * Median time of one call of `work` in µs. Calls are timed in batches of at least `BATCH_MS`
 * (browsers coarsen `performance.now()` to 0.1 ms, longer than copying a short clip), after
 * one warm-up call, until `minMs` is spent and at least 3 batches ran.
 */
export function medianTimeUs(work, now, minMs) {
  const BATCH_MS = 5;
  const t0 = now();
  work();
  const first = Math.max(now() - t0, 1e-3);
  const perBatch = Math.max(1, Math.ceil(BATCH_MS / first));
  const perCall = [];
  const start = now();
  while (perCall.length < 3 || now() - start < minMs) {
    const b0 = now();
    for (let i = 0; i < perBatch; i++) work();
    perCall.push(((now() - b0) * 1000) / perBatch);
    if (perCall.length >= 1000) break;
  }
  perCall.sort((a, b) => a - b);
  return perCall[Math.floor(perCall.length / 2)];
}

/**
 * @param {any} wasm an initialised wasm-bindgen module (wasm/pkg or the SIMD flavour)
 * @param {BenchClip[]} clips
 * @param {() => number} now milliseconds (performance.now)
 * @param {number} minMs time spent per measurement
 * @param {Uint8Array} [database] a primitive database file (`mocap-codec db build`) to load first
 * @returns {WasmSpeed}
 */
export function measureWasmSpeed(wasm, clips, now, minMs = 300, database = undefined) {
  if (database !== undefined) wasm.loadPrimitiveDatabase(database);
  /** @type {{ name: string }[]} */
  const codecs = JSON.parse(wasm.codecList());
  /** @type {ClipTiming[]} */
  const timings = [];
  const skipped = [];
  for (const source of clips) {
    const clip = wasm.Clip.fromAsfAmc(source.name, source.asf, source.amc, source.fps);
    try {
      const frames = clip.frameCount;
      // Into a preallocated array: a fresh one per call would time the allocator and GC.
      const raw = new Float32Array(frames * clip.channelCount).map((_, i) => i % 97);
      const copy = new Float32Array(raw.length);
      const copy_us = medianTimeUs(() => copy.set(raw), now, minMs);
      for (const { name } of codecs) {
        let bytes;
        try {
          bytes = wasm.encodeClip(clip, name, '{}');
        } catch (error) {
          if (!skipped.some((s) => s.codec === name)) skipped.push({ codec: name, reason: String(error) });
          continue;
        }
        const encode_us = medianTimeUs(() => wasm.encodeClip(clip, name, '{}'), now, minMs);
        const decode_us = medianTimeUs(() => wasm.decodeStream(bytes).free(), now, minMs);
        timings.push({ codec: name, clip: source.name, frames, encode_us, decode_us, copy_us });
      }
    } finally {
      clip.free();
    }
  }
  return { timings, skipped };
}

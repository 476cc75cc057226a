/**
 * Web Worker that owns the WASM codec: parses clips, encodes, decodes and evaluates, so the
 * page stays responsive on long clips. Loaded clips live here, keyed by the page's clip key.
 */
import {
  clipInfo,
  listCodecs,
  loadCodecModule,
  type CodecModule,
  type EvaluationReport,
  type WasmClip,
} from './wasm-codec.ts';
import type { ClipSource, CodecRequest, CodecResponse, SkeletonMotion } from './codec-protocol.ts';

const clips = new Map<string, WasmClip>();
const queue: CodecRequest[] = [];
/** Newest request id seen per lane; queued requests older than it are stale. */
const newestInLane = new Map<string, number>();
let draining = false;

self.onmessage = (event: MessageEvent<CodecRequest>) => {
  const request = event.data;
  if (request.lane !== undefined) newestInLane.set(request.lane, request.id);
  queue.push(request);
  scheduleDrain();
};

/** One request per task, so messages that arrive meanwhile can mark queued ones stale. */
function scheduleDrain(): void {
  if (draining) return;
  draining = true;
  setTimeout(drainOne, 0);
}

async function drainOne(): Promise<void> {
  const request = queue.shift();
  if (request !== undefined) {
    if (request.lane !== undefined && newestInLane.get(request.lane) !== request.id) {
      reply({ id: request.id, stale: true });
    } else {
      try {
        const { value, transfer } = handle(await loadCodecModule(), request);
        reply({ id: request.id, ok: true, value }, transfer);
      } catch (error) {
        reply({ id: request.id, ok: false, error: error instanceof Error ? error.message : String(error) });
      }
    }
  }
  draining = false;
  if (queue.length > 0) scheduleDrain();
}

function reply(response: CodecResponse, transfer: Transferable[] = []): void {
  postMessage(response, { transfer });
}

function handle(codec: CodecModule, request: CodecRequest): { value: unknown; transfer?: Transferable[] } {
  switch (request.kind) {
    case 'listCodecs':
      return { value: listCodecs(codec) };
    case 'loadClip': {
      const clip = parseClip(codec, request.source);
      clips.get(request.clipKey)?.free();
      clips.set(request.clipKey, clip);
      const motion = toMotion(clip);
      return { value: motion, transfer: [motion.positionsCm.buffer] };
    }
    case 'releaseClip':
      clips.get(request.clipKey)?.free();
      clips.delete(request.clipKey);
      return { value: null };
    case 'evaluate': {
      const clip = clips.get(request.clipKey);
      if (clip === undefined) throw new Error(`clip ${request.clipKey} is not loaded`);
      const evaluation = codec.evaluateCodec(clip, request.codec, JSON.stringify(request.params));
      try {
        const report = JSON.parse(evaluation.report()) as EvaluationReport;
        const decodedClip = evaluation.decoded();
        const decoded = toMotion(decodedClip);
        decodedClip.free();
        const stream = evaluation.stream();
        return {
          value: { report, decoded, stream },
          transfer: [decoded.positionsCm.buffer, stream.buffer],
        };
      } finally {
        evaluation.free();
      }
    }
  }
}

function parseClip(codec: CodecModule, source: ClipSource): WasmClip {
  return source.format === 'bvh'
    ? codec.Clip.fromBvh(source.name, source.bvhText, source.unitCm)
    : codec.Clip.fromAsfAmc(source.name, source.asfText, source.amcText, source.fps);
}

function toMotion(clip: WasmClip): SkeletonMotion {
  return {
    info: clipInfo(clip),
    jointNames: clip.jointNames(),
    jointParents: clip.jointParents(),
    frameCount: clip.frameCount,
    jointCount: clip.jointCount,
    frameRate: clip.frameRate,
    positionsCm: clip.positionsCm(),
  };
}

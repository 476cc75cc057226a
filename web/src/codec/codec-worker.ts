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
import type {
  ClipSource,
  CodecRequest,
  CodecResponse,
  CrowdAnswer,
  CrowdCharacter,
  PrimitiveDatabaseInfo,
  SkeletonMotion,
} from './codec-protocol.ts';

const clips = new Map<string, WasmClip>();
/** The crowd's full-rate `spiht` stream per clip key and total rate; characters truncate it. */
const crowdStreams = new Map<string, { totalKbps: number; stream: Uint8Array }>();
/** The newest decoded clip per clip key, kept for export. */
const decodedClips = new Map<string, WasmClip>();
/** Bindings the page may use when present (added by other codec work). */
const OPTIONAL_EXPORTS = ['truncateStream', 'crowdBudgets', 'StreamDecoder', 'loadPrimitiveDatabase', 'blendClips', 'PrimitiveDatabaseBuilder'];
const queue: CodecRequest[] = [];
/** Newest request id seen per lane; queued requests older than it are stale. */
const newestInLane = new Map<string, number>();
let draining = false;
/** The primitive database the module holds (it keeps one for the worker's lifetime). */
let primitiveDatabase: { info: PrimitiveDatabaseInfo; bytes: Uint8Array } | undefined;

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
      decodedClips.get(request.clipKey)?.free();
      decodedClips.delete(request.clipKey);
      const motion = toMotion(clip, request.rig === true);
      return { value: motion, transfer: motionBuffers(motion) };
    }
    case 'releaseClip':
      for (const map of [clips, decodedClips]) {
        map.get(request.clipKey)?.free();
        map.delete(request.clipKey);
      }
      crowdStreams.delete(request.clipKey);
      return { value: null };
    case 'crowd':
      return crowd(codec, request.clipKey, request.distances, request.totalKbps);
    case 'loadPrimitiveDatabase':
      return { value: loadDatabase(codec, request.bytes).info };
    case 'buildPrimitiveDatabase':
      return { value: buildDatabase(codec, request.training) };
    case 'primitiveDatabase':
      return { value: primitiveDatabase?.info ?? null };
    case 'measure': {
      const evaluation = codec.evaluateCodec(loadedClip(request.clipKey), request.codec, JSON.stringify(request.params));
      try {
        return { value: JSON.parse(evaluation.report()) as EvaluationReport };
      } finally {
        evaluation.free();
      }
    }
    case 'decode': {
      const stream = codec.encodeClip(loadedClip(request.clipKey), request.codec, JSON.stringify(request.params));
      const decodedClip = codec.decodeStream(stream);
      keepDecoded(request.clipKey, decodedClip);
      const decoded = toMotion(decodedClip, request.rig === true);
      return { value: { decoded, stream }, transfer: [...motionBuffers(decoded), stream.buffer] };
    }
    case 'exportDecodedBvh': {
      const decoded = decodedClips.get(request.clipKey);
      if (decoded === undefined) throw new Error('nothing decoded yet for this clip: move the knob first');
      return { value: decoded.toBvh() };
    }
    case 'capabilities':
      return { value: { exports: OPTIONAL_EXPORTS.filter((name) => name in codec) } };
    case 'evaluate': {
      const clip = loadedClip(request.clipKey);
      const evaluation = codec.evaluateCodec(clip, request.codec, JSON.stringify(request.params));
      try {
        const report = JSON.parse(evaluation.report()) as EvaluationReport;
        const decodedClip = evaluation.decoded();
        keepDecoded(request.clipKey, decodedClip);
        const decoded = toMotion(decodedClip, request.rig === true);
        const stream = evaluation.stream();
        return {
          value: { report, decoded, stream },
          transfer: [...motionBuffers(decoded), stream.buffer],
        };
      } finally {
        evaluation.free();
      }
    }
  }
}

function crowd(codec: CodecModule, clipKey: string, distances: number[], totalKbps: number): { value: CrowdAnswer; transfer: Transferable[] } {
  const clip = loadedClip(clipKey);
  let master = crowdStreams.get(clipKey);
  if (master === undefined || master.totalKbps !== totalKbps) {
    // Every share is at most the total, so one encode at the total serves every character.
    master = { totalKbps, stream: codec.encodeClip(clip, 'spiht', JSON.stringify({ kbps: totalKbps })) };
    crowdStreams.set(clipKey, master);
  }
  const budgets = JSON.parse(codec.crowdBudgets(JSON.stringify(distances), totalKbps)) as number[];
  const characters: CrowdCharacter[] = budgets.map((kbps) => {
    const started = performance.now();
    const stream = codec.truncateStream(master.stream, kbps);
    const decodedClip = codec.decodeStream(stream);
    try {
      const decoded = toMotion(decodedClip, true);
      const decodeMs = performance.now() - started;
      const errors = JSON.parse(clip.errorAgainst(decodedClip)) as { pos_err_mean_cm: number };
      return { kbps, streamBytes: stream.length, errMeanCm: errors.pos_err_mean_cm, decodeMs, decoded };
    } finally {
      decodedClip.free();
    }
  });
  const meanDecodeMs = characters.reduce((sum, c) => sum + c.decodeMs, 0) / Math.max(characters.length, 1);
  const durationMs = (clip.frameCount / clip.frameRate) * 1000;
  return {
    value: { characters, realTimeCharacters: Math.floor(durationMs / meanDecodeMs) },
    transfer: characters.flatMap((c) => motionBuffers(c.decoded)),
  };
}

function loadDatabase(codec: CodecModule, bytes: Uint8Array): { info: PrimitiveDatabaseInfo; bytes: Uint8Array } {
  const info = JSON.parse(codec.loadPrimitiveDatabase(bytes)) as PrimitiveDatabaseInfo;
  primitiveDatabase = { info, bytes: bytes.slice() };
  return primitiveDatabase;
}

function buildDatabase(codec: CodecModule, training: ClipSource[]): { info: PrimitiveDatabaseInfo; bytes: Uint8Array } {
  const names = training.map((source) => source.name);
  if (primitiveDatabase !== undefined && JSON.stringify(primitiveDatabase.info.training) === JSON.stringify(names)) {
    return { info: primitiveDatabase.info, bytes: primitiveDatabase.bytes.slice() };
  }
  const builder = new codec.PrimitiveDatabaseBuilder();
  try {
    for (const source of training) {
      const clip = parseClip(codec, source);
      try {
        builder.addTrainingClip(clip);
      } finally {
        clip.free();
      }
    }
    const built = loadDatabase(codec, builder.build());
    return { info: built.info, bytes: built.bytes.slice() };
  } finally {
    builder.free();
  }
}

function keepDecoded(clipKey: string, decoded: WasmClip): void {
  decodedClips.get(clipKey)?.free();
  decodedClips.set(clipKey, decoded);
}

function loadedClip(clipKey: string): WasmClip {
  const clip = clips.get(clipKey);
  if (clip === undefined) throw new Error(`clip ${clipKey} is not loaded`);
  return clip;
}

function parseClip(codec: CodecModule, source: ClipSource): WasmClip {
  return source.format === 'bvh'
    ? codec.Clip.fromBvh(source.name, source.bvhText, source.unitCm)
    : codec.Clip.fromAsfAmc(source.name, source.asfText, source.amcText, source.fps);
}

function toMotion(clip: WasmClip, withRig: boolean): SkeletonMotion {
  const rig = withRig
    ? {
        restOffsetsCm: clip.restOffsetsCm(),
        localPositionsCm: clip.localPositionsCm(),
        localRotations: clip.localRotations(),
        translatingJoints: clip.translatingJoints(),
      }
    : undefined;
  return {
    rig,
    info: clipInfo(clip),
    jointNames: clip.jointNames(),
    jointParents: clip.jointParents(),
    frameCount: clip.frameCount,
    jointCount: clip.jointCount,
    frameRate: clip.frameRate,
    positionsCm: clip.positionsCm(),
  };
}

function motionBuffers(motion: SkeletonMotion): Transferable[] {
  const { rig } = motion;
  const rigBuffers = rig
    ? [rig.restOffsetsCm.buffer, rig.localPositionsCm.buffer, rig.localRotations.buffer, rig.translatingJoints.buffer]
    : [];
  return [motion.positionsCm.buffer, ...rigBuffers];
}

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
import type { ErrorReport } from './boundary-types.ts';
import type {
  BitAllocation,
  BlendAnswer,
  BlendTransition,
  ClipSource,
  CodecRequest,
  CodecResponse,
  CrowdAnswer,
  CrowdCharacter,
  PrimitiveDatabaseInfo,
  SkeletonMotion,
  StreamAnswer,
} from './codec-protocol.ts';
import type { LinkSettings } from '../playground/link-simulation.ts';
import { receiveOverLink } from './stream-over-link.ts';
import { EmbeddedCuts } from './embedded-cuts.ts';
import { DecodedFigures } from './decoded-figures.ts';
import { decodeWindow, WindowPreviews } from './window-preview.ts';

const clips = new Map<string, WasmClip>();
/** The crowd's full-rate `spiht` stream per clip key and total rate; characters truncate it. */
const crowdStreams = new Map<string, { totalKbps: number; stream: Uint8Array }>();
/** The streaming view's source `spiht` stream per clip key, with the rate and window it has. */
const streamingSources = new Map<string, { sourceKbps: number; window: number; stream: Uint8Array }>();
/**
 * The newest whole-clip decode per clip key and the codec behind it, kept for export; a window
 * preview (not one itself) splices into its own codec's.
 */
const decodedClips = new Map<string, { clip: WasmClip; codec: string }>();
/** Encode speed per clip and codec, and the window previews it calls for (window-preview.ts). */
const windowPreviews = new WindowPreviews();
/** `spiht` knob values served as cuts of one encode per clip (see embedded-cuts.ts). */
const embeddedCuts = new EmbeddedCuts();
/** The stream behind each clip's newest `decode`, so its `measure` need not encode again. */
const decodedFigures = new DecodedFigures();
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
  // A new picture goes before the figures of an older one (those are superseded anyway).
  const picture = queue[0]?.lane === 'report' ? queue.findIndex((r) => r.lane === 'preview') : -1;
  const request = picture > 0 ? queue.splice(picture, 1)[0] : queue.shift();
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
      const clip = keepClip(request.clipKey, parseClip(codec, request.source));
      const motion = toMotion(clip, request.rig === true);
      return { value: motion, transfer: motionBuffers(motion) };
    }
    case 'blend': {
      const started = performance.now();
      const blended = codec.blendClips(loadedClip(request.clipKey), loadedClip(request.thenKey), request.frames, request.boneWeighted);
      try {
        const clip = keepClip(request.resultKey, blended.clip());
        const answer: BlendAnswer = {
          transition: JSON.parse(blended.transition()) as BlendTransition,
          blendMs: performance.now() - started,
          motion: toMotion(clip, request.rig === true),
        };
        return { value: answer, transfer: motionBuffers(answer.motion) };
      } finally {
        blended.free();
      }
    }
    case 'releaseClip':
      clips.get(request.clipKey)?.free();
      clips.delete(request.clipKey);
      forgetDerived(request.clipKey);
      return { value: null };
    case 'crowd':
      return crowd(codec, request.clipKey, request.distances, request.totalKbps);
    case 'stream':
      return streamOverLink(codec, request.clipKey, request.sourceKbps, request.window, request.link);
    case 'loadPrimitiveDatabase':
      return { value: loadDatabase(codec, request.bytes).info };
    case 'buildPrimitiveDatabase':
      return { value: buildDatabase(codec, request.training) };
    case 'primitiveDatabase':
      return { value: primitiveDatabase?.info ?? null };
    case 'measure': {
      const clip = loadedClip(request.clipKey);
      const figures = request.ofPicture
        ? decodedFigures.report(codec, request.clipKey, clip, decodedClips.get(request.clipKey)?.clip, request.codec, request.params)
        : undefined;
      if (figures !== undefined) return { value: figures };
      const evaluation = codec.evaluateCodec(clip, request.codec, JSON.stringify(request.params));
      try {
        return { value: JSON.parse(evaluation.report()) as EvaluationReport };
      } finally {
        evaluation.free();
      }
    }
    case 'decode': {
      const clip = loadedClip(request.clipKey);
      const cutStream = request.embeddedCut ? embeddedCuts.cut(codec, request.clipKey, clip, request.codec, request.params) : undefined;
      const window =
        cutStream === undefined && request.previewFrame !== undefined
          ? windowPreviews.window(request.clipKey, request.codec, clip.frameCount, clip.frameRate, request.previewFrame)
          : undefined;
      if (window !== undefined) {
        const previous = decodedClips.get(request.clipKey);
        const base = previous?.codec === request.codec ? previous.clip : clip;
        const preview = decodeWindow(codec, clip, base, request.codec, request.params, window);
        windowPreviews.noteEncode(request.clipKey, request.codec, window.frameCount, preview.figures.encodeMs);
        try {
          const decoded = toMotion(preview.spliced, request.rig === true);
          const { stream, figures } = preview;
          return { value: { decoded, stream, window: figures }, transfer: [...motionBuffers(decoded), stream.buffer] };
        } finally {
          preview.spliced.free();
        }
      }
      const started = performance.now();
      const stream = cutStream ?? codec.encodeClip(clip, request.codec, JSON.stringify(request.params));
      const encoded = performance.now();
      if (cutStream === undefined) windowPreviews.noteEncode(request.clipKey, request.codec, clip.frameCount, encoded - started);
      const decodedClip = codec.decodeStream(stream);
      keepDecoded(request.clipKey, request.codec, decodedClip);
      decodedFigures.keep(request.clipKey, request.codec, request.params, stream, encoded - started, performance.now() - encoded);
      const decoded = toMotion(decodedClip, request.rig === true);
      return { value: { decoded, stream, cut: cutStream !== undefined }, transfer: [...motionBuffers(decoded), stream.buffer] };
    }
    case 'bitAllocation':
      return { value: JSON.parse(codec.spihtBitAllocation(request.stream)) as BitAllocation };
    case 'exportDecodedBvh': {
      const decoded = decodedClips.get(request.clipKey);
      if (decoded === undefined) throw new Error('nothing decoded yet for this clip: move the knob first');
      return { value: decoded.clip.toBvh() };
    }
    case 'evaluate': {
      const clip = loadedClip(request.clipKey);
      decodedFigures.release(request.clipKey); // the decoded clip kept for export changes
      const evaluation = codec.evaluateCodec(clip, request.codec, JSON.stringify(request.params));
      try {
        const report = JSON.parse(evaluation.report()) as EvaluationReport;
        windowPreviews.noteEncode(request.clipKey, request.codec, report.frames, (report.encode_us_per_frame * report.frames) / 1000);
        const decodedClip = evaluation.decoded();
        keepDecoded(request.clipKey, request.codec, decodedClip);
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
      const errors = JSON.parse(clip.errorAgainst(decodedClip)) as ErrorReport;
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

/** Streaming view: the clip's `spiht` stream (encoded once per rate and window) over the link. */
function streamOverLink(
  codec: CodecModule,
  clipKey: string,
  sourceKbps: number,
  window: number,
  link: LinkSettings,
): { value: StreamAnswer; transfer: Transferable[] } {
  const clip = loadedClip(clipKey);
  let source = streamingSources.get(clipKey);
  if (source === undefined || source.sourceKbps !== sourceKbps || source.window !== window) {
    const stream = codec.encodeClip(clip, 'spiht', JSON.stringify({ kbps: sourceKbps, window }));
    source = { sourceKbps, window, stream };
    streamingSources.set(clipKey, source);
  }
  const started = performance.now();
  const { played: playedClip, ...reception } = receiveOverLink(codec, clip, source.stream, link);
  try {
    const played = toMotion(playedClip, true);
    const value: StreamAnswer = { ...reception, decodeMs: performance.now() - started, played };
    return { value, transfer: motionBuffers(played) };
  } finally {
    playedClip.free();
  }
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

function keepDecoded(clipKey: string, codecName: string, decoded: WasmClip): void {
  decodedClips.get(clipKey)?.clip.free();
  decodedClips.set(clipKey, { clip: decoded, codec: codecName });
}

/** Makes `clip` the loaded clip `clipKey`, replacing (and freeing) any clip loaded there before. */
function keepClip(clipKey: string, clip: WasmClip): WasmClip {
  clips.get(clipKey)?.free();
  clips.set(clipKey, clip);
  forgetDerived(clipKey);
  return clip;
}

/** Drops everything derived from a clip (decodes, cached streams, measured speeds). */
function forgetDerived(clipKey: string): void {
  decodedClips.get(clipKey)?.clip.free();
  decodedClips.delete(clipKey);
  crowdStreams.delete(clipKey);
  streamingSources.delete(clipKey);
  embeddedCuts.release(clipKey);
  decodedFigures.release(clipKey);
  windowPreviews.release(clipKey);
}

function loadedClip(clipKey: string): WasmClip {
  const clip = clips.get(clipKey);
  if (clip === undefined) throw new Error(`clip ${clipKey} is not loaded`);
  return clip;
}

function parseClip(codec: CodecModule, source: ClipSource): WasmClip {
  switch (source.format) {
    case 'bvh':
      return codec.Clip.fromBvh(source.name, source.bvhText, source.unitCm, source.fps);
    case 'asf-amc':
      return codec.Clip.fromAsfAmc(source.name, source.asfText, source.amcText, source.fps);
    case 'stream':
      return codec.decodeStream(source.bytes);
  }
}

function toMotion(clip: WasmClip, withRig: boolean): SkeletonMotion {
  // One forward-kinematics pass gives both the world positions and the bones' rotations.
  const bones = withRig ? clip.boneData() : undefined;
  const rig = bones
    ? {
        restOffsetsCm: clip.restOffsetsCm(),
        localPositionsCm: clip.localPositionsCm(),
        localRotations: bones.takeLocalRotations(),
        translatingJoints: clip.translatingJoints(),
      }
    : undefined;
  const positionsCm = bones?.takePositionsCm() ?? clip.positionsCm();
  bones?.free();
  return {
    rig,
    info: clipInfo(clip),
    jointNames: clip.jointNames(),
    jointParents: clip.jointParents(),
    frameCount: clip.frameCount,
    jointCount: clip.jointCount,
    frameRate: clip.frameRate,
    positionsCm,
  };
}

function motionBuffers(motion: SkeletonMotion): Transferable[] {
  const { rig } = motion;
  const rigBuffers = rig
    ? [rig.restOffsetsCm.buffer, rig.localPositionsCm.buffer, rig.localRotations.buffer, rig.translatingJoints.buffer]
    : [];
  return [motion.positionsCm.buffer, ...rigBuffers];
}

/**
 * The worker's answer to each request kind. The table is typed by the protocol's answer map,
 * so the compiler checks every answer here, not only where the page reads it.
 */
import { freeAfter, listCodecs, type CodecModule, type EvaluationReport } from '../wasm-codec.ts';
import type { BitAllocation, BlendTransition, CodecAnswers, CodecRequestKind, CodecRequestOf } from '../codec-protocol.ts';
import { receiveOverLink, streamSource } from '../stream-over-link.ts';
import { crowdScene } from './crowd-scene.ts';
import { decodeStreamWindow, decodeWindow } from '../window-preview.ts';
import { parseClip, skeletonMotion } from './clip-conversion.ts';
import type { ClipSessions } from './clip-session.ts';
import type { LoadedDatabase } from './loaded-database.ts';

/** What the handlers work on: the codec module, the loaded clips and the database the module holds. */
export interface WorkerState {
  module: CodecModule;
  clips: ClipSessions;
  database: LoadedDatabase;
}

type Handler<K extends CodecRequestKind> = (request: CodecRequestOf<K>, worker: WorkerState) => CodecAnswers[K];

const handlers: { [K in CodecRequestKind]: Handler<K> } = {
  listCodecs: (_request, { module }) => listCodecs(module),
  loadClip: ({ clipKey, source, rig }, { module, clips }) => skeletonMotion(clips.open(clipKey, parseClip(module, source)).clip, rig === true),
  releaseClip: ({ clipKey }, { clips }) => {
    clips.release(clipKey);
    return null;
  },
  blend: ({ clipKey, thenKey, resultKey, frames, boneWeighted, rig }, { module, clips }) => {
    const started = performance.now();
    const blended = module.blendClips(clips.get(clipKey).clip, clips.get(thenKey).clip, frames, boneWeighted);
    try {
      const { clip } = clips.open(resultKey, blended.clip());
      return {
        transition: JSON.parse(blended.transition()) as BlendTransition,
        blendMs: performance.now() - started,
        motion: skeletonMotion(clip, rig === true),
      };
    } finally {
      blended.free();
    }
  },
  evaluate: ({ clipKey, codec, params, rig }, { module, clips }) => {
    const session = clips.get(clipKey);
    const evaluation = module.evaluateCodec(session.clip, codec, JSON.stringify(params));
    try {
      const report = JSON.parse(evaluation.report()) as EvaluationReport;
      const decodedClip = evaluation.decoded();
      session.keepDecoded(codec, decodedClip);
      return { report, decoded: skeletonMotion(decodedClip, rig === true), stream: evaluation.stream() };
    } finally {
      evaluation.free();
    }
  },
  decode: ({ clipKey, codec, params, rig, embeddedCut, previewFrame }, { module, clips }) => {
    const session = clips.get(clipKey);
    const window = previewFrame !== undefined ? session.previewWindow(codec, previewFrame) : undefined;
    const cut = embeddedCut ? session.cut(module, codec, params) : undefined;
    // A cut's time leaves out the one encode it is cut from: later cuts do not repeat it.
    const started = performance.now();
    if (window !== undefined) {
      // A cut is decoded where the window is; other codecs encode the window alone.
      const preview = cut ? decodeStreamWindow(module, session.clip, cut, window) : decodeWindow(module, session.clip, codec, params, window);
      session.keepWindow(preview);
      const decoded = skeletonMotion(preview.decoded, rig === true);
      session.notePicture(codec, preview.window.frameCount, performance.now() - started);
      return { decoded, stream: preview.stream, cut: cut !== undefined, window: preview.window };
    }
    const stream = cut ?? module.encodeClip(session.clip, codec, JSON.stringify(params));
    const encodeMs = performance.now() - started;
    const decodedClip = module.decodeStream(stream);
    session.keepDecoded(codec, decodedClip, { params, stream, encodeMs, decodeMs: performance.now() - started - encodeMs });
    const decoded = skeletonMotion(decodedClip, rig === true);
    session.notePicture(codec, session.clip.frameCount, performance.now() - started);
    return { decoded, stream, cut: cut !== undefined };
  },
  windowFigures: ({ clipKey }, { clips }) => clips.get(clipKey).windowFigures(),
  bitAllocation: ({ stream }, { module }) => JSON.parse(module.spihtBitAllocation(stream)) as BitAllocation,
  measure: ({ clipKey, codec, params, ofPicture }, { module, clips }) => {
    const session = clips.get(clipKey);
    const ofDecoded = ofPicture ? session.pictureReport(module, codec, params) : undefined;
    if (ofDecoded !== undefined) return ofDecoded;
    const evaluation = module.evaluateCodec(session.clip, codec, JSON.stringify(params));
    try {
      return JSON.parse(evaluation.report()) as EvaluationReport;
    } finally {
      evaluation.free();
    }
  },
  exportDecodedBvh: ({ clipKey }, { clips }) => clips.get(clipKey).decodedBvh(),
  crowd: ({ clipKey, distances, share }, { module, clips }) => crowdScene(module, clips.get(clipKey), distances, share),
  stream: ({ clipKey, source, window, link }, { module, clips }) => {
    const session = clips.get(clipKey);
    const { codec, params } = streamSource(module, source, window, session.clip.frameRate);
    const stream = session.sourceStream('streaming', module, codec.name, params);
    const started = performance.now();
    const { played, ...reception } = receiveOverLink(module, session.clip, stream, link, codec.capabilities.embedded);
    return freeAfter(played, (playedClip) => {
      const motion = skeletonMotion(playedClip, true);
      return { codec: codec.name, ...reception, decodeMs: performance.now() - started, played: motion };
    });
  },
  loadPrimitiveDatabase: ({ bytes }, { module, database }) => database.load(module, bytes),
  buildPrimitiveDatabase: ({ training }, { module, database }) => database.build(module, training),
  primitiveDatabase: (_request, { database }) => database.info,
};

export function handle<K extends CodecRequestKind>(request: CodecRequestOf<K>, worker: WorkerState): CodecAnswers[K] {
  return handlers[request.kind](request, worker);
}

/**
 * Every typed array's buffer in an answer, for the reply to move rather than copy. Safe because
 * answers hold only arrays made for them: wasm-bindgen returns copies, and what a session keeps
 * of an answer (a decode's stream, a database's bytes) it keeps as a copy.
 */
export function answerBuffers(answer: unknown): ArrayBuffer[] {
  const found = new Set<ArrayBuffer>();
  const visit = (value: unknown): void => {
    if (ArrayBuffer.isView(value)) {
      if (value.buffer instanceof ArrayBuffer) found.add(value.buffer);
    } else if (typeof value === 'object' && value !== null) {
      for (const item of Object.values(value)) visit(item);
    }
  };
  visit(answer);
  return [...found];
}

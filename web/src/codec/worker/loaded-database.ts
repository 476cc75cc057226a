/**
 * The primitive database the codec module holds. The module keeps one for the worker's
 * lifetime and every codec call uses it, whichever clip, so it lives beside the clip
 * sessions rather than in one.
 */
import type { CodecModule } from '../wasm-codec.ts';
import type { ClipSource, PrimitiveDatabaseInfo } from '../codec-protocol.ts';
import { parseClip } from './clip-conversion.ts';

export interface DatabaseFile {
  info: PrimitiveDatabaseInfo;
  bytes: Uint8Array;
}

export class LoadedDatabase {
  /** What was loaded last, with a copy of its bytes (answers get copies of their own). */
  private current: DatabaseFile | undefined;

  get info(): PrimitiveDatabaseInfo | null {
    return this.current?.info ?? null;
  }

  /** Makes the database file `bytes` the one every later codec call uses. */
  load(module: CodecModule, bytes: Uint8Array): PrimitiveDatabaseInfo {
    return this.loadFile(module, bytes).info;
  }

  /** Trains a database on `training` and loads it; the same training names again reuse the loaded one. */
  build(module: CodecModule, training: ClipSource[]): DatabaseFile {
    const names = JSON.stringify(training.map((source) => source.name));
    const file =
      this.current !== undefined && JSON.stringify(this.current.info.training) === names
        ? this.current
        : this.loadFile(module, train(module, training));
    return { info: file.info, bytes: file.bytes.slice() };
  }

  private loadFile(module: CodecModule, bytes: Uint8Array): DatabaseFile {
    const info = JSON.parse(module.loadPrimitiveDatabase(bytes)) as PrimitiveDatabaseInfo;
    this.current = { info, bytes: bytes.slice() };
    return this.current;
  }
}

/** A database file trained on these clips, in order, with default settings (as the CLI does). */
function train(module: CodecModule, training: ClipSource[]): Uint8Array {
  const builder = new module.PrimitiveDatabaseBuilder();
  try {
    for (const source of training) {
      const clip = parseClip(module, source);
      try {
        builder.addTrainingClip(clip);
      } finally {
        clip.free();
      }
    }
    return builder.build();
  } finally {
    builder.free();
  }
}

/**
 * The `primitives` codec's database (thesis ch. 5) in the playground: the codec encodes against
 * a database of motion primitives, so until one is in the worker this panel says so and offers
 * to train the thesis's one (02_02 + 61_04) from the clip library or to load a database file
 * made by `mocap-codec db build`.
 */
import type { CodecClient } from '../codec/codec-client.ts';
import type { PrimitiveDatabaseInfo } from '../codec/codec-protocol.ts';
import { buildLibraryDatabase, THESIS_TRAINING_CLIPS } from '../codec/primitive-database.ts';
import { stemOf } from '../library/clip-pairing.ts';
import type { LibraryIndex } from '../library/library-index.ts';

export class PrimitiveDbPanel {
  private readonly box: HTMLElement;
  private readonly status: HTMLElement;
  private readonly build: HTMLButtonElement;
  private readonly file: HTMLInputElement;
  private info: PrimitiveDatabaseInfo | undefined;

  /** Adds the panel after `anchor` (hidden until `show(true)`); `onLoaded` runs after each load. */
  constructor(
    anchor: HTMLElement,
    private readonly client: CodecClient,
    private readonly libraryIndex: () => LibraryIndex | undefined,
    private readonly onLoaded: () => void,
  ) {
    const doc = anchor.ownerDocument;
    this.box = doc.createElement('div');
    this.box.className = 'primitive-db';
    this.box.hidden = true;
    this.status = doc.createElement('p');
    this.status.dataset.testid = 'primitive-db-status';
    this.build = doc.createElement('button');
    this.build.type = 'button';
    this.build.dataset.testid = 'primitive-db-build';
    this.build.textContent = `Build database (${THESIS_TRAINING_CLIPS.map(stemOf).join(' + ')})`;
    const label = doc.createElement('label');
    label.textContent = 'or load a database file: ';
    this.file = doc.createElement('input');
    this.file.type = 'file';
    this.file.dataset.testid = 'primitive-db-file';
    label.append(this.file);
    this.box.append(this.status, this.build, ' ', label);
    anchor.after(this.box);
    this.build.addEventListener('click', () => void this.run('Training on the thesis clips…', () => this.buildFromLibrary()));
    this.file.addEventListener('change', () => {
      const chosen = this.file.files?.[0];
      if (chosen !== undefined) void this.run(`Reading ${chosen.name}…`, () => this.loadFile(chosen));
    });
    this.render();
    // A worker that already holds a database (none yet, on a fresh page) keeps using it.
    void client.call({ kind: 'primitiveDatabase' }).then((info) => {
      if (info !== null) this.info = info;
      this.render();
    });
  }

  get loaded(): boolean {
    return this.info !== undefined;
  }

  show(visible: boolean): void {
    this.box.hidden = !visible;
  }

  private async buildFromLibrary(): Promise<PrimitiveDatabaseInfo> {
    const index = this.libraryIndex();
    if (index === undefined) throw new Error('the clip list has not loaded yet; try again in a moment');
    return (await buildLibraryDatabase(this.client, index)).info;
  }

  private async loadFile(file: File): Promise<PrimitiveDatabaseInfo> {
    return this.client.call({ kind: 'loadPrimitiveDatabase', bytes: new Uint8Array(await file.arrayBuffer()) });
  }

  private async run(busyText: string, action: () => Promise<PrimitiveDatabaseInfo>): Promise<void> {
    this.build.disabled = this.file.disabled = true;
    this.status.textContent = busyText;
    try {
      this.info = await action();
      this.render();
      this.onLoaded();
    } catch (error) {
      this.render(`Could not load a primitive database: ${error instanceof Error ? error.message : String(error)}`);
    } finally {
      this.build.disabled = this.file.disabled = false;
      this.file.value = '';
    }
  }

  private render(problem?: string): void {
    const info = this.info;
    const state =
      info === undefined
        ? 'No primitive database loaded: the primitives codec encodes motion against one, so build it from the thesis training clips or load a file made by `mocap-codec db build`.'
        : `Primitive database ${info.id} loaded: ${info.primitives} primitives for ${info.joints} joints, ${info.bytes} bytes, trained on ${info.training.join(' + ')}.`;
    this.status.textContent = problem === undefined ? state : `${problem} ${state}`;
  }
}

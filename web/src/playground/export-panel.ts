/**
 * Exports of the last result (not an approximation): the decoded motion as BVH (from the
 * worker's decoded clip) or glTF (the character on screen), the bitstream, and the share link.
 */
import type { CodecClient } from '../codec/codec-client.ts';
import type { ComparisonView } from '../viewer/comparison-view.ts';
import { characterToGlb } from '../viewer/gltf-export.ts';
import type { BusyIndicator } from './busy-indicator.ts';
import { download } from '../site/download.ts';
import { exportBaseName } from './downloads.ts';
import type { KnobResult } from './knob-session.ts';
import type { PlaygroundElements } from './page-elements.ts';
import type { Panel } from './panel.ts';
import { shareUrl } from './share-url.ts';

export class ExportPanel implements Panel {
  private last: KnobResult | undefined;

  constructor(
    private readonly ui: PlaygroundElements['exports'],
    private readonly client: CodecClient,
    private readonly view: ComparisonView,
    private readonly busy: BusyIndicator,
    setStatus: (text: string) => void,
    showError: (error: unknown) => void,
  ) {
    ui.bvh.addEventListener('click', () => void this.exportBvh().catch(showError));
    ui.gltf.addEventListener('click', () => void this.exportGltf().catch(showError));
    ui.stream.addEventListener('click', () => this.downloadStream());
    ui.copyLink.addEventListener('click', () => {
      navigator.clipboard.writeText(ui.shareLink.href).then(
        () => setStatus('Link copied.'),
        () => setStatus(`Copy this link: ${ui.shareLink.href}`),
      );
    });
  }

  /** Nothing of a new clip to export until its first result. */
  setClip(): void {
    this.last = undefined;
    for (const button of [this.ui.bvh, this.ui.gltf, this.ui.stream]) button.disabled = true;
  }

  /** The result to export; the address bar and the share link say how to come back to it. */
  keep(result: KnobResult): void {
    this.last = result;
    for (const button of [this.ui.bvh, this.ui.gltf, this.ui.stream]) button.disabled = false;
    const url = shareUrl(location.href, { clip: result.clip.key, codec: result.codec.name, knob: Number(result.knobValue) });
    history.replaceState(history.state, '', url);
    this.ui.shareLink.href = url;
    this.ui.copyLink.disabled = false;
  }

  /** The panel has no canvas or chart. */
  resize(): void {}

  dispose(): void {}

  private baseName(last: KnobResult): string {
    return exportBaseName(last.clip.name, last.codec.name, last.codec.knob, last.knobValue);
  }

  private async exportBvh(): Promise<void> {
    const last = this.last;
    if (last === undefined) return;
    const text = await this.busy.track('Writing BVH…', this.client.call({ kind: 'exportDecodedBvh', clipKey: last.clip.key }));
    download(document, `${this.baseName(last)}.bvh`, text, 'text/plain');
  }

  private async exportGltf(): Promise<void> {
    const last = this.last;
    if (last === undefined || this.view.decoded === undefined) return;
    const name = this.baseName(last);
    const glb = await this.busy.track('Writing glTF…', characterToGlb(this.view.decoded, name));
    download(document, `${name}.glb`, glb, 'model/gltf-binary');
  }

  private downloadStream(): void {
    const last = this.last;
    if (last === undefined) return;
    download(document, `${this.baseName(last)}.mcs`, last.stream.slice(), 'application/octet-stream');
  }
}

/**
 * The crowd panel: M characters of the loaded clip at different distances share one bit
 * budget (thesis § 6.5, `crowdBudgets` in the codec); each is its share's truncation of one
 * `spiht` stream. Moving the camera re-shares the budget; the table shows each character's
 * rate and error, and how many characters one core decodes in real time.
 */
import { StaleRequestError, type CodecClient } from '../codec/codec-client.ts';
import type { CrowdAnswer } from '../codec/codec-protocol.ts';
import { CrowdView } from '../viewer/crowd-view.ts';
import type { PlaygroundElements } from './page-elements.ts';
import { asRigged, ScenePanel } from './panel.ts';

export class CrowdPanel extends ScenePanel {
  private view: CrowdView | undefined;
  private inFlight = false;
  private again = false;

  constructor(
    private readonly ui: PlaygroundElements['crowd'],
    private readonly client: CodecClient,
    private readonly showError: (error: unknown) => void,
  ) {
    super(ui.section, ui.start);
  }

  /** The crowd view's stage follows its canvas by itself. */
  resize(): void {}

  protected start(): void {
    if (this.clip === undefined) return;
    this.view ??= new CrowdView(this.ui.canvas);
    this.view.onCameraChange = () => this.request();
    const count = Math.min(Math.max(Math.round(Number(this.ui.count.value)) || 5, 2), 12);
    this.view.setCrowd(this.clip.motion, count, this.clip.fps);
  }

  protected stop(): void {
    this.view?.dispose();
    this.view = undefined;
    this.ui.rows.replaceChildren();
    this.ui.realTime.textContent = '';
  }

  /** One request at a time; camera moves meanwhile coalesce into one more. */
  private request(): void {
    if (this.inFlight) {
      this.again = true;
      return;
    }
    const { view, clip } = this;
    if (view === undefined || clip === undefined) return;
    this.inFlight = true;
    const distances = view.distancesCm();
    const totalKbps = Math.max(Number(this.ui.kbps.value) || 24, 0.1);
    this.client
      .call({ kind: 'crowd', clipKey: clip.key, distances, totalKbps }, 'crowd')
      .then((answer) => {
        if (view !== this.view) return;
        answer.characters.forEach((character, k) => view.setMotion(k, asRigged(character.decoded)));
        this.showTable(answer, distances, totalKbps);
      })
      .catch((error: unknown) => {
        if (!(error instanceof StaleRequestError)) this.showError(error);
      })
      .finally(() => {
        this.inFlight = false;
        if (this.again) {
          this.again = false;
          this.request();
        }
      });
  }

  private showTable(answer: CrowdAnswer, distancesCm: number[], totalKbps: number): void {
    this.ui.rows.replaceChildren(
      ...answer.characters.map((character, k) => {
        const row = document.createElement('tr');
        const cells = [String(k + 1), (distancesCm[k] / 100).toFixed(2), character.kbps.toFixed(2), character.errMeanCm.toFixed(3), character.decodeMs.toFixed(1)];
        row.append(...cells.map((text) => Object.assign(document.createElement('td'), { textContent: text })));
        return row;
      }),
    );
    const sum = answer.characters.reduce((s, c) => s + c.kbps, 0);
    this.ui.realTime.textContent =
      `${answer.characters.length} characters share ${sum.toFixed(1)} of ${totalKbps} kbit/s. ` +
      `One core decodes ${answer.realTimeCharacters} such characters in real time (truncate + decode + bone data in the worker).`;
  }
}

/**
 * The crowd panel: M characters of the loaded clip at different distances share the scene
 * (thesis § 6.5): one bit budget (`crowdBudgets`; each character a cut of one embedded stream),
 * or one on-screen error (`crowdBounds`; each character encoded by the error-bounded codec to a
 * bound proportional to its distance). Moving the camera re-shares; the table shows each
 * character's rate, bound and error, and how many characters one core decodes in real time.
 */
import { StaleRequestError, type CodecClient } from '../codec/codec-client.ts';
import type { CrowdAnswer, CrowdShare } from '../codec/codec-protocol.ts';
import { CrowdView } from '../viewer/crowd-view.ts';
import type { PlaygroundElements } from './page-elements.ts';
import { asRigged, ScenePanel, showInputsOfChoice } from './panel.ts';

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
    showInputsOfChoice(ui.share, 'share');
    for (const input of [ui.share, ui.kbps, ui.bound]) input.addEventListener('change', () => this.view !== undefined && this.request());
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
    this.ui.realTime.setAttribute('aria-busy', 'true');
    const distances = view.distancesCm();
    const share = this.share();
    this.client
      .call({ kind: 'crowd', clipKey: clip.key, distances, share }, 'crowd')
      .then((answer) => {
        if (view !== this.view) return;
        answer.characters.forEach((character, k) => view.setMotion(k, asRigged(character.decoded)));
        this.showTable(answer, distances, share);
      })
      .catch((error: unknown) => {
        if (!(error instanceof StaleRequestError)) this.showError(error);
      })
      .finally(() => {
        this.inFlight = false;
        this.ui.realTime.removeAttribute('aria-busy');
        if (this.again) {
          this.again = false;
          this.request();
        }
      });
  }

  private share(): CrowdShare {
    if (this.ui.share.value === 'error') return { by: 'error', nearestCm: Math.max(Number(this.ui.bound.value) || 0.5, 0.05) };
    return { by: 'rate', totalKbps: Math.max(Number(this.ui.kbps.value) || 24, 0.1) };
  }

  private showTable(answer: CrowdAnswer, distancesCm: number[], share: CrowdShare): void {
    const cm = (value: number | undefined) => (value === undefined ? '–' : value.toFixed(3));
    this.ui.rows.replaceChildren(
      ...answer.characters.map((character, k) => {
        const row = document.createElement('tr');
        const cells = [
          String(k + 1),
          (distancesCm[k] / 100).toFixed(2),
          character.kbps.toFixed(2),
          cm(character.errMeanCm),
          character.decodeMs.toFixed(1),
          cm(character.boundCm),
          cm(character.errMaxCm),
        ];
        row.append(...cells.map((text) => Object.assign(document.createElement('td'), { textContent: text })));
        return row;
      }),
    );
    const sum = answer.characters.reduce((s, c) => s + c.kbps, 0);
    const { length } = answer.characters;
    const shared =
      share.by === 'rate'
        ? `${length} characters share ${sum.toFixed(1)} of ${share.totalKbps} kbit/s (cuts of one ${answer.codec} stream). `
        : `${length} characters take ${sum.toFixed(1)} kbit/s in all, each within its bound (${answer.codec}; the nearest ${share.nearestCm} cm, farther ones in proportion to distance). `;
    const work = share.by === 'rate' ? 'truncate + decode + bone data' : 'decode + bone data';
    this.ui.realTime.textContent = `${shared}One core decodes ${answer.realTimeCharacters} such characters in real time (${work} in the worker).`;
  }
}

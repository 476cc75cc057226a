/**
 * The page's status line and its message box: problems with the files of the last drop stay
 * up until the next pick, an action's error until the next success, and a warning about the
 * clip on screen (an implausible unit) as long as it is shown.
 *
 * The status line takes a fixed two lines, however long its text (the whole text is its
 * title): its text changes with every knob move, and a line more or less would move the
 * panel, and the slider being dragged, up and down.
 */
import { StaleRequestError } from '../codec/codec-client.ts';

const STATUS_LINES = 2;

export class StatusLine {
  private fileProblems: string[] = [];
  private actionError = '';
  private clipWarning = '';

  constructor(
    private readonly status: HTMLElement,
    private readonly messages: HTMLElement,
  ) {
    const lineHeight = 1.3;
    Object.assign(status.style, {
      lineHeight: String(lineHeight),
      height: `${STATUS_LINES * lineHeight}em`,
      overflow: 'hidden',
      display: '-webkit-box',
      webkitBoxOrient: 'vertical',
      webkitLineClamp: String(STATUS_LINES),
      alignSelf: 'center',
    });
  }

  set(text: string): void {
    this.status.textContent = text;
    this.status.title = text;
  }

  /** An action failed (superseded work is not a failure). */
  showError = (error: unknown): void => {
    if (error instanceof StaleRequestError) return;
    this.actionError = error instanceof Error ? error.message : String(error);
    this.render();
  };

  clearError(): void {
    this.actionError = '';
    this.render();
  }

  /** The crate's `unit_warning` for the clip now shown (null: none), in the page's words. */
  showClipWarning(unitWarning: string | null): void {
    this.clipWarning =
      unitWarning === null ? '' : `Units: ${unitWarning}. Until then every error figure in cm on this page is off by the same factor.`;
    this.render();
  }

  showFileProblems(problems: string[]): void {
    this.fileProblems = problems;
    this.render();
  }

  private render(): void {
    const text = [this.clipWarning, ...this.fileProblems, this.actionError].filter((m) => m !== '').join('\n');
    this.messages.textContent = text;
    this.messages.hidden = text === '';
  }
}

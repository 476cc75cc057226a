/**
 * Keyboard answers on a rating scale's row of buttons, for any step (half points included):
 * ←/→ move the highlight along the row, a digit jumps to that whole score, and `choose` says
 * what a move does — rating highlights and waits for Enter, DSCQS chooses at once. The keys
 * are listed in README "Keyboard".
 */
export class ScaleKeys {
  private index: number | null = null;

  constructor(private readonly buttons: readonly HTMLButtonElement[], private readonly values: readonly number[], private readonly choose: boolean) {}

  /** Handles a key; true when it was one of the scale's. */
  key(event: KeyboardEvent): boolean {
    if (event.key === 'ArrowLeft' || event.key === 'ArrowRight') {
      const step = event.key === 'ArrowLeft' ? -1 : 1;
      const from = this.index ?? (step > 0 ? -1 : this.buttons.length);
      this.moveTo(Math.min(Math.max(from + step, 0), this.buttons.length - 1));
      return true;
    }
    if (/^[0-9]$/.test(event.key)) {
      const at = this.values.indexOf(Number(event.key));
      if (at >= 0) {
        this.moveTo(at);
        if (!this.choose) this.buttons[at].click();
      }
      return at >= 0;
    }
    return false;
  }

  /** The highlighted button (Enter answers with it), if any. */
  highlighted(): HTMLButtonElement | null {
    return this.index === null ? null : this.buttons[this.index];
  }

  private moveTo(index: number): void {
    if (this.buttons[index].disabled) return;
    this.index = index;
    for (const [i, b] of this.buttons.entries()) b.classList.toggle('highlighted', i === index);
    if (this.choose) this.buttons[index].click();
  }
}

/**
 * Shows a spinner with a label for work that takes longer than ~200 ms (shorter work would
 * only flicker). Several tasks may overlap; the newest label wins until all are done.
 * Idle, the indicator is invisible but keeps its place, so showing it moves nothing.
 */
export const BUSY_DELAY_MS = 200;

export class BusyIndicator {
  private readonly running = new Map<number, string>();
  private nextId = 1;

  constructor(
    private readonly element: HTMLElement,
    private readonly label: HTMLElement,
  ) {
    element.hidden = false;
    this.render();
  }

  async track<T>(label: string, work: Promise<T>): Promise<T> {
    const id = this.nextId++;
    const timer = setTimeout(() => {
      this.running.set(id, label);
      this.render();
    }, BUSY_DELAY_MS);
    try {
      return await work;
    } finally {
      clearTimeout(timer);
      this.running.delete(id);
      this.render();
    }
  }

  private render(): void {
    const labels = [...this.running.values()];
    this.element.style.visibility = labels.length === 0 ? 'hidden' : 'visible';
    this.element.setAttribute('aria-busy', String(labels.length > 0));
    if (labels.length > 0) this.label.textContent = labels[labels.length - 1];
  }
}

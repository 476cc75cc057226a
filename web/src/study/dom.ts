/**
 * Tiny DOM builder for the study pages. Text goes in through textContent only: protocol and
 * URL text never reaches innerHTML.
 */
export interface ElementOptions {
  className?: string;
  text?: string;
  testId?: string;
  attrs?: Record<string, string>;
}

export function el<K extends keyof HTMLElementTagNameMap>(
  document: Document,
  tag: K,
  options: ElementOptions = {},
  children: (Node | null)[] = [],
): HTMLElementTagNameMap[K] {
  const node = document.createElement(tag);
  if (options.className !== undefined) node.className = options.className;
  if (options.text !== undefined) node.textContent = options.text;
  if (options.testId !== undefined) node.dataset.testid = options.testId;
  for (const [name, value] of Object.entries(options.attrs ?? {})) node.setAttribute(name, value);
  for (const child of children) if (child !== null) node.append(child);
  return node;
}

export function button(document: Document, label: string, testId: string, onClick: () => void): HTMLButtonElement {
  const node = el(document, 'button', { text: label, testId, attrs: { type: 'button' } });
  node.addEventListener('click', onClick);
  return node;
}

export function paragraphs(document: Document, texts: readonly string[]): HTMLElement[] {
  return texts.map((text) => el(document, 'p', { text }));
}

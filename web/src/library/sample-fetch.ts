/**
 * The empty library's "Get the CMU sample clips": asks the dev server to run
 * `npm run data -- fetch` (web/server/data-fetch-endpoint.ts) and shows its progress. Offered
 * only where the server says so (not in build folders, not over a folder the user chose).
 */
import type { FetchEvent } from '../../server/cmu-fetch.ts';
import type { SampleFetchEnd, SampleFetchOffer } from '../../server/data-fetch-endpoint.ts';

const ENDPOINT = 'mocap-data/fetch';
const TEST_ID = 'sample-fetch';

/** Shows the offer after `anchor` when the server makes one; `onFetched` runs after a complete fetch. */
export async function offerSampleFetch(anchor: HTMLElement, onFetched: () => void): Promise<void> {
  document.querySelector(`[data-testid="${TEST_ID}"]`)?.remove();
  const response = await fetch(ENDPOINT, { cache: 'no-store' });
  if (!response.ok) return;
  const offer = (await response.json()) as SampleFetchOffer;
  if (!offer.available) return;

  const box = document.createElement('div');
  box.className = 'sample-fetch';
  box.dataset.testid = TEST_ID;
  const button = document.createElement('button');
  button.type = 'button';
  button.textContent = 'Get the CMU sample clips';
  button.dataset.testid = 'sample-fetch-start';
  const bar = document.createElement('progress');
  bar.max = offer.files;
  bar.value = 0;
  bar.hidden = true;
  const line = document.createElement('p');
  line.dataset.testid = 'sample-fetch-progress';
  line.textContent = `${offer.files} files from mocap.cs.cmu.edu (and the BVH conversions from GitHub) into ${offer.target}.`;
  const terms = document.createElement('pre');
  terms.className = 'sample-fetch-terms';
  terms.textContent = offer.terms;
  box.append(button, bar, line, terms);
  anchor.after(box);

  button.addEventListener('click', () => {
    button.disabled = true;
    bar.hidden = false;
    run(bar, line).then(
      (end) => {
        line.textContent = end.ok ? end.message : [end.message, ...end.failed].join('\n');
        if (end.ok) {
          box.remove();
          onFetched();
        } else button.disabled = false;
      },
      (error: unknown) => {
        line.textContent = `The fetch failed: ${error instanceof Error ? error.message : String(error)}`;
        button.disabled = false;
      },
    );
  });
}

async function run(bar: HTMLProgressElement, line: HTMLElement): Promise<SampleFetchEnd> {
  const response = await fetch(ENDPOINT, { method: 'POST' });
  if (!response.ok || response.body === null) throw new Error(`HTTP ${response.status}: ${await response.text()}`);
  const reader = response.body.pipeThrough(new TextDecoderStream()).getReader();
  let pending = '';
  for (let chunk = await reader.read(); !chunk.done; chunk = await reader.read()) {
    pending += chunk.value;
    const lines = pending.split('\n');
    pending = lines.pop() ?? '';
    for (const text of lines) {
      const event = JSON.parse(text) as FetchEvent | SampleFetchEnd;
      if (event.kind === 'done') return event;
      if (event.kind === 'progress') {
        const of = event.total === null ? '' : ` of ${mb(event.total)}`;
        line.textContent = `${event.file}: ${mb(event.received)}${of} (${mb(event.bytesSoFar)} so far)`;
      } else if (event.kind === 'file') {
        bar.value = event.index + 1;
        if (event.state === 'failed' && event.message !== undefined) line.textContent = event.message;
      }
    }
  }
  throw new Error('the dev server ended the fetch without a result');
}

function mb(bytes: number): string {
  return `${(bytes / 1e6).toFixed(1)} MB`;
}

/**
 * A JATOS component page without a browser, for unit tests: what the browser gets when it
 * follows a study link (redirects, the ID cookie), with the double's jatos.js run in a small
 * window-like `vm` context that talks HTTP and WebSocket to the double. Node 20 has no
 * WebSocket client: the page gets the `ws` package's, which has the browser's surface
 * jatos.js uses (readyState and its constants, on* handlers with `event.data` a string for
 * text, send, close).
 */
import { createContext, runInContext } from 'node:vm';
import { WebSocket } from 'ws';
import { doubleJatosJs, type JatosDouble } from './server.ts';

export async function openComponent(double: JatosDouble, url: string) {
  let response = await fetch(url, { redirect: 'manual' });
  while (response.status === 303) response = await fetch(new URL(response.headers.get('location')!, url), { redirect: 'manual' });
  if (response.status !== 200) throw new Error(`${url}: HTTP ${response.status} ${await response.text()}`);
  const pageUrl = response.url;
  const cookie = response.headers.getSetCookie().map((c) => c.split(';')[0]).join('; ');
  const events = new EventTarget();
  const navigations: string[] = [];
  const context = createContext({
    document: { cookie },
    location: { pathname: new URL(pageUrl).pathname, get href() { return pageUrl; }, set href(to: string) { navigations.push(to); } },
    fetch, URL, URLSearchParams, AbortController, Event, setTimeout, clearTimeout, console,
    WebSocket,
    addEventListener: events.addEventListener.bind(events),
    dispatchEvent: events.dispatchEvent.bind(events),
  });
  context.window = context;
  runInContext(await doubleJatosJs(), context);
  const runUuid = new URL(pageUrl).pathname.split('/')[2];
  return { context, navigations, pageUrl, runUuid, run: () => double.studyResults().find((r) => r.uuid === runUuid)! };
}

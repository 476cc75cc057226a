/**
 * `/?results`: the analysis page. Loads exported files (CSV or JSON, many participants at
 * once) or the sessions stored in this browser, and shows per-participant thresholds, group
 * statistics, DMOS and t-test tables computed by the tested modules in this folder.
 */
import { el } from '../study/dom.ts';
import { download } from '../site/download.ts';
import { parseResults, toCsv } from '../study/results-export.ts';
import type { TrialRecord } from '../study/study-records.ts';
import { StudyStore } from '../study/study-store.ts';
import { STUDY_CSS } from '../study/study-styles.ts';
import { renderAnalysis } from './results-view.ts';

export function startResultsPage(document: Document): void {
  const style = el(document, 'style', { text: STUDY_CSS });
  document.head.append(style);
  document.title = 'Study results';
  const output = el(document, 'section', { testId: 'results-output' });
  const status = el(document, 'p', { className: 'muted', testId: 'results-status', text: 'Load exported files or the sessions stored in this browser.' });
  const fileInput = el(document, 'input', { testId: 'results-files', attrs: { type: 'file', multiple: '', accept: '.csv,.json' } });
  const localButton = el(document, 'button', { text: 'Load sessions stored in this browser', testId: 'results-local', attrs: { type: 'button' } });
  const exportButton = el(document, 'button', { text: 'Download all trials (CSV)', testId: 'results-export-trials', attrs: { type: 'button' } });
  let records: TrialRecord[] = [];

  const show = (loaded: TrialRecord[], source: string) => {
    // The same trial loaded twice (two exports of one session) counts once.
    const byId = new Map(loaded.map((r) => [r.trialId, r]));
    records = [...byId.values()];
    status.textContent = `${records.length} trials from ${new Set(records.map((r) => r.sessionKey)).size} sessions (${source}).`;
    renderAnalysis(document, output, records);
  };
  const fail = (error: unknown) => {
    status.textContent = error instanceof Error ? error.message : String(error);
  };

  fileInput.addEventListener('change', () => {
    const files = [...(fileInput.files ?? [])];
    Promise.all(files.map(async (f) => parseResults(await f.text())))
      .then((lists) => show(lists.flat(), `${files.length} files`))
      .catch(fail);
  });
  localButton.addEventListener('click', () => {
    (async () => {
      const store = await StudyStore.open();
      const sessions = await store.sessions();
      const lists = await Promise.all(sessions.map((s) => store.trials(s.sessionKey)));
      store.close();
      show(lists.flat(), 'this browser');
    })().catch(fail);
  });
  exportButton.addEventListener('click', () => download(document, 'study-trials.csv', toCsv(records), 'text/csv'));

  document.body.replaceChildren(el(document, 'main', { className: 'study' }, [
    el(document, 'h1', { text: 'Study results' }),
    el(document, 'div', { className: 'controls' }, [fileInput, localButton, exportButton]),
    status,
    output,
  ]));
}

/**
 * `/?results`: the analysis page. Loads exported files (CSV or JSON, many participants at
 * once) or the sessions stored in this browser, applies the exclusion rules each protocol
 * declares, and shows per-participant thresholds and fits (per part or condition group), the
 * paired part comparison, group statistics, DMOS and t-test tables computed by the tested
 * modules in this folder, with and without the excluded. A protocol's rules, declared
 * assignment and parts come from its file, loaded with the results or else from this site.
 */
import { assignmentGroups } from '../study/conditions.ts';
import { el } from '../study/dom.ts';
import { download } from '../site/download.ts';
import { protocolHash, validateProtocol, type Protocol } from '../study/protocol.ts';
import { loadProtocol } from '../study/protocol-library.ts';
import { parseResults, toCsv } from '../study/results-export.ts';
import type { TrialRecord } from '../study/study-records.ts';
import { StudyStore } from '../study/study-store.ts';
import { STUDY_CSS } from '../study/study-styles.ts';
import { declaredExclusion, excludeByProtocol, type DeclaredExclusion } from './exclusion-rules.ts';
import type { Design } from './results-analysis.ts';
import { renderAnalysis } from './results-view.ts';

interface KnownProtocol {
  protocol: Protocol;
  hash: string;
  /** Where it came from, for the notes. */
  source: string;
}

/** A loaded file that is a protocol rather than results; refused with its errors when invalid. */
async function asProtocolFile(name: string, text: string): Promise<KnownProtocol | null> {
  let raw: unknown;
  try {
    raw = JSON.parse(text);
  } catch {
    return null;
  }
  if (raw === null || typeof raw !== 'object' || Array.isArray(raw) || !('procedure' in raw && 'stimuli' in raw)) return null;
  const result = validateProtocol(raw);
  if (!result.ok) throw new Error(`${name} is not a valid protocol:\n${result.errors.join('\n')}`);
  return { protocol: result.protocol, hash: await protocolHash(raw), source: name };
}

interface Declared {
  exclusions: DeclaredExclusion[];
  /** protocolId → its declared assignment and parts, where its file is known. */
  designs: Map<string, Design>;
}

/** Each protocol of the records with its rules and declared assignment, from the loaded files or this site's library. */
async function declaredRules(records: readonly TrialRecord[], files: ReadonlyMap<string, KnownProtocol>): Promise<Declared> {
  const ids = [...new Set(records.map((r) => r.protocolId))].sort();
  const designs = new Map<string, Design>();
  const exclusions = await Promise.all(ids.map(async (protocolId): Promise<DeclaredExclusion> => {
    let known = files.get(protocolId);
    if (known === undefined) {
      try {
        const loaded = await loadProtocol(protocolId);
        known = { protocol: loaded.protocol, hash: loaded.hash, source: 'this site' };
      } catch (error) {
        const why = error instanceof Error ? error.message.split('\n')[0] : String(error);
        return { protocolId, rules: null, note: `its protocol file is not loaded and not on this site (${why}); load it with the results to apply its exclusion rules.` };
      }
    }
    const groups = assignmentGroups(known.protocol);
    if (groups !== null) designs.set(protocolId, { assignment: groups.assignment, parts: known.protocol.parts?.items.map((p) => p.id) ?? [] });
    const rules = declaredExclusion(known.protocol)?.rules ?? null;
    const hashes = new Set(records.filter((r) => r.protocolId === protocolId).map((r) => r.protocolHash));
    // The rules are only "declared in advance" if the file is the one the data were collected with.
    const changed = hashes.has(known.hash) && hashes.size === 1 ? null : `the protocol file from ${known.source} (SHA-256 ${known.hash.slice(0, 12)}…) is not the one every trial was collected with (${[...hashes].map((h) => `${h.slice(0, 12)}…`).join(', ')}); its rules are applied as written.`;
    if (rules === null) return { protocolId, rules, note: changed ?? 'the protocol declares no exclusion rules; nobody is excluded.' };
    return { protocolId, rules, note: changed };
  }));
  return { exclusions, designs };
}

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

  const show = async (loaded: TrialRecord[], source: string, protocols: ReadonlyMap<string, KnownProtocol> = new Map()) => {
    // The same trial loaded twice (two exports of one session) counts once.
    const byId = new Map(loaded.map((r) => [r.trialId, r]));
    records = [...byId.values()];
    status.textContent = `${records.length} trials from ${new Set(records.map((r) => r.sessionKey)).size} sessions (${source}).`;
    const declared = await declaredRules(records, protocols);
    renderAnalysis(document, output, records, excludeByProtocol(records, declared.exclusions), declared.designs);
  };
  const fail = (error: unknown) => {
    status.textContent = error instanceof Error ? error.message : String(error);
  };

  fileInput.addEventListener('change', () => {
    const files = [...(fileInput.files ?? [])];
    (async () => {
      const protocols = new Map<string, KnownProtocol>();
      const lists = await Promise.all(files.map(async (f) => {
        const text = await f.text();
        const protocol = await asProtocolFile(f.name, text);
        if (protocol === null) return parseResults(text);
        protocols.set(protocol.protocol.id, protocol);
        return [];
      }));
      await show(lists.flat(), `${files.length} files`, protocols);
    })().catch(fail);
  });
  localButton.addEventListener('click', () => {
    (async () => {
      const store = await StudyStore.open();
      const sessions = await store.sessions();
      const lists = await Promise.all(sessions.map((s) => store.trials(s.sessionKey)));
      store.close();
      await show(lists.flat(), 'this browser');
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

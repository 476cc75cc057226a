/**
 * Export of trial records: one flat row per trial as CSV (RFC 4180 quoting) or JSON. The
 * analysis page reads both back with `parseResults`.
 */
import { NUMERIC_COLUMNS, RESULT_COLUMNS } from './record-schema.ts';
import type { TrialRecord } from './study-records.ts';
import type { UploadBatch } from './upload-wire.ts';

function csvField(value: unknown): string {
  if (value === null || value === undefined) return '';
  const text = String(value);
  return /[",\r\n]/.test(text) ? `"${text.replace(/"/g, '""')}"` : text;
}

export function toCsv(records: readonly TrialRecord[]): string {
  const lines = [RESULT_COLUMNS.join(',')];
  for (const r of records) lines.push(RESULT_COLUMNS.map((c) => csvField(r[c])).join(','));
  return `${lines.join('\r\n')}\r\n`;
}

export function toJson(records: readonly TrialRecord[]): string {
  return JSON.stringify(records, null, 1);
}

/** RFC 4180 CSV into rows of strings. */
export function parseCsv(text: string): string[][] {
  const rows: string[][] = [];
  let row: string[] = [];
  let field = '';
  let quoted = false;
  for (let i = 0; i < text.length; i++) {
    const ch = text[i];
    if (quoted) {
      if (ch === '"' && text[i + 1] === '"') {
        field += '"';
        i++;
      } else if (ch === '"') quoted = false;
      else field += ch;
    } else if (ch === '"') quoted = true;
    else if (ch === ',') {
      row.push(field);
      field = '';
    } else if (ch === '\n' || ch === '\r') {
      if (ch === '\r' && text[i + 1] === '\n') i++;
      row.push(field);
      rows.push(row);
      row = [];
      field = '';
    } else field += ch;
  }
  if (field !== '' || row.length > 0) {
    row.push(field);
    rows.push(row);
  }
  return rows;
}

/**
 * Reads results back into records: an exported file (CSV or a JSON array; unknown columns are
 * kept as text) or JATOS result data (upload batches, one per line).
 */
export function parseResults(text: string): TrialRecord[] {
  const trimmed = text.trimStart();
  if (trimmed.startsWith('[')) return JSON.parse(trimmed) as TrialRecord[];
  if (trimmed.startsWith('{')) return parseJatosResults(text);
  const [header, ...rows] = parseCsv(text);
  if (header === undefined) return [];
  return rows
    .filter((r) => r.length > 1)
    .map((cells) => {
      const record: Record<string, unknown> = {};
      header.forEach((name, i) => {
        const cell = cells[i] ?? '';
        const key = name as keyof TrialRecord;
        if (cell === '') record[name] = null;
        else if (key === 'correct') record[name] = cell === 'true';
        else if (NUMERIC_COLUMNS.has(key)) record[name] = Number(cell);
        else record[name] = cell;
      });
      return record as unknown as TrialRecord;
    });
}

/**
 * Reads JATOS result data (one component result's data, or several exported together): one
 * UploadBatch per line. A batch JATOS stored but whose answer got lost is sent again, so a
 * record may appear twice; it is kept once (per session and recordId).
 */
export function parseJatosResults(text: string): TrialRecord[] {
  const seen = new Set<string>();
  const records: TrialRecord[] = [];
  for (const [i, line] of text.split('\n').entries()) {
    if (line.trim() === '') continue;
    let batch: UploadBatch;
    try {
      batch = JSON.parse(line) as UploadBatch;
    } catch {
      throw new Error(`JATOS result data, line ${i + 1}: not JSON (is this a Mocap Perception Lab study's result data?)`);
    }
    if (batch?.session?.sessionId === undefined || !Array.isArray(batch.records)) throw new Error(`JATOS result data, line ${i + 1}: not an answer batch`);
    for (const record of batch.records) {
      const key = `${batch.session.sessionId}/${record.recordId}`;
      if (record.kind !== 'trial' || seen.has(key)) continue;
      seen.add(key);
      records.push(record.trial);
    }
  }
  return records;
}

/** Offers text as a file download (no server involved). */
export function download(document: Document, fileName: string, text: string, type: string): void {
  const url = URL.createObjectURL(new Blob([text], { type }));
  const link = document.createElement('a');
  link.href = url;
  link.download = fileName;
  document.body.append(link);
  link.click();
  link.remove();
  setTimeout(() => URL.revokeObjectURL(url), 10_000);
}

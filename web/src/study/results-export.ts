/**
 * Export of trial records: one flat row per trial as CSV (RFC 4180 quoting) or JSON. The
 * analysis page reads both back with `parseResults`.
 */
import { NUMERIC_COLUMNS, RESULT_COLUMNS } from './record-schema.ts';
import type { TrialRecord } from './study-records.ts';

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

/** Reads an exported file (CSV or JSON) back into records; unknown columns are kept as text. */
export function parseResults(text: string): TrialRecord[] {
  const trimmed = text.trimStart();
  if (trimmed.startsWith('[')) return JSON.parse(trimmed) as TrialRecord[];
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

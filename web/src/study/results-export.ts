/**
 * Export of trial records: one flat row per trial as CSV (RFC 4180, written and read by papaparse) or JSON. The
 * analysis page reads both back with `parseResults`.
 */
import Papa from 'papaparse';
import { BOOLEAN_COLUMNS, NUMERIC_COLUMNS, RESULT_COLUMNS } from './record-schema.ts';
import type { TrialRecord } from './study-records.ts';
import type { UploadBatch } from './upload-wire.ts';

export function toCsv(records: readonly TrialRecord[]): string {
  const data = records.map((r) => RESULT_COLUMNS.map((c) => r[c]));
  return `${Papa.unparse({ fields: [...RESULT_COLUMNS], data }, { newline: '\r\n' })}\r\n`;
}

export function toJson(records: readonly TrialRecord[]): string {
  return JSON.stringify(records, null, 1);
}

/** RFC 4180 CSV into rows of strings; a malformed file (say, an unclosed quote) is an error naming its row. */
export function parseCsv(text: string): string[][] {
  const parsed = Papa.parse<string[]>(text, { skipEmptyLines: true });
  const [first] = parsed.errors;
  if (first !== undefined) throw new Error(`CSV row ${(first.row ?? 0) + 1}: ${first.message}`);
  return parsed.data;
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
        else if (BOOLEAN_COLUMNS.has(key)) record[name] = cell === 'true';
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

/**
 * `npm run study-data -- export --db FILE.sqlite --format csv|json [--out FILE]` and
 * `npm run study-data -- sessions --db FILE.sqlite`: the receiver's results, offline. The
 * database is opened read-only (a running server may keep writing) and read with the same
 * queries as the server's `api/export.*` and `api/sessions`.
 */
import { writeFileSync } from 'node:fs';
import { parseArgs } from 'node:util';
import { ResultsDb } from './results-db.ts';

const USAGE = `usage:
  npm run study-data -- export --db FILE.sqlite --format csv|json [--out FILE]   (stdout without --out)
  npm run study-data -- sessions --db FILE.sqlite                               (JSON, one entry per session)`;

export async function main(args: string[]): Promise<void> {
  const [command, ...rest] = args;
  if (command !== 'export' && command !== 'sessions') throw new Error(USAGE);
  let values;
  try {
    ({ values } = parseArgs({
      args: rest,
      options: { db: { type: 'string' }, format: { type: 'string' }, out: { type: 'string' } },
    }));
  } catch (error) {
    throw new Error(`${(error as Error).message}\n${USAGE}`);
  }
  if (values.db === undefined) throw new Error(`study-data ${command} needs --db FILE\n${USAGE}`);
  const { format } = values;
  if (command === 'export' && format !== 'csv' && format !== 'json') throw new Error(`--format must be csv or json\n${USAGE}`);
  if (command === 'sessions' && (format !== undefined || values.out !== undefined)) {
    throw new Error(`study-data sessions takes only --db\n${USAGE}`);
  }

  const db = ResultsDb.open(values.db, { readonly: true });
  let text: string;
  try {
    text = command === 'export' ? db.exportText(format as 'csv' | 'json') : `${JSON.stringify(db.sessions(), null, 1)}\n`;
  } finally {
    db.close();
  }
  if (values.out === undefined) process.stdout.write(text);
  else writeFileSync(values.out, text);
}

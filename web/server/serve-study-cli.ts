/**
 * `npm run serve:study -- DIR --port N --db FILE.sqlite [--prefix /studies/et/] [--token T] [--host H]`:
 * serves a built study folder and receives its results (study-server.ts) until SIGINT or
 * SIGTERM. Once listening it prints the admin token when it made one, then
 * `serving http://HOST:PORT<prefix>` (scripts wait for that line).
 */
import { randomBytes } from 'node:crypto';
import { parseArgs } from 'node:util';
import { createStudyServer, normalisePrefix } from './study-server.ts';

const USAGE = `usage: npm run serve:study -- DIR --port N --db FILE.sqlite [--prefix /studies/et/] [--token T] [--host 127.0.0.1]
  DIR      a folder npm run build:study wrote (it has a site.json)
  --port   TCP port (0: any free one)
  --db     SQLite file the results go to (created when missing)
  --token  the researcher's admin token for api/export.* and api/sessions; else STUDY_ADMIN_TOKEN, else a random one`;

export async function main(args: string[]): Promise<void> {
  let parsed;
  try {
    parsed = parseArgs({
      args,
      allowPositionals: true,
      options: {
        port: { type: 'string' },
        db: { type: 'string' },
        prefix: { type: 'string', default: '/' },
        token: { type: 'string' },
        host: { type: 'string', default: '127.0.0.1' },
      },
    });
  } catch (error) {
    throw new Error(`${(error as Error).message}\n${USAGE}`);
  }
  const { values, positionals } = parsed;
  if (positionals.length !== 1 || values.port === undefined || values.db === undefined) {
    throw new Error(`serve:study needs one DIR, --port and --db\n${USAGE}`);
  }
  const port = Number(values.port);
  if (!/^\d+$/.test(values.port) || port > 65_535) throw new Error(`--port ${values.port} is not a TCP port\n${USAGE}`);

  const given = values.token ?? process.env.STUDY_ADMIN_TOKEN;
  const adminToken = given !== undefined && given !== '' ? given : randomBytes(24).toString('base64url');
  const app = await createStudyServer({
    dir: positionals[0],
    dbFile: values.db,
    prefix: values.prefix,
    adminToken,
    logger: { level: 'warn', stream: process.stderr },
  });
  try {
    await app.listen({ host: values.host, port });
  } catch (error) {
    await app.close();
    const code = (error as NodeJS.ErrnoException).code;
    if (code === 'EADDRINUSE') throw new Error(`port ${port} on ${values.host} is in use`);
    throw new Error(`cannot listen on ${values.host}:${port}: ${(error as Error).message}`);
  }
  const address = app.server.address();
  const actualPort = typeof address === 'object' && address !== null ? address.port : port;
  const host = values.host.includes(':') ? `[${values.host}]` : values.host;
  // The token first: a script that waits for the serving line has read both.
  if (given === undefined || given === '') console.log(`admin token (generated): ${adminToken}`);
  console.log(`serving http://${host}:${actualPort}${normalisePrefix(values.prefix)}`);

  const signal = await new Promise<NodeJS.Signals>((resolve) => {
    process.once('SIGINT', resolve);
    process.once('SIGTERM', resolve);
  });
  await app.close();
  console.log(`stopped (${signal})`);
}

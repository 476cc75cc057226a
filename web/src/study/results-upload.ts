/**
 * Optional upload of a finished session to an HTTP endpoint (POST JSON) or to JATOS
 * (`jatos.appendResultData`). Retries with exponential back-off; every request carries the
 * session key as its idempotency key and every row its trial id, so a retried upload that did
 * reach the server can be de-duplicated there.
 */
import type { TrialRecord } from './study-records.ts';

export interface UploadConfig {
  kind: 'http' | 'jatos';
  url?: string;
  retries?: number;
}

export interface UploadPayload {
  sessionKey: string;
  protocolId: string;
  protocolHash: string;
  records: TrialRecord[];
}

interface JatosApi {
  appendResultData(data: string): Promise<unknown>;
}

export interface UploadEnvironment {
  fetch: typeof fetch;
  jatos?: JatosApi;
  sleep(ms: number): Promise<void>;
}

export const BROWSER_UPLOAD_ENV: UploadEnvironment = {
  fetch: (...args) => fetch(...args),
  get jatos() {
    return (globalThis as { jatos?: JatosApi }).jatos;
  },
  sleep: (ms) => new Promise((resolve) => setTimeout(resolve, ms)),
};

async function attempt(config: UploadConfig, payload: UploadPayload, env: UploadEnvironment): Promise<void> {
  if (config.kind === 'jatos') {
    if (env.jatos === undefined) throw new Error('completion.upload: JATOS is not loaded on this page (jatos.js missing)');
    // One JSON line per session: JATOS appends, so a retry may repeat it; the key de-duplicates.
    await env.jatos.appendResultData(`${JSON.stringify(payload)}\n`);
    return;
  }
  if (config.url === undefined) throw new Error('completion.upload.url: required for kind "http"');
  const response = await env.fetch(config.url, {
    method: 'POST',
    headers: { 'content-type': 'application/json', 'idempotency-key': payload.sessionKey },
    body: JSON.stringify(payload),
  });
  if (!response.ok) throw new Error(`upload to ${config.url}: HTTP ${response.status}`);
}

/** Resolves when one attempt succeeded; rejects with the last error after all retries. */
export async function uploadResults(config: UploadConfig, payload: UploadPayload, env: UploadEnvironment = BROWSER_UPLOAD_ENV): Promise<number> {
  const retries = config.retries ?? 5;
  let lastError: unknown;
  for (let i = 0; i <= retries; i++) {
    try {
      await attempt(config, payload, env);
      return i + 1;
    } catch (error) {
      lastError = error;
      if (i < retries) await env.sleep(500 * 2 ** i);
    }
  }
  throw lastError instanceof Error ? lastError : new Error(String(lastError));
}

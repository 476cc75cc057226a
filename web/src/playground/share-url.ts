/**
 * The playground's state in the address bar (`?clip=…&codec=…&knob=…`), so a link restores
 * the clip, codec and knob position. Only library clips have keys another browser can open.
 */
export interface ShareState {
  clip?: string;
  codec?: string;
  knob?: number;
}

export function readShareState(search: string): ShareState {
  const query = new URLSearchParams(search);
  const knob = Number(query.get('knob'));
  return {
    clip: query.get('clip') ?? undefined,
    codec: query.get('codec') ?? undefined,
    knob: query.has('knob') && Number.isFinite(knob) ? knob : undefined,
  };
}

/** The URL for a state; keeps unrelated query parameters and the path. */
export function shareUrl(current: string, state: ShareState): string {
  const url = new URL(current);
  for (const key of ['clip', 'codec', 'knob'] as const) url.searchParams.delete(key);
  if (state.clip !== undefined && isShareableClip(state.clip)) url.searchParams.set('clip', state.clip);
  if (state.codec !== undefined) url.searchParams.set('codec', state.codec);
  if (state.knob !== undefined) url.searchParams.set('knob', String(state.knob));
  return url.toString();
}

export function isShareableClip(key: string): boolean {
  return key.startsWith('data:');
}

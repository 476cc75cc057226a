/** `02_01` + `wavelet` + `alpha=0.1` → `02_01.wavelet-alpha0.1`, safe in file names. */
export function exportBaseName(clipName: string, codec: string, knob: string, value: number | string): string {
  return `${clipName}.${codec}-${knob}${value}`.replace(/[^A-Za-z0-9._-]+/g, '_');
}

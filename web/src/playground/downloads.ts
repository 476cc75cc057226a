/** Offers bytes or text to the user as a file download. */
export function downloadFile(name: string, content: BlobPart, type: string): void {
  const url = URL.createObjectURL(new Blob([content], { type }));
  const link = document.createElement('a');
  link.href = url;
  link.download = name;
  document.body.append(link);
  link.click();
  link.remove();
  // Revoke later: some browsers read the URL after click() returns.
  setTimeout(() => URL.revokeObjectURL(url), 10_000);
}

/** `02_01` + `wavelet` + `alpha=0.1` → `02_01.wavelet-alpha0.1`, safe in file names. */
export function exportBaseName(clipName: string, codec: string, knob: string, value: number | string): string {
  return `${clipName}.${codec}-${knob}${value}`.replace(/[^A-Za-z0-9._-]+/g, '_');
}

/** How the result figures are written on screen; one place so tests and UI agree. */

/** `31.4:1`; ratios below 10 keep two decimals so small changes stay visible. */
export function formatRatio(cr: number): string {
  if (!Number.isFinite(cr)) return '–';
  return `${cr.toFixed(cr < 10 ? 2 : 1)}:1`;
}

export function formatKbps(kbps: number): string {
  if (!Number.isFinite(kbps)) return '–';
  return `${kbps.toFixed(kbps < 100 ? 2 : 1)} kbit/s`;
}

/** Joint errors to a hundredth of a millimetre: the perceptual thresholds sit near 1 cm. */
export function formatCm(cm: number): string {
  if (!Number.isFinite(cm)) return '–';
  return `${cm.toFixed(3)} cm`;
}

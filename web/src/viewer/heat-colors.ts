/**
 * Error → colour for the per-joint heat view: blue (no error) through green and yellow to red
 * at `maxCm` and beyond. Hue ramps are easy to read on the plain-coloured figures.
 */
import * as THREE from 'three';

/** Default top of the scale: the thesis's perceptual thresholds sit near a couple of cm. */
export const DEFAULT_HEAT_MAX_CM = 3;

export function heatColor(errorCm: number, maxCm: number, target = new THREE.Color()): THREE.Color {
  const t = maxCm > 0 && Number.isFinite(errorCm) ? Math.min(Math.max(errorCm / maxCm, 0), 1) : 0;
  return target.setHSL((1 - t) * (2 / 3), 0.85, 0.5);
}

/** CSS gradient matching `heatColor`, for the legend. */
export function heatLegendGradient(): string {
  const stops = [0, 0.25, 0.5, 0.75, 1].map((t) => `#${heatColor(t, 1).getHexString()} ${t * 100}%`);
  return `linear-gradient(to right, ${stops.join(', ')})`;
}

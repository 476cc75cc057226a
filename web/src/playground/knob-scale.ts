/**
 * Maps a range input's position to a knob value, on the scale the codec declares for its knob
 * (`knobScale` of its descriptor): `log` for knobs spanning decades (alpha: 0.001–1), so the
 * small values where most of the trade-off happens are not squeezed into the first few pixels.
 */
import type { CodecDescription, CodecParam } from '../codec/wasm-codec.ts';

/** A numeric parameter: the only kind a knob can be. */
export type NumberParam = Extract<CodecParam, { kind: 'number' }>;

/** Positions of the range input: 0…SLIDER_STEPS. */
export const SLIDER_STEPS = 1000;

export interface KnobScale {
  logarithmic: boolean;
  toValue(position: number): number;
  toPosition(value: number): number;
}

export function knobScale(param: NumberParam, scale: CodecDescription['knobScale']): KnobScale {
  const { min, max, step } = param;
  const logarithmic = scale === 'log';
  const snap = (value: number): number => {
    const snapped = step > 0 ? Math.round(value / step) * step : value;
    return Number(Math.min(max, Math.max(min, snapped)).toPrecision(12));
  };
  if (logarithmic) {
    const span = Math.log(max / min);
    return {
      logarithmic,
      toValue: (position) => snap(min * Math.exp((position / SLIDER_STEPS) * span)),
      toPosition: (value) => Math.round((Math.log(value / min) / span) * SLIDER_STEPS),
    };
  }
  return {
    logarithmic,
    toValue: (position) => snap(min + (position / SLIDER_STEPS) * (max - min)),
    toPosition: (value) => Math.round(((value - min) / (max - min)) * SLIDER_STEPS),
  };
}

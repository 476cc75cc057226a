/**
 * Maps a range input's position to a knob value. Knobs spanning two or more decades (alpha:
 * 0.001–1) get a logarithmic scale, so the small values where most of the trade-off happens
 * are not squeezed into the first few pixels.
 */
import type { CodecParam } from '../codec/wasm-codec.ts';

/** Positions of the range input: 0…SLIDER_STEPS. */
export const SLIDER_STEPS = 1000;

export interface KnobScale {
  logarithmic: boolean;
  toValue(position: number): number;
  toPosition(value: number): number;
}

export function knobScale(param: CodecParam): KnobScale {
  const min = param.min ?? 0;
  const max = param.max ?? 1;
  const logarithmic = min > 0 && max / min >= 100;
  const snap = (value: number): number => {
    const step = param.step;
    const snapped = step !== undefined && step > 0 ? Math.round(value / step) * step : value;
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

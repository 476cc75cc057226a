import { describe, expect, it } from 'vitest';
import { formatCm, formatKbps, formatRatio } from '../../web/src/playground/figures.ts';
import { SLIDER_STEPS, knobScale } from '../../web/src/playground/knob-scale.ts';
import type { NumberParam } from '../../web/src/playground/knob-scale.ts';

describe('figures', () => {
  it('writes ratios, rates and errors the way the page shows them', () => {
    expect(formatRatio(31.43)).toBe('31.4:1');
    expect(formatRatio(2.345)).toBe('2.35:1');
    expect(formatKbps(5.581)).toBe('5.58 kbit/s');
    expect(formatKbps(1234.56)).toBe('1234.6 kbit/s');
    expect(formatCm(1.31249)).toBe('1.312 cm');
    expect(formatCm(Number.NaN)).toBe('–');
  });
});

describe('knobScale', () => {
  const alpha: NumberParam = { name: 'alpha', kind: 'number', default: 0.05, min: 0.001, max: 1, step: 0.001, integer: false, description: '' };

  it('follows a log scale where the codec declares one and hits both ends exactly', () => {
    const scale = knobScale(alpha, 'log');
    expect(scale.logarithmic).toBe(true);
    expect(scale.toValue(0)).toBe(0.001);
    expect(scale.toValue(SLIDER_STEPS)).toBe(1);
    // Half way on a log scale from 0.001 to 1 is about 0.032, not 0.5.
    expect(scale.toValue(SLIDER_STEPS / 2)).toBe(0.032);
    expect(scale.toValue(scale.toPosition(0.05))).toBeCloseTo(0.05, 2);
  });

  it('follows a linear scale where the codec declares one and snaps to the step', () => {
    const qp: NumberParam = { name: 'qp', kind: 'number', default: 9, min: 4, max: 16, step: 1, integer: true, description: '' };
    const scale = knobScale(qp, 'linear');
    expect(scale.logarithmic).toBe(false);
    expect(scale.toValue(SLIDER_STEPS / 2)).toBe(10);
    expect(scale.toPosition(10)).toBe(SLIDER_STEPS / 2);
  });
});

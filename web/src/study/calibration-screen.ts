/**
 * The credit-card calibration (jsPsych's virtual-chinrest does the same): the participant
 * holds a card of the ISO/IEC 7810 ID-1 size (85.60 × 53.98 mm: bank, ID and loyalty cards)
 * against the screen and resizes a drawn card until the two match. Its width in CSS px over
 * 8.56 cm is the screen's CSS px per cm, which turns a figure height in cm or degrees
 * (presentation.figureHeight) into pixels.
 */
import { button, el } from './dom.ts';
import type { StudyStrings } from './strings.ts';

/** ISO/IEC 7810 ID-1. */
export const CARD_WIDTH_CM = 8.56;
export const CARD_HEIGHT_CM = 5.398;
/** The slider's range in CSS px of card width: 2.5–25 px per mm covers phones to 4K at 100 %. */
const MIN_WIDTH_PX = 120;
const MAX_WIDTH_PX = 1200;
/** Where the card starts: 96 CSS px per inch, what CSS assumes. */
const START_WIDTH_PX = Math.round((96 / 2.54) * CARD_WIDTH_CM);

/** The figure height in CSS px for a protocol's `figureHeight`, given the calibration when it needs one. */
export function figureHeightPx(height: { value: number; unit: 'px' | 'cm' | 'deg'; viewingDistanceCm?: number }, pxPerCm: number | undefined): number {
  if (height.unit === 'px') return height.value;
  if (pxPerCm === undefined) throw new Error(`presentation.figureHeight in ${height.unit} needs the calibration`);
  const cm = height.unit === 'cm' ? height.value : 2 * height.viewingDistanceCm! * Math.tan((height.value * Math.PI) / 360);
  return cm * pxPerCm;
}

/** Shows the card until the participant confirms its size; resolves with CSS px per cm. */
export function runCalibration(document: Document, root: HTMLElement, strings: StudyStrings): Promise<number> {
  return new Promise((resolve) => {
    const card = el(document, 'div', { className: 'calibration-card', testId: 'calibration-card' });
    const slider = el(document, 'input', {
      testId: 'calibration-slider',
      attrs: { type: 'range', min: String(MIN_WIDTH_PX), max: String(MAX_WIDTH_PX), step: '1', value: String(START_WIDTH_PX), 'aria-label': strings.calibrationSlider },
    });
    const size = () => {
      const width = Number(slider.value);
      card.style.width = `${width}px`;
      card.style.height = `${(width * CARD_HEIGHT_CM) / CARD_WIDTH_CM}px`;
    };
    slider.addEventListener('input', size);
    size();
    const done = button(document, strings.continue, 'calibration-done', () => resolve(Number(slider.value) / CARD_WIDTH_CM));
    root.replaceChildren(el(document, 'div', { className: 'card', testId: 'calibration' }, [
      el(document, 'h1', { text: strings.calibrationTitle }),
      el(document, 'p', { text: strings.calibrationText }),
      card,
      el(document, 'div', { className: 'controls' }, [slider]),
      el(document, 'div', { className: 'controls' }, [done]),
    ]));
  });
}

/**
 * Controls for one codec's parameters, built from its declared schema: the knob as a labelled
 * range input (the main trade-off, see knob-scale.ts), the remaining parameters in a lil-gui panel.
 */
import GUI from 'lil-gui';
import { defaultParams, type CodecDescription, type CodecParams } from '../codec/wasm-codec.ts';
import { SLIDER_STEPS, knobScale } from './knob-scale.ts';

export interface CodecControlElements {
  slider: HTMLInputElement;
  label: HTMLElement;
  value: HTMLOutputElement;
  help: HTMLElement;
  morePanel: HTMLElement;
}

export class CodecControls {
  private readonly params: CodecParams;
  private readonly gui: GUI | undefined;
  /** Moves the knob programmatically (a restored link), as if the user had dragged it. */
  readonly setKnob: (value: number) => void;
  readonly knobName: string;

  constructor(
    codec: CodecDescription,
    elements: CodecControlElements,
    onChange: (params: CodecParams) => void,
  ) {
    this.params = defaultParams(codec);
    const knob = codec.params.find((p) => p.name === codec.knob);
    if (knob === undefined || knob.kind !== 'number') {
      throw new Error(`codec ${codec.name}: knob "${codec.knob}" is not a number parameter`);
    }
    const { slider, label, value, help, morePanel } = elements;
    label.textContent = knob.name;
    help.textContent = knob.description;
    this.knobName = knob.name;
    const scale = knobScale(knob, codec.knobScale);
    slider.min = '0';
    slider.max = String(SLIDER_STEPS);
    slider.step = '1';
    slider.value = String(scale.toPosition(Number(knob.default)));
    const showValue = (v: number): void => {
      value.textContent = String(v);
      slider.setAttribute('aria-valuetext', `${knob.name} ${v}${scale.logarithmic ? ' (log scale)' : ''}`);
    };
    showValue(Number(knob.default));
    slider.disabled = false;
    slider.oninput = () => {
      const v = scale.toValue(Number(slider.value));
      this.params[knob.name] = v;
      showValue(v);
      onChange(this.current());
    };
    this.setKnob = (v) => {
      slider.value = String(scale.toPosition(v));
      this.params[knob.name] = scale.toValue(Number(slider.value));
      showValue(Number(this.params[knob.name]));
    };

    const others = codec.params.filter((p) => p.name !== codec.knob);
    if (others.length > 0) {
      const gui = (this.gui = new GUI({ container: morePanel, title: `More ${codec.name} parameters`, autoPlace: false }));
      for (const param of others) {
        const controller =
          param.kind === 'choice'
            ? gui.add(this.params, param.name, param.choices ?? [])
            : gui.add(this.params, param.name, param.min, param.max, param.step);
        controller.name(param.name).onChange(() => onChange(this.current()));
        controller.domElement.title = param.description;
      }
    }
  }

  /** The knob's value now. */
  get knobValue(): number {
    return Number(this.params[this.knobName]);
  }

  /** Removes the extra-parameter panel (before building controls for another codec). */
  dispose(): void {
    this.gui?.destroy();
  }

  current(): CodecParams {
    return { ...this.params };
  }
}

import { readFileSync, readdirSync } from 'node:fs';
import path from 'node:path';
import { describe, expect, it } from 'vitest';
import { codecList, initSync } from '../../wasm/pkg/mocap_codec.js';
import type { CodecDescription } from '../../web/src/codec/wasm-codec.ts';
import { protocolHash, validateProtocol, type Protocol } from '../../web/src/study/protocol.ts';
import { protocolSchema } from '../../web/src/study/protocol-schema.ts';
import type { StaircaseParams } from '../../web/src/study/staircase.ts';
import { codecParamsOf } from '../../web/src/study/stimulus-preparer.ts';
import { initialPlanState, nextTestTrial, nextTrainingTrial, type PlanState } from '../../web/src/study/trial-plan.ts';

const dir = path.resolve(__dirname, '../../study-protocols');
const read = (file: string) => JSON.parse(readFileSync(path.join(dir, file), 'utf8'));
const thesis = () => read('2afc-staircase-et.json');

function errorsOf(input: unknown): string[] {
  const result = validateProtocol(input);
  return result.ok ? [] : result.errors;
}

describe('protocol files', () => {
  const files = [
    ...readdirSync(dir).filter((f) => f.endsWith('.json') && f !== 'protocol.schema.json'),
    ...readdirSync(path.join(dir, 'test')).map((f) => `test/${f}`),
  ];

  it('includes the four thesis protocols and the limb-scaling variant of the 2AFC one', () => {
    expect(files).toEqual(expect.arrayContaining([
      '2afc-staircase-et.json', 'dscqs-spiht.json', 'rating-wavelet.json', 'crowd-distance.json', '2afc-staircase-et-limb-scaling.json',
    ]));
  });

  it.each(files)('%s is valid and its id matches its file name', (file) => {
    const raw = read(file);
    expect(errorsOf(raw)).toEqual([]);
    expect(path.basename(file, '.json')).toBe(raw.id);
  });

  it('the thesis 2AFC protocol says what chapter 5 says', () => {
    const result = validateProtocol(thesis());
    if (!result.ok) throw new Error(result.errors.join());
    const p = result.protocol.procedure.params as StaircaseParams;
    expect([p.startVal, p.stepSizes, p.nDown, p.nUp, p.thresholdReversals, p.stepType]).toEqual([0.024, [0.002], 2, 1, 3, 'lin']);
    expect(result.protocol.procedure.tracks).toHaveLength(5);
    expect(result.protocol.stimuli.knob).toBe('et');
    expect(result.protocol.stimuli.codec).toBe('primitives');
    // The thesis's two thresholds, pinned so a changed codec default cannot change the experiment.
    expect(result.protocol.stimuli.params).toEqual({ upper_ratio: 2, limb_scaling: 1 });
  });

  it('the knob and every codec param, fixed or a case\'s, are parameters the codec declares, within its range', () => {
    initSync({ module: readFileSync(path.resolve(__dirname, '../../wasm/pkg/mocap_codec_bg.wasm')) });
    const codecs = JSON.parse(codecList()) as CodecDescription[];
    for (const file of files) {
      const { stimuli, procedure } = read(file);
      const declared = codecs.find((c) => c.name === stimuli.codec)?.params;
      expect(declared, `${file}: no codec ${stimuli.codec}`).toBeDefined();
      expect(declared!.map((p) => p.name), `${file}: knob`).toContain(stimuli.knob);
      const cases: Array<{ params?: Record<string, unknown> }> = procedure.cases ?? [];
      for (const params of [stimuli.params, ...cases.map((c) => c.params)]) {
        for (const [name, value] of Object.entries(params ?? {})) {
          const spec = declared!.find((p) => p.name === name);
          expect(spec, `${file}: ${stimuli.codec} has no parameter ${name}`).toBeDefined();
          expect(typeof value, `${file}: ${name}`).toBe(spec!.kind === 'number' ? 'number' : 'string');
          if (spec!.kind === 'number') {
            expect(value as number, `${file}: ${name}`).toBeGreaterThanOrEqual(spec!.min);
            expect(value as number, `${file}: ${name}`).toBeLessThanOrEqual(spec!.max);
          } else {
            expect(spec!.choices, `${file}: ${name}`).toContain(value);
          }
        }
      }
    }
  });

  it('the DSCQS and rating protocols have the thesis case counts', () => {
    expect(read('dscqs-spiht.json').procedure.cases).toHaveLength(18);
    const rating = read('rating-wavelet.json').procedure;
    expect(rating.cases).toHaveLength(76);
    expect(rating.repeat).toHaveLength(8);
    expect(rating.params.scale.step).toBe(0.5);
    expect(read('crowd-distance.json').procedure.runs).toHaveLength(2);
  });

  it('protocol.schema.json is the schema the code validates with (regenerate: npm run simulate -- schema)', () => {
    expect(read('protocol.schema.json')).toEqual(protocolSchema());
  });
});

/** Dotted paths where two parsed JSON documents differ (a key on one side only counts too). */
function differingPaths(a: unknown, b: unknown, at = ''): string[] {
  const isObject = (v: unknown): v is Record<string, unknown> => v !== null && typeof v === 'object';
  if (!isObject(a) || !isObject(b) || Array.isArray(a) !== Array.isArray(b)) return Object.is(a, b) ? [] : [at];
  const keys = [...new Set([...Object.keys(a), ...Object.keys(b)])].sort();
  return keys.flatMap((key) => differingPaths(a[key], b[key], at === '' ? key : `${at}.${key}`));
}

function validated(file: string): Protocol {
  const result = validateProtocol(read(file));
  if (!result.ok) throw new Error(result.errors.join('\n'));
  return result.protocol;
}

describe('the limb-scaling variant of the thesis 2AFC protocol', () => {
  const variant = () => read('2afc-staircase-et-limb-scaling.json');

  it('validates', () => {
    expect(errorsOf(variant())).toEqual([]);
  });

  it('differs from the thesis protocol only in id, title, seed, description and limb_scaling', () => {
    expect(differingPaths(thesis(), variant())).toEqual(['description', 'id', 'seed', 'stimuli.params.limb_scaling', 'title']);
    expect(variant().stimuli.params).toEqual({ upper_ratio: 2, limb_scaling: 6 });
    expect(variant().description).toMatch(/ours, not the thesis/);
  });

  it('every trial the study prepares asks the codec for limb_scaling 6 at the trial\'s Et', () => {
    const protocol = validated('2afc-staircase-et-limb-scaling.json');
    const ctx = { protocol, participant: 'p01' };
    const start = initialPlanState(protocol);
    const catchSlot: PlanState = { ...start, trainingDone: 2, testDone: protocol.catchTrials!.everyTrials };
    const trials = [nextTrainingTrial(ctx, start)!, nextTestTrial(ctx, start)!, nextTestTrial(ctx, catchSlot)!];
    expect(trials.map((t) => t.block)).toEqual(['training', 'test', 'catch']);
    expect(trials.map((t) => codecParamsOf(t))).toEqual([
      { upper_ratio: 2, limb_scaling: 6, et: 0.05 },
      { upper_ratio: 2, limb_scaling: 6, et: 0.024 },
      { upper_ratio: 2, limb_scaling: 6, et: 0.06 },
    ]);
    expect(trials.map((t) => t.codec)).toEqual(['primitives', 'primitives', 'primitives']);
    // The thesis protocol, on the same trial, asks for the thesis rule.
    const thesisTrial = nextTestTrial({ protocol: validated('2afc-staircase-et.json'), participant: 'p01' }, start)!;
    expect(codecParamsOf(thesisTrial)).toEqual({ upper_ratio: 2, limb_scaling: 1, et: 0.024 });
  });
});

describe('validation messages name the field', () => {
  it('a wrong parameter type', () => {
    const raw = thesis();
    raw.procedure.params.nDown = 1.5;
    expect(errorsOf(raw)).toContain('procedure.params.nDown: must be integer');
  });

  it('a missing required field and an unknown one', () => {
    const raw = thesis();
    delete raw.consent.acceptLabel;
    raw.presentation.colour = 'red';
    const errors = errorsOf(raw);
    expect(errors).toContain('consent: missing required field "acceptLabel"');
    expect(errors).toContain('presentation: unknown field "colour"');
  });

  it('an unknown procedure type lists the known ones', () => {
    const raw = thesis();
    raw.procedure.type = 'bisection';
    expect(errorsOf(raw).join('\n')).toMatch(/procedure\.type: must be one of "staircase", "quest-plus", "dscqs", "rating"/);
  });

  it('procedure-specific parameters are checked with that procedure\'s schema', () => {
    const raw = read('dscqs-spiht.json');
    raw.procedure.params.stepSizes = [1];
    expect(errorsOf(raw)).toContain('procedure.params: unknown field "stepSizes"');
  });

  it('cross references', () => {
    const raw = thesis();
    raw.procedure.tracks[2].clip = 'jog';
    raw.procedure.params.minVal = 1;
    const errors = errorsOf(raw);
    expect(errors).toContain('procedure.tracks.2.clip: no clip "jog" in stimuli.clips');
    expect(errors).toContain('procedure.params.minVal: must not exceed maxVal');
  });

  it('fills declared defaults', () => {
    const result = validateProtocol(read('test/2afc-fast.json'));
    if (!result.ok) throw new Error(result.errors.join());
    const p = result.protocol.procedure.params as StaircaseParams;
    expect([p.stepType, p.harder, p.stopRule, p.stopTrials]).toEqual(['lin', 'down', 'any', 0]);
  });
});

describe('protocol hash', () => {
  it('ignores key order and formatting but not content', async () => {
    const raw = thesis();
    const reordered = Object.fromEntries(Object.entries(raw).reverse());
    const a = await protocolHash(raw);
    expect(a).toMatch(/^[0-9a-f]{64}$/);
    expect(await protocolHash(reordered)).toBe(a);
    raw.procedure.params.startVal = 0.026;
    expect(await protocolHash(raw)).not.toBe(a);
  });
});

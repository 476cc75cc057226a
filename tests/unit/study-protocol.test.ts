import { readFileSync, readdirSync } from 'node:fs';
import path from 'node:path';
import { describe, expect, it } from 'vitest';
import { protocolHash, validateProtocol } from '../../web/src/study/protocol.ts';
import { protocolSchema } from '../../web/src/study/protocol-schema.ts';
import type { StaircaseParams } from '../../web/src/study/staircase.ts';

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

  it('includes the four thesis protocols', () => {
    expect(files).toEqual(expect.arrayContaining(['2afc-staircase-et.json', 'dscqs-spiht.json', 'rating-wavelet.json', 'crowd-distance.json']));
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

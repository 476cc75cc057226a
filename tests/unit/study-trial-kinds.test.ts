/**
 * The trial-kind registry: every shipped protocol is run by exactly one kind, and each kind's
 * score columns come in the record's column order (the stored JSON and the exports keep their
 * byte layout only while they do).
 */
import { readdirSync, readFileSync } from 'node:fs';
import path from 'node:path';
import { describe, expect, it } from 'vitest';
import { validateProtocol, type Protocol } from '../../web/src/study/protocol.ts';
import { RESULT_COLUMNS } from '../../web/src/study/record-schema.ts';
import { kindOf, scoreAnswer, type TrialResponse } from '../../web/src/study/trial-kinds/index.ts';
import { nextTestTrial, initialPlanState } from '../../web/src/study/trial-plan.ts';

const dir = path.resolve(__dirname, '../../study-protocols');
function load(file: string): Protocol {
  const result = validateProtocol(JSON.parse(readFileSync(path.join(dir, file), 'utf8')));
  if (!result.ok) throw new Error(result.errors.join());
  return result.protocol;
}

const expected: Record<string, string> = {
  '2afc-staircase-et.json': '2afc',
  '2afc-staircase-et-limb-scaling.json': '2afc',
  '2afc-staircase-et-vs-limb-scaling.json': '2afc',
  'dscqs-spiht.json': 'dscqs',
  'dscqs-bounded-weighting.json': 'dscqs',
  'rating-wavelet.json': 'rating',
  'crowd-distance.json': 'crowd',
};

describe('trial kinds', () => {
  it('runs each shipped protocol with one kind', () => {
    const files = readdirSync(dir).filter((f) => f.endsWith('.json') && f !== 'protocol.schema.json');
    expect(files.sort()).toEqual(Object.keys(expected).sort());
    for (const file of files) expect(kindOf(load(file)), file).toBe(expected[file]);
  });

  it('refuses a protocol no kind runs', () => {
    const protocol = load('2afc-staircase-et.json');
    expect(() => kindOf({ ...protocol, procedure: { ...protocol.procedure, type: 'no-such' as never } })).toThrow(/no trial kind runs procedure "no-such"/);
  });

  it('scores into the record columns, in the record column order', () => {
    const answers: Record<string, TrialResponse> = {
      '2afc-staircase-et.json': { kind: '2afc', choice: 'left' },
      'dscqs-spiht.json': { kind: 'dscqs', a: 4, b: 2 },
      'rating-wavelet.json': { kind: 'rating', score: 3.5 },
      'crowd-distance.json': { kind: 'crowd', score: 2 },
    };
    for (const [file, response] of Object.entries(answers)) {
      const protocol = load(file);
      const trial = nextTestTrial({ protocol, participant: 'p' }, initialPlanState(protocol))!;
      const columns = Object.keys(scoreAnswer(trial, response));
      const start = RESULT_COLUMNS.indexOf('response');
      expect(columns, file).toEqual(RESULT_COLUMNS.slice(start, start + columns.length));
    }
  });
});

/**
 * Rate–distortion sweep: every codec on the loaded clip at evenly spaced knob positions
 * (the slider's own scale, so log knobs are sampled per decade). Runs one `measure` request
 * at a time, so live tuning requests interleave with it, and stops when the signal aborts.
 */
import type { CodecClient } from '../codec/codec-client.ts';
import type { CodecDescription, CodecParams, EvaluationReport } from '../codec/wasm-codec.ts';
import { defaultParams } from '../codec/wasm-codec.ts';
import { SLIDER_STEPS, knobScale } from './knob-scale.ts';

export interface SweepPoint {
  knob: number;
  cr: number;
  kbps: number;
  errMeanCm: number;
  errMaxCm: number;
}

export interface CodecSweep {
  codec: string;
  knob: string;
  points: SweepPoint[];
  /** Why the codec could not be swept (e.g. it needs a database that is not loaded). */
  problem?: string;
}

export const SWEEP_POINTS_PER_CODEC = 8;

/** Knob values at evenly spaced slider positions, ends included. */
export function sweepKnobValues(codec: CodecDescription, points = SWEEP_POINTS_PER_CODEC): number[] {
  const knob = codec.params.find((p) => p.name === codec.knob);
  if (knob?.kind !== 'number') return [];
  const scale = knobScale(knob, codec.knobScale);
  const values = Array.from({ length: points }, (_, i) => scale.toValue(Math.round((i / (points - 1)) * SLIDER_STEPS)));
  return [...new Set(values)];
}

export async function runSweep(
  client: CodecClient,
  clipKey: string,
  codecs: readonly CodecDescription[],
  onProgress: (done: number, total: number, partial: CodecSweep[]) => void,
  signal: AbortSignal,
): Promise<CodecSweep[]> {
  const plan = codecs.map((codec) => ({ codec, values: sweepKnobValues(codec) }));
  const total = plan.reduce((n, p) => n + p.values.length, 0);
  const results: CodecSweep[] = [];
  let done = 0;
  for (const { codec, values } of plan) {
    const sweep: CodecSweep = { codec: codec.name, knob: codec.knob, points: [] };
    results.push(sweep);
    for (const value of values) {
      if (signal.aborted) return results;
      const params: CodecParams = { ...defaultParams(codec), [codec.knob]: value };
      try {
        const report = await client.call({ kind: 'measure', clipKey, codec: codec.name, params });
        sweep.points.push(pointOf(value, report));
      } catch (error) {
        sweep.problem = error instanceof Error ? error.message : String(error);
        done += values.length - sweep.points.length - 1;
        break;
      } finally {
        done++;
        onProgress(done, total, results);
      }
    }
  }
  return results;
}

function pointOf(knob: number, report: EvaluationReport): SweepPoint {
  return { knob, cr: report.cr, kbps: report.kbps, errMeanCm: report.pos_err_mean_cm, errMaxCm: report.pos_err_max_cm };
}

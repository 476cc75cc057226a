/**
 * Every (codec, knob) → figures pair measured on the loaded clip, from sweeps and from live
 * tuning alike, so the R–D plots fill in while the user drags the knob.
 */
import type { EvaluationReport } from '../codec/wasm-codec.ts';
import type { CodecSweep, SweepPoint } from './rd-sweep.ts';

export class MeasuredPoints {
  private readonly byCodec = new Map<string, { knob: string; points: Map<number, SweepPoint> }>();

  clear(): void {
    this.byCodec.clear();
  }

  add(codec: string, knob: string, point: SweepPoint): void {
    let entry = this.byCodec.get(codec);
    if (entry === undefined) this.byCodec.set(codec, (entry = { knob, points: new Map() }));
    entry.points.set(point.knob, point);
  }

  addReport(codec: string, knob: string, knobValue: number, report: EvaluationReport): void {
    this.add(codec, knob, {
      knob: knobValue,
      cr: report.cr,
      kbps: report.kbps,
      errMeanCm: report.pos_err_mean_cm,
      errMaxCm: report.pos_err_max_cm,
    });
  }

  addSweeps(sweeps: readonly CodecSweep[]): void {
    for (const sweep of sweeps) for (const point of sweep.points) this.add(sweep.codec, sweep.knob, point);
  }

  sweep(codec: string): CodecSweep | undefined {
    const entry = this.byCodec.get(codec);
    return entry && { codec, knob: entry.knob, points: [...entry.points.values()] };
  }

  all(): CodecSweep[] {
    return [...this.byCodec.keys()].map((codec) => this.sweep(codec)!);
  }
}

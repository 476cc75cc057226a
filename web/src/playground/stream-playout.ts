/**
 * The receiving end of the streaming view: decoded segments joined into one motion, with a
 * segment that was lost or late concealed by holding the last pose shown (the rest pose, all
 * channels zero, before anything has arrived), and the error of each segment's frames. Pure.
 */

export interface SegmentSpan {
  firstFrame: number;
  frameCount: number;
}

/**
 * `frames × channels` samples, row-major: each decoded segment in place, each missing one
 * (`undefined`) filled with the frame before it.
 */
export function playoutSamples(
  spans: readonly SegmentSpan[],
  decoded: readonly (Float32Array | undefined)[],
  channels: number,
  frameCount: number,
): Float32Array {
  const out = new Float32Array(frameCount * channels);
  spans.forEach((span, k) => {
    const start = span.firstFrame * channels;
    const samples = decoded[k];
    if (samples !== undefined) {
      out.set(samples.subarray(0, span.frameCount * channels), start);
      return;
    }
    if (span.firstFrame === 0) return; // nothing shown yet: the rest pose
    const held = out.subarray(start - channels, start);
    for (let f = 0; f < span.frameCount; f++) out.set(held, start + f * channels);
  });
  return out;
}

/** Mean joint-position error (cm) over each segment's frames; positions are `frames × joints × 3`. */
export function segmentErrorsCm(
  original: Float32Array,
  played: Float32Array,
  jointCount: number,
  spans: readonly SegmentSpan[],
): number[] {
  return spans.map(({ firstFrame, frameCount }) => {
    let sum = 0;
    const end = (firstFrame + frameCount) * jointCount * 3;
    for (let i = firstFrame * jointCount * 3; i < end; i += 3) {
      sum += Math.hypot(original[i] - played[i], original[i + 1] - played[i + 1], original[i + 2] - played[i + 2]);
    }
    return frameCount > 0 ? sum / (frameCount * jointCount) : 0;
  });
}

/**
 * The streaming view's link model and receiver: delivery times at N kbit/s, seeded loss,
 * packets cut to the link budget, deadlines, and concealment by holding the last pose.
 */
import { describe, expect, it } from 'vitest';
import { countByStatus, simulateLink, usableKbps, type LinkSettings, type Packet } from '../../web/src/playground/link-simulation.ts';
import { playoutSamples, segmentErrorsCm } from '../../web/src/playground/stream-playout.ts';

const FPS = 120;
/** One-second segments of `bytes` each. */
function packets(count: number, bytes: number | ((i: number) => number)): Packet[] {
  return Array.from({ length: count }, (_, i) => ({ firstFrame: i * FPS, frameCount: FPS, bytes: typeof bytes === 'number' ? bytes : bytes(i) }));
}
function link(overrides: Partial<LinkSettings>): LinkSettings {
  return { kbps: 8, lossPercent: 0, latencyMs: 50, jitterMs: 0, startupMs: 1100, seed: 1, mode: 'whole', minCutBytes: 0, ...overrides };
}

describe('simulateLink', () => {
  it('sends packets back to back at N kbit/s and delivers them after the latency', () => {
    // 1000 bytes at 8 kbit/s = 8000 bits at 8 bits/ms = 1000 ms each.
    const outcomes = simulateLink(packets(5, 1000), FPS, link({}));
    outcomes.forEach((o, i) => {
      expect(o.sendStartMs).toBeCloseTo(i * 1000, 9);
      expect(o.sendEndMs).toBeCloseTo((i + 1) * 1000, 9);
      expect(o.arrivalMs).toBeCloseTo((i + 1) * 1000 + 50, 9);
      expect(o.deadlineMs).toBeCloseTo(1100 + i * 1000, 9);
      expect(o.status).toBe('delivered');
    });
    // 60 ms less start-up and every packet misses its deadline by 10 ms.
    expect(simulateLink(packets(5, 1000), FPS, link({ startupMs: 1040 })).map((o) => o.status)).toEqual(Array(5).fill('late'));
  });

  it('whole packets on a slow link fall further behind, packet after packet', () => {
    const outcomes = simulateLink(packets(6, 1500), FPS, link({ startupMs: 2100 }));
    const slack = outcomes.map((o) => o.deadlineMs - o.arrivalMs!);
    for (let i = 1; i < slack.length; i++) expect(slack[i]).toBeCloseTo(slack[i - 1] - 500, 9);
    expect(outcomes.map((o) => o.status)).toEqual(['delivered', 'delivered', 'late', 'late', 'late', 'late']);
  });

  it('loses the same packets for the same seed, about lossPercent of them, in both modes', () => {
    const many = packets(4000, 100);
    const settings = link({ kbps: 1000, lossPercent: 20, seed: 42 });
    const a = simulateLink(many, FPS, settings);
    expect(simulateLink(many, FPS, settings)).toEqual(a);
    const lost = a.filter((o) => o.status === 'lost').length;
    expect(lost / many.length).toBeGreaterThan(0.18);
    expect(lost / many.length).toBeLessThan(0.22);
    const other = simulateLink(many, FPS, { ...settings, seed: 43 });
    expect(other.map((o) => o.status)).not.toEqual(a.map((o) => o.status));
    const fit = simulateLink(many, FPS, { ...settings, mode: 'fit' });
    expect(fit.map((o) => o.status === 'lost')).toEqual(a.map((o) => o.status === 'lost'));
    expect(countByStatus(simulateLink(many.slice(0, 50), FPS, { ...settings, lossPercent: 0 })).lost).toBe(0);
    expect(countByStatus(simulateLink(many.slice(0, 50), FPS, { ...settings, lossPercent: 100 })).lost).toBe(50);
    // A lost packet still took its time on the link.
    expect(a[1].sendStartMs).toBeCloseTo(a[0].sendEndMs, 9);
  });

  it('cuts packets to the bytes that arrive by the deadline, never more than the link carries', () => {
    const sizes = (i: number) => 1500 + 400 * (i % 3);
    const settings = link({ kbps: 6, mode: 'fit', startupMs: 800 });
    const outcomes = simulateLink(packets(8, sizes), FPS, settings);
    let sentBits = 0;
    outcomes.forEach((o, i) => {
      expect(o.status).not.toBe('late');
      expect(o.sentBytes).toBeLessThanOrEqual(o.fullBytes);
      expect(o.arrivalMs!).toBeLessThanOrEqual(o.deadlineMs + 1e-9);
      // What left the sender by the end of this packet fits the link rate (bits per ms).
      sentBits += o.sentBytes * 8;
      expect(sentBits).toBeLessThanOrEqual(o.sendEndMs * settings.kbps + 1e-6);
      if (i > 0) expect(o.sendStartMs).toBeCloseTo(outcomes[i - 1].sendEndMs, 9);
    });
    // Steady state: each packet gets one segment's worth of the link, 6 kbit/s × 1 s = 750 bytes.
    for (const o of outcomes.slice(1)) expect(o.sentBytes).toBeGreaterThanOrEqual(749);
    for (const o of outcomes.slice(1)) expect(o.sentBytes).toBeLessThanOrEqual(750);
    expect(countByStatus(outcomes).truncated).toBe(8);
    // A generous link sends everything whole.
    expect(countByStatus(simulateLink(packets(8, sizes), FPS, { ...settings, kbps: 64 })).delivered).toBe(8);
    // And the usable rate follows the link: 750 bytes per second = 6 kbit/s.
    expect(usableKbps(outcomes.slice(1), 7)).toBeCloseTo(6, 1);
  });

  it('skips a packet the link cannot carry above minCutBytes, leaving its time to the next', () => {
    // Deadline 0 + latency 50: the first packet cannot arrive in time at all.
    const outcomes = simulateLink(packets(3, 2000), FPS, link({ mode: 'fit', startupMs: 0, minCutBytes: 200 }));
    expect(outcomes[0]).toMatchObject({ status: 'late', sentBytes: 0, arrivalMs: undefined, sendEndMs: 0 });
    // The second gets the first second minus the latency: 950 ms × 8 bits/ms = 950 bytes.
    expect(outcomes[1]).toMatchObject({ status: 'truncated', sentBytes: 950 });
  });

  it('sends a packet it cannot cut (not embedded) whole when it arrives in time, else not at all', () => {
    // 1500-byte packets over 1000 bytes of link a second: two of every three go whole, each
    // skipped one leaving its time to the next two.
    const settings = link({ mode: 'fit', startupMs: 1100, minCutBytes: 0 });
    const outcomes = simulateLink(packets(6, 1500), FPS, settings, false);
    expect(outcomes.map((o) => o.status)).toEqual(['late', 'delivered', 'delivered', 'late', 'delivered', 'delivered']);
    for (const o of outcomes) expect(o.sentBytes === 0 || o.sentBytes === o.fullBytes).toBe(true);
    for (const o of outcomes.filter((o) => o.status === 'delivered')) expect(o.arrivalMs!).toBeLessThanOrEqual(o.deadlineMs);
    // The same packets cut instead: every one on time, none whole.
    expect(countByStatus(simulateLink(packets(6, 1500), FPS, settings)).truncated).toBe(6);
  });

  it('jitter makes whole packets late at random (the same for a seed); the fit sender leaves room for it', () => {
    // At 8 kbit/s a 1000-byte packet takes its segment's second and arrives 150 ms before its
    // deadline, plus up to 300 ms of jitter: late about half the time.
    const whole = link({ startupMs: 1200, jitterMs: 300, seed: 7 });
    const outcomes = simulateLink(packets(40, 1000), FPS, whole);
    const late = countByStatus(outcomes).late;
    expect(late).toBeGreaterThan(5);
    expect(late).toBeLessThan(35);
    expect(simulateLink(packets(40, 1000), FPS, whole)).toEqual(outcomes);
    for (const o of outcomes) expect(o.status === 'late').toBe(o.arrivalMs! > o.deadlineMs);

    const fit = simulateLink(packets(40, 2000), FPS, { ...whole, mode: 'fit' });
    expect(countByStatus(fit).late).toBe(0);
    for (const o of fit) expect(o.arrivalMs!).toBeLessThanOrEqual(o.deadlineMs);
    // The margin delays the first packet, not the rate: later packets still get 1 s of link.
    for (const o of fit.slice(1)) expect(o.sentBytes).toBeGreaterThanOrEqual(999);
  });
});

describe('playoutSamples', () => {
  const spans = [
    { firstFrame: 0, frameCount: 2 },
    { firstFrame: 2, frameCount: 3 },
    { firstFrame: 5, frameCount: 2 },
  ];
  it('puts decoded segments in place and holds the last pose over a missing one', () => {
    const out = playoutSamples(spans, [Float32Array.of(1, 10, 2, 20), undefined, Float32Array.of(5, 50, 6, 60)], 2, 7);
    expect(Array.from(out)).toEqual([1, 10, 2, 20, 2, 20, 2, 20, 2, 20, 5, 50, 6, 60]);
  });
  it('shows the rest pose until the first segment arrives, then holds across several gaps', () => {
    const out = playoutSamples(spans, [undefined, Float32Array.of(3, 30, 4, 40, 7, 70), undefined], 2, 7);
    expect(Array.from(out)).toEqual([0, 0, 0, 0, 3, 30, 4, 40, 7, 70, 7, 70, 7, 70]);
  });
});

describe('segmentErrorsCm', () => {
  it('is the mean joint distance over each segment', () => {
    // Two joints, three frames; the second segment (frames 1–2) is 3-4-5 off on one joint.
    const original = new Float32Array(3 * 2 * 3);
    const played = original.slice();
    played.set([3, 4, 0], 1 * 6);
    played.set([3, 4, 0], 2 * 6 + 3);
    const errors = segmentErrorsCm(original, played, 2, [
      { firstFrame: 0, frameCount: 1 },
      { firstFrame: 1, frameCount: 2 },
    ]);
    expect(errors[0]).toBe(0);
    expect(errors[1]).toBeCloseTo(10 / 4, 9);
  });
});

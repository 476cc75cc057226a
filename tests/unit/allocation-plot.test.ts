/**
 * The playground's SPIHT allocation plot data on the real WASM build and a real clip: bars per
 * joint and per channel add up to the spent bits the codec reads back from the stream.
 */
import { readFileSync } from 'node:fs';
import path from 'node:path';
import { beforeAll, describe, expect, it } from 'vitest';
import * as wasm from '../../wasm/pkg/mocap_codec.js';
import type { BitAllocation } from '../../web/src/codec/codec-protocol.ts';
import { BODY_PARTS, allocationBars, allocationSummary } from '../../web/src/playground/allocation-plot.ts';
import { hasMocapData, mocapFile, repoRoot } from '../data-dir.ts';

const sum = (values: number[]): number => values.reduce((a, b) => a + b, 0);

beforeAll(() => {
  wasm.initSync({ module: readFileSync(path.join(repoRoot, 'wasm', 'pkg', 'mocap_codec_bg.wasm')) });
});

describe.skipIf(!hasMocapData)('SPIHT allocation on 02_01', () => {
  let clip: wasm.Clip;
  beforeAll(() => {
    const asf = readFileSync(mocapFile('asf-amc/02/02.asf'), 'utf8');
    clip = wasm.Clip.fromAsfAmc('02_01', asf, readFileSync(mocapFile('asf-amc/02/02_01.amc'), 'utf8'), 120);
  });

  it('draws every spent bit once, per joint and per channel, as kbit/s of motion', () => {
    const stream = wasm.encodeClip(clip, 'spiht', JSON.stringify({ cr: 40 }));
    const allocation = JSON.parse(wasm.spihtBitAllocation(stream)) as BitAllocation;
    const seconds = clip.frameCount / clip.frameRate;
    const channelBits = sum(allocation.channels.map((c) => c.bits));
    expect(channelBits + allocation.side_bits + allocation.unused_bits).toBe(allocation.payload_bytes * 8);
    expect(allocation.stream_bytes).toBe(stream.length);
    const joints = allocationBars(allocation, 'joint');
    const channels = allocationBars(allocation, 'channel');
    expect(channels.labels).toHaveLength(clip.channelCount);
    expect(sum(joints.kbps)).toBeCloseTo(channelBits / seconds / 1000, 9);
    expect(sum(channels.kbps)).toBeCloseTo(sum(joints.kbps), 9);
    // A channel bar carries its joint's body part; legs out-spend head at the default scores.
    const femur = joints.labels.indexOf('lfemur');
    expect(joints.parts[femur]).toBe('legs');
    expect(channels.parts[channels.labels.indexOf('lfemur rx')]).toBe('legs');
    expect(new Set(joints.parts)).toEqual(new Set(BODY_PARTS));
    const partKbps = (part: string) => sum(joints.kbps.filter((_, i) => joints.parts[i] === part));
    expect(partKbps('legs')).toBeGreaterThan(partKbps('head'));
    const summary = allocationSummary(allocation);
    expect(summary).toContain(`${Math.round(channelBits / 8).toLocaleString('en')} B on channels`);
    expect(summary).toContain(`${(stream.length - allocation.payload_bytes).toLocaleString('en')} B container`);
    const wavelet = wasm.encodeClip(clip, 'wavelet', '{}');
    expect(() => wasm.spihtBitAllocation(wavelet)).toThrow(/spiht/);
  });
});

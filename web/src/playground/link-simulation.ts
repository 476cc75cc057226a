/**
 * A simulated link for the streaming view: a stream's segments are packets sent back to back
 * over a link of N kbit/s (1 kbit/s = 1 bit per ms). Each packet must arrive by its playout
 * deadline, the moment its first frame is due on screen (`startupMs` after the transfer starts,
 * plus the frame's time). Packets are lost at random (seeded), and arrive `latencyMs` plus a
 * random jitter after their last bit leaves the sender.
 *
 * Two senders: `whole` sends every packet in full, so on a slow link one late packet makes the
 * next ones late too; `fit` sends only what arrives by the packet's deadline even with the
 * worst jitter. Packets of an embedded stream (`cuttable`) it cuts to those bytes, skipping a
 * packet that would keep fewer than `minCutBytes`; other packets it sends whole or skips, so a
 * packet that cannot make it leaves its time to the next. Pure: no DOM, no codec.
 */
import { mulberry32 } from '../study/random.ts';

export type SenderMode = 'whole' | 'fit';

export interface LinkSettings {
  kbps: number;
  lossPercent: number;
  /** One-way delay every packet sees, ms. */
  latencyMs: number;
  /** Extra delay per packet, uniform in [0, jitterMs), ms. */
  jitterMs: number;
  /** Playout starts this long after the first bit is sent, ms. */
  startupMs: number;
  seed: number;
  mode: SenderMode;
  /** `fit`: a packet cut below this is not worth sending (the segment is concealed instead). */
  minCutBytes: number;
}

export interface Packet {
  firstFrame: number;
  frameCount: number;
  bytes: number;
}

/**
 * `delivered`: whole and on time · `truncated`: cut by the sender, on time · `late`: arrived
 * after its deadline, or skipped by the `fit` sender because it could not make it · `lost`.
 */
export type PacketStatus = 'delivered' | 'truncated' | 'late' | 'lost';

export interface PacketOutcome {
  status: PacketStatus;
  /** Bytes put on the link (0 for a packet the sender skipped). */
  sentBytes: number;
  fullBytes: number;
  sendStartMs: number;
  sendEndMs: number;
  /** Undefined when lost or never sent. */
  arrivalMs: number | undefined;
  deadlineMs: number;
}

/** Whether the receiver decodes this packet (on time and not lost). */
export function isUsable(outcome: PacketOutcome): boolean {
  return outcome.status === 'delivered' || outcome.status === 'truncated';
}

export function simulateLink(packets: readonly Packet[], fps: number, settings: LinkSettings, cuttable = true): PacketOutcome[] {
  const bitsPerMs = Math.max(settings.kbps, 1e-6);
  const random = mulberry32(settings.seed);
  let linkFreeMs = 0;
  return packets.map((packet) => {
    // Two draws per packet whatever happens, so one seed loses the same packets in both modes.
    const lost = random() * 100 < settings.lossPercent;
    const jitterMs = random() * Math.max(settings.jitterMs, 0);
    const deadlineMs = settings.startupMs + (packet.firstFrame / fps) * 1000;
    const sendStartMs = linkFreeMs;
    let sentBytes = packet.bytes;
    if (settings.mode === 'fit') {
      const marginMs = settings.latencyMs + Math.max(settings.jitterMs, 0);
      const budget = Math.floor(((deadlineMs - marginMs - sendStartMs) * bitsPerMs) / 8);
      sentBytes = budget >= packet.bytes ? packet.bytes : cuttable ? Math.max(budget, 0) : 0;
    }
    const skipped = sentBytes < Math.min(settings.minCutBytes, packet.bytes) || (sentBytes === 0 && packet.bytes > 0);
    if (skipped) sentBytes = 0;
    const sendEndMs = sendStartMs + (sentBytes * 8) / bitsPerMs;
    linkFreeMs = sendEndMs;
    const base = { sentBytes, fullBytes: packet.bytes, sendStartMs, sendEndMs, deadlineMs };
    if (skipped) return { ...base, status: 'late', arrivalMs: undefined };
    if (lost) return { ...base, status: 'lost', arrivalMs: undefined };
    const arrivalMs = sendEndMs + settings.latencyMs + jitterMs;
    const status: PacketStatus = arrivalMs > deadlineMs ? 'late' : sentBytes < packet.bytes ? 'truncated' : 'delivered';
    return { ...base, status, arrivalMs };
  });
}

/** Bytes the receiver could use (on-time packets), as kbit/s over the clip's duration. */
export function usableKbps(outcomes: readonly PacketOutcome[], durationS: number): number {
  const bytes = outcomes.filter(isUsable).reduce((sum, o) => sum + o.sentBytes, 0);
  return durationS > 0 ? (bytes * 8) / 1000 / durationS : 0;
}

export function countByStatus(outcomes: readonly PacketOutcome[]): Record<PacketStatus, number> {
  const counts: Record<PacketStatus, number> = { delivered: 0, truncated: 0, late: 0, lost: 0 };
  for (const outcome of outcomes) counts[outcome.status]++;
  return counts;
}

/**
 * Just enough RFC 6455 for the JATOS double's batch channel, without a dependency: text
 * frames, close, ping/pong; unfragmented messages only (jatos.js and the double send small
 * JSON). `acceptWebSocket` answers an HTTP upgrade on the double's server; `NodeWebSocket`
 * is the browser's `WebSocket` for jatos.js run in a Node `vm` context (Node 20 has none).
 */
import { createHash, randomBytes } from 'node:crypto';
import type { IncomingMessage } from 'node:http';
import { request } from 'node:http';
import type { Duplex } from 'node:stream';

const GUID = '258EAFA5-E914-47DA-95CA-C5AB0DC85B11';
const TEXT = 0x1;
const CLOSE = 0x8;
const PING = 0x9;
const PONG = 0xa;

const acceptKey = (key: string) => createHash('sha1').update(key + GUID).digest('base64');

/** One end of a connection: clients mask what they send, servers do not (RFC 6455 5.1). */
export class WebSocketPeer {
  private buffered = Buffer.alloc(0);
  private closed = false;
  onText: (text: string) => void = () => {};
  onClose: () => void = () => {};

  constructor(private readonly socket: Duplex, private readonly masking: boolean) {
    socket.on('data', (chunk: Buffer) => {
      this.buffered = Buffer.concat([this.buffered, chunk]);
      this.drain();
    });
    socket.on('close', () => this.ended());
    socket.on('error', () => this.ended());
  }

  send(text: string): void {
    this.frame(TEXT, Buffer.from(text, 'utf8'));
  }

  close(): void {
    if (this.closed) return;
    this.frame(CLOSE, Buffer.alloc(0));
    this.socket.end();
    this.ended();
  }

  private ended(): void {
    if (this.closed) return;
    this.closed = true;
    this.onClose();
  }

  private frame(opcode: number, payload: Buffer): void {
    if (this.closed || this.socket.destroyed) return;
    const length = payload.length;
    const head = length < 126 ? Buffer.from([0x80 | opcode, length]) : length < 65536 ? Buffer.alloc(4) : Buffer.alloc(10);
    if (length >= 126 && length < 65536) {
      head[0] = 0x80 | opcode;
      head[1] = 126;
      head.writeUInt16BE(length, 2);
    } else if (length >= 65536) {
      head[0] = 0x80 | opcode;
      head[1] = 127;
      head.writeBigUInt64BE(BigInt(length), 2);
    }
    if (!this.masking) return void this.socket.write(Buffer.concat([head, payload]));
    head[1] |= 0x80;
    const mask = randomBytes(4);
    const masked = Buffer.from(payload.map((byte, i) => byte ^ mask[i % 4]));
    this.socket.write(Buffer.concat([head, mask, masked]));
  }

  private drain(): void {
    for (;;) {
      const b = this.buffered;
      if (b.length < 2) return;
      const opcode = b[0] & 0x0f;
      const masked = (b[1] & 0x80) !== 0;
      let length = b[1] & 0x7f;
      let offset = 2;
      if (length === 126) {
        if (b.length < 4) return;
        length = b.readUInt16BE(2);
        offset = 4;
      } else if (length === 127) {
        if (b.length < 10) return;
        length = Number(b.readBigUInt64BE(2));
        offset = 10;
      }
      const maskAt = offset;
      if (masked) offset += 4;
      if (b.length < offset + length) return;
      const payload = Buffer.from(b.subarray(offset, offset + length));
      if (masked) for (let i = 0; i < payload.length; i++) payload[i] ^= b[maskAt + (i % 4)];
      this.buffered = b.subarray(offset + length);
      if (opcode === TEXT) this.onText(payload.toString('utf8'));
      else if (opcode === PING) this.frame(PONG, payload);
      else if (opcode === CLOSE) return this.close();
    }
  }
}

/** Completes the opening handshake of an `upgrade` request; null when it is not a WebSocket one. */
export function acceptWebSocket(req: IncomingMessage, socket: Duplex): WebSocketPeer | null {
  const key = req.headers['sec-websocket-key'];
  if (typeof key !== 'string' || req.headers.upgrade?.toLowerCase() !== 'websocket') return null;
  socket.write(`HTTP/1.1 101 Switching Protocols\r\nUpgrade: websocket\r\nConnection: Upgrade\r\nSec-WebSocket-Accept: ${acceptKey(key)}\r\n\r\n`);
  return new WebSocketPeer(socket, false);
}

/** The browser `WebSocket` surface jatos.js uses: readyState and its constants, on* handlers, send, close. */
export class NodeWebSocket {
  static readonly CONNECTING = 0;
  static readonly OPEN = 1;
  static readonly CLOSING = 2;
  static readonly CLOSED = 3;
  readonly CONNECTING = 0;
  readonly OPEN = 1;
  readonly CLOSING = 2;
  readonly CLOSED = 3;
  readyState = 0;
  onopen: (() => void) | null = null;
  onmessage: ((event: { data: string }) => void) | null = null;
  onclose: (() => void) | null = null;
  onerror: (() => void) | null = null;
  private peer: WebSocketPeer | null = null;

  constructor(url: string) {
    const key = randomBytes(16).toString('base64');
    const http = new URL(url.replace(/^ws/, 'http'));
    const req = request(http, { headers: { Connection: 'Upgrade', Upgrade: 'websocket', 'Sec-WebSocket-Key': key, 'Sec-WebSocket-Version': '13' } });
    req.on('upgrade', (res, socket) => {
      if (res.headers['sec-websocket-accept'] !== acceptKey(key)) return this.fail(socket);
      this.peer = new WebSocketPeer(socket, true);
      this.peer.onText = (data) => this.onmessage?.({ data });
      this.peer.onClose = () => {
        this.readyState = 3;
        this.onclose?.();
      };
      this.readyState = 1;
      this.onopen?.();
    });
    req.on('response', (res) => this.fail(res.socket));
    req.on('error', () => this.fail(null));
    req.end();
  }

  send(text: string): void {
    if (this.readyState !== 1) throw new Error('WebSocket is not open');
    this.peer!.send(text);
  }

  close(): void {
    if (this.readyState >= 2) return;
    this.readyState = 2;
    this.peer?.close();
  }

  private fail(socket: Duplex | null): void {
    socket?.destroy();
    this.readyState = 3;
    this.onerror?.();
    this.onclose?.();
  }
}

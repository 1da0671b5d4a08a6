// Live stream client: the WebSocket /api/v1/stream (docs/api.md, "Live stream") with automatic
// reconnection (exponential backoff 0.5 s .. 5 s, reset once data flows again) and a silence
// watchdog: a socket that stays open but brings nothing (Wi-Fi gone without a TCP close) is
// closed and reopened. Reports its state ("connected" | "disconnected") and every message.

import { streamUrl } from './api.js';

const MIN_DELAY_S = 0.5;
const MAX_DELAY_S = 5;

export class Stream {
  /**
   * handlers: {onMessage(msg), onState({state, attempt, retryAt, reason})}.
   */
  constructor(handlers) {
    this.handlers = handlers;
    this.socket = null;
    this.state = 'disconnected';
    this.attempt = 0;
    this.delayS = MIN_DELAY_S;
    this.retryTimer = null;
    this.watchdogTimer = null;
    this.lastMessageMs = 0;
    this.silenceLimitMs = 5000;
    this.reason = 'connecting';
    this.retryAt = 0;
  }

  get connected() {
    return this.state === 'connected';
  }

  start() {
    this.open();
    this.watchdogTimer = setInterval(() => this.checkSilence(), 1000);
  }

  open() {
    clearTimeout(this.retryTimer);
    this.retryTimer = null;
    this.attempt += 1;
    let socket;
    try {
      socket = new WebSocket(streamUrl());
    } catch {
      this.scheduleRetry('cannot open the stream');
      return;
    }
    this.socket = socket;
    socket.onmessage = (event) => this.receive(socket, event);
    socket.onclose = () => this.closed(socket);
    socket.onerror = () => {
      /* followed by close; the browser already logs the failure */
    };
  }

  receive(socket, event) {
    if (socket !== this.socket) return;
    let msg;
    try {
      msg = JSON.parse(event.data);
    } catch {
      return;
    }
    this.lastMessageMs = performance.now();
    if (msg.type === 'hello') {
      const rate = Number(msg.rate_hz) > 0 ? Number(msg.rate_hz) : 10;
      this.silenceLimitMs = Math.max(5000, 10000 / rate);
      this.setState('connected', '');
    } else {
      // Data flows: the next drop starts again from the shortest delay. (Not on hello alone, so
      // that a server that greets but sends nothing is retried ever more slowly.)
      this.delayS = MIN_DELAY_S;
      this.attempt = 0;
    }
    this.handlers.onMessage(msg);
  }

  closed(socket) {
    if (socket !== this.socket) return;
    this.socket = null;
    this.scheduleRetry(this.state === 'connected' ? 'connection lost' : 'cannot reach the vehicle');
  }

  scheduleRetry(reason) {
    const delay = this.delayS;
    this.delayS = Math.min(MAX_DELAY_S, this.delayS * 2);
    this.retryAt = Date.now() + delay * 1000;
    this.setState('disconnected', reason);
    clearTimeout(this.retryTimer);
    this.retryTimer = setTimeout(() => this.open(), delay * 1000);
  }

  checkSilence() {
    if (this.state !== 'connected' || !this.socket) return;
    if (performance.now() - this.lastMessageMs > this.silenceLimitMs) {
      const socket = this.socket;
      this.socket = null;
      try {
        socket.close();
      } catch {
        /* already closing */
      }
      this.scheduleRetry('no data from the vehicle');
    }
  }

  /** Reopens now (e.g. after a new token was saved). */
  reconnect() {
    const socket = this.socket;
    this.socket = null;
    if (socket) {
      try {
        socket.close();
      } catch {
        /* already closing */
      }
    }
    this.delayS = MIN_DELAY_S;
    this.open();
  }

  setState(state, reason) {
    this.state = state;
    this.reason = reason;
    this.handlers.onState({ state, attempt: this.attempt, retryAt: this.retryAt, reason });
  }
}

// The live stream (/api/v1/stream, api/asyncapi.yaml channel "stream"): one WebSocket per page,
// shared by every view. A view subscribes to a bench with handlers: onStatus for its bench_status
// (once a second), onTelemetry for its telemetry frames. A subscription without onTelemetry is
// status-only: the server is asked for a bench's telemetry (subscribe with telemetry true) only
// while some subscriber of that bench wants it, and for its status alone (telemetry false)
// otherwise. The socket opens with a single-use ticket (POST /api/v1/stream/tickets) when the first
// subscription is made, re-subscribes after every reconnect (fresh ticket, exponential backoff with
// jitter) and closes 10 s after the last subscription is gone.
import { post, auth } from './api.js';

const IDLE_CLOSE_MS = 10000;
const BACKOFF_MIN_MS = 500;
const BACKOFF_MAX_MS = 10000;
const MAX_BENCHES = 256;  // per subscribe message (asyncapi maxItems)

class Stream {
  constructor() {
    this.subs = new Map();     // bench id -> Set of {onTelemetry, onStatus}
    this.told = new Map();     // bench id -> telemetry on/off, as this socket last told the server
    this.socket = null;        // the one WebSocket (connecting or open)
    this.connecting = false;   // a ticket request is under way
    this.state = 'closed';     // closed | connecting | open | waiting
    this.opened = 0;           // sockets opened by this page (for tests and the status line)
    this.backoff = BACKOFF_MIN_MS;
    this.retry = null;
    this.idle = null;
    this.lastError = null;
    this.syncQueued = false;
    this.listeners = new Set();  // state-change callbacks
  }

  // Follows a bench (with its telemetry if handlers.onTelemetry is given); returns the function
  // that stops following it.
  subscribe(benchId, handlers) {
    const id = Number(benchId);
    let set = this.subs.get(id);
    if (!set) this.subs.set(id, set = new Set());
    set.add(handlers);
    clearTimeout(this.idle);
    this.idle = null;
    this.queueSync();
    this.connect();
    return () => {
      if (!set.delete(handlers) || set.size || this.subs.get(id) !== set) {
        if (set.size) this.queueSync();  // maybe the last telemetry subscriber of the bench
        return;
      }
      this.subs.delete(id);
      this.queueSync();
      if (!this.subs.size) {
        clearTimeout(this.idle);
        this.idle = setTimeout(() => { if (!this.subs.size) this.close(); }, IDLE_CLOSE_MS);
      }
    };
  }

  // bench_status of several benches, without their telemetry; returns one function to stop.
  subscribeStatus(benchIds, onStatus) {
    const offs = benchIds.map((id) => this.subscribe(id, { onStatus }));
    return () => { for (const off of offs) off(); };
  }

  wantsTelemetry(id) {
    for (const hd of this.subs.get(id) || []) if (hd.onTelemetry) return true;
    return false;
  }

  // The subscriptions changed: tell the server once, after the current task (so a view that
  // subscribes to many benches sends one message).
  queueSync() {
    if (this.syncQueued) return;
    this.syncQueued = true;
    queueMicrotask(() => { this.syncQueued = false; this.sync(); });
  }

  // Brings the server's view of this socket's subscriptions to what the subscribers want.
  sync() {
    if (this.state !== 'open') return;
    const on = [], off = [], gone = [];
    for (const id of this.subs.keys()) {
      const want = this.wantsTelemetry(id);
      if (this.told.get(id) !== want) (want ? on : off).push(id);
    }
    for (const id of this.told.keys()) if (!this.subs.has(id)) gone.push(id);
    const chunks = (ids) => Array.from({ length: Math.ceil(ids.length / MAX_BENCHES) }, (_, i) => ids.slice(i * MAX_BENCHES, (i + 1) * MAX_BENCHES));
    for (const ids of chunks(on)) this.send({ type: 'subscribe', benches: ids, telemetry: true });
    for (const ids of chunks(off)) this.send({ type: 'subscribe', benches: ids, telemetry: false });
    for (const ids of chunks(gone)) this.send({ type: 'unsubscribe', benches: ids });
    for (const id of on) this.told.set(id, true);
    for (const id of off) this.told.set(id, false);
    for (const id of gone) this.told.delete(id);
  }

  onState(fn) { this.listeners.add(fn); fn(this); return () => this.listeners.delete(fn); }

  setState(state, error) {
    this.state = state;
    if (error !== undefined) this.lastError = error;
    for (const fn of this.listeners) { try { fn(this); } catch { /* a view's listener */ } }
  }

  send(msg) {
    if (this.socket?.readyState === WebSocket.OPEN) this.socket.send(JSON.stringify(msg));
  }

  async connect() {
    if (this.socket || this.connecting || this.retry || !this.subs.size || !auth.token) return;
    this.connecting = true;
    this.setState('connecting');
    let ticket;
    try {
      ticket = await post('stream/tickets');
    } catch (err) {
      this.connecting = false;
      if (err.status === 401 || !auth.token) { this.setState('closed', 'signed out'); return; }
      this.scheduleRetry(`ticket: ${err.message}`);
      return;
    }
    this.connecting = false;
    if (!this.subs.size || this.socket) { this.setState(this.socket ? this.state : 'closed'); return; }
    const url = new URL(ticket.url, location.href);
    url.protocol = url.protocol === 'https:' ? 'wss:' : 'ws:';
    const ws = this.socket = new WebSocket(url);
    this.opened++;
    let openedAt = 0;
    ws.onopen = () => {
      openedAt = performance.now();
      this.told.clear();  // a new connection has no subscriptions
      this.setState('open', null);
      this.sync();
    };
    ws.onmessage = (ev) => {
      if (typeof ev.data !== 'string') return;
      let msg;
      try { msg = JSON.parse(ev.data); } catch { return; }
      if (msg.type === 'error') { this.lastError = `${msg.code}: ${msg.message}`; this.setState(this.state); return; }
      const set = this.subs.get(msg.bench_id);
      if (!set) return;
      const key = msg.type === 'telemetry' ? 'onTelemetry' : msg.type === 'bench_status' ? 'onStatus' : null;
      if (!key) return;
      for (const hd of set) { try { hd[key]?.(msg); } catch (err) { setTimeout(() => { throw err; }); } }
    };
    ws.onclose = (ev) => {
      if (this.socket !== ws) return;
      this.socket = null;
      this.told.clear();
      // A connection that stayed up for a while starts the backoff from the bottom again.
      if (openedAt && performance.now() - openedAt > 5000) this.backoff = BACKOFF_MIN_MS;
      const why = ev.code === 4001 ? 'ticket refused' : ev.code === 1008 ? 'too many invalid frames'
        : ev.code === 4008 ? 'rate limited' : `closed (${ev.code})`;
      const closing = this.closing;
      this.closing = false;
      if (!this.subs.size) this.setState('closed');
      else if (closing) this.connect();  // subscribed again while an idle socket was closing
      else this.scheduleRetry(why);
    };
  }

  scheduleRetry(why) {
    const delay = this.backoff * (0.75 + Math.random() * 0.5);
    this.backoff = Math.min(this.backoff * 2, BACKOFF_MAX_MS);
    this.setState('waiting', why);
    this.retry = setTimeout(() => { this.retry = null; this.connect(); }, delay);
  }

  close() {
    clearTimeout(this.retry);
    this.retry = null;
    if (this.socket) { this.closing = true; this.socket.close(1000); }
    else this.setState('closed');
  }
}

export const stream = new Stream();
// Signing out ends the stream (the next subscription after sign-in opens a new one).
window.addEventListener('vvt-logout', () => stream.close());

// Live r/y/u plots for benches: a ring buffer per bench (the last 30 s of ticks) and a uPlot that
// redraws at display rate (requestAnimationFrame) only when new samples arrived. The feed is
// whatever delivers sample batches: the stream WebSocket (stream.js, pushTelemetry) or a test.
import uPlot from '../vendor/uPlot.esm.js';

export class Ring {
  constructor(capacity) {
    this.cap = capacity;
    this.t = new Float64Array(capacity);
    this.r = new Float64Array(capacity);
    this.u = new Float64Array(capacity);
    this.y = new Float64Array(capacity);  // NaN where no measurement arrived on that tick
    // (r, u and y NaN: a break in the lines where ticks are missing)
    this.start = 0;
    this.size = 0;
  }
  // batch: {t: [], r: [], u: [], y: [] (null where none)}
  push(batch) {
    for (let i = 0; i < batch.t.length; i++) {
      const k = (this.start + this.size) % this.cap;
      this.t[k] = batch.t[i]; this.r[k] = batch.r[i]; this.u[k] = batch.u[i];
      this.y[k] = batch.y[i] ?? NaN;
      if (this.size < this.cap) this.size++; else this.start = (this.start + 1) % this.cap;
    }
  }
  // A stream telemetry frame: ticks t0_s, t0_s + dt_s, ... (y null where not a number).
  pushTicks(t0, dt, r, u, y) {
    for (let i = 0; i < r.length; i++) {
      const k = (this.start + this.size) % this.cap;
      this.t[k] = t0 + i * dt; this.r[k] = r[i]; this.u[k] = u[i];
      this.y[k] = y[i] ?? NaN;
      if (this.size < this.cap) this.size++; else this.start = (this.start + 1) % this.cap;
    }
  }
  get lastT() { return this.size ? this.t[(this.start + this.size - 1) % this.cap] : -Infinity; }
  clear() { this.start = 0; this.size = 0; }
  // uPlot data in time order (copies; the arrays are reused between frames).
  view(out) {
    const n = this.size;
    if (!out || out[0].length !== n) out = [new Array(n), new Array(n), new Array(n), new Array(n)];
    for (let i = 0; i < n; i++) {
      const k = (this.start + i) % this.cap;
      const r = this.r[k], y = this.y[k], u = this.u[k];
      out[0][i] = this.t[k];
      out[1][i] = Number.isNaN(r) ? null : r;
      out[2][i] = Number.isNaN(y) ? null : y;
      out[3][i] = Number.isNaN(u) ? null : u;
    }
    return out;
  }
}

export class LivePlot {
  constructor(el, { title = 'live', seconds = 30, tickS = 0.005, width = 600, height = 200 } = {}) {
    this.ring = new Ring(Math.ceil(seconds / tickS));
    this.seconds = seconds;
    this.dirty = false;
    this.frames = 0;
    this.drawMs = 0;
    this.data = null;
    this.u = new uPlot({
      title, width, height,
      scales: { x: { time: false }, v: {} },
      series: [{ label: 't (s)' },
        { label: 'r (deg)', stroke: '#1f5fbf' }, { label: 'y (deg)', stroke: '#c0392b', spanGaps: true },
        { label: 'u (V)', stroke: '#1e8449', scale: 'v' }],
      axes: [{ label: 't (s)' }, { label: 'deg' }, { label: 'V', scale: 'v', side: 1, grid: { show: false } }],
      legend: { live: false },
      cursor: { show: false },
    }, [[], [], [], []], el);
    for (const t of el.querySelectorAll('table')) t.setAttribute('role', 'presentation');
    const loop = () => {
      if (this.stopped) return;
      if (this.dirty) {
        const t0 = performance.now();
        this.dirty = false;
        this.data = this.ring.view(this.data);
        const last = this.data[0][this.data[0].length - 1] ?? 0;
        this.u.batch(() => {
          this.u.setData(this.data, false);
          this.u.setScale('x', { min: last - this.seconds, max: last });
        });
        this.frames++;
        this.drawMs += performance.now() - t0;  // main-thread time of the redraws (ring copy + uPlot)
        el.dataset.lastX = String(last);
        el.dataset.points = String(this.data[0].length);
        el.dataset.restarts = String(this.restarts || 0);
        el.dataset.gaps = String(this.gaps || 0);
      }
      this.raf = requestAnimationFrame(loop);
    };
    this.raf = requestAnimationFrame(loop);
  }
  push(batch) { this.ring.push(batch); this.dirty = true; }
  // A telemetry message of the stream. The agent's clock goes back when a seeded experiment
  // restarts the simulated phaser from rest: the plot then starts again from that time.
  pushTelemetry(m) {
    if (!m.r?.length) return;
    const last = this.ring.lastT;
    // (x must increase: a frame that does not start after the last tick starts the plot again)
    if (m.t0_s < last + m.dt_s / 2) { this.ring.clear(); this.restarts = (this.restarts || 0) + 1; }
    else if (Number.isFinite(last) && m.t0_s > last + 1.5 * m.dt_s) {
      // Ticks missed (a reconnect, or dropped for a slow reader): break the lines there.
      this.gaps = (this.gaps || 0) + 1;
      this.ring.pushTicks(last + m.dt_s, m.dt_s, [NaN], [NaN], [NaN]);
    }
    this.ring.pushTicks(m.t0_s, m.dt_s, m.r, m.u, m.y);
    this.ticks = (this.ticks || 0) + m.r.length;
    this.dropped = (this.dropped || 0) + (m.dropped || 0);
    this.dirty = true;
  }
  resize(width) { if (this.u.width !== width) this.u.setSize({ width, height: this.u.height }); }
  destroy() { this.stopped = true; cancelAnimationFrame(this.raf); this.u.destroy(); }
}

// Live r/y/u plots for benches: a ring buffer per bench (the last 30 s of ticks) and a uPlot that
// redraws at display rate (requestAnimationFrame) only when new samples arrived. The feed is
// whatever delivers sample batches: the stream WebSocket once the server serves it, or a test.
import uPlot from '../vendor/uPlot.esm.js';

export class Ring {
  constructor(capacity) {
    this.cap = capacity;
    this.t = new Float64Array(capacity);
    this.r = new Float64Array(capacity);
    this.u = new Float64Array(capacity);
    this.y = new Float64Array(capacity);  // NaN where no measurement arrived on that tick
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
  // uPlot data in time order (copies; the arrays are reused between frames).
  view(out) {
    const n = this.size;
    if (!out || out[0].length !== n) out = [new Array(n), new Array(n), new Array(n), new Array(n)];
    for (let i = 0; i < n; i++) {
      const k = (this.start + i) % this.cap;
      out[0][i] = this.t[k]; out[1][i] = this.r[k];
      const y = this.y[k];
      out[2][i] = Number.isNaN(y) ? null : y;
      out[3][i] = this.u[k];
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
    const loop = () => {
      if (this.stopped) return;
      if (this.dirty) {
        this.dirty = false;
        this.data = this.ring.view(this.data);
        const last = this.data[0][this.data[0].length - 1] ?? 0;
        this.u.batch(() => {
          this.u.setData(this.data, false);
          this.u.setScale('x', { min: last - this.seconds, max: last });
        });
        this.frames++;
        el.dataset.lastX = String(last);
      }
      this.raf = requestAnimationFrame(loop);
    };
    this.raf = requestAnimationFrame(loop);
  }
  push(batch) { this.ring.push(batch); this.dirty = true; }
  destroy() { this.stopped = true; cancelAnimationFrame(this.raf); this.u.destroy(); }
}

// uPlot charts (time series, Markov parameters, eigenvalues, Bode, iteration history), each with a
// caption, a PNG export button and vertical markers.
import uPlot from '../vendor/uPlot.esm.js';
import { h, download } from './dom.js';

// Aligns series sampled on different x grids into one data table (missing points are gaps).
export const join = (tables) => uPlot.join(tables);

const COLORS = ['#1f5fbf', '#c0392b', '#1e8449', '#8e44ad', '#b9770e', '#117a8b', '#6c3483', '#566573'];

function markerPlugin(markers) {
  return {
    hooks: {
      draw: [(u) => {
        const { ctx } = u;
        ctx.save();
        for (const m of markers) {
          const x = u.valToPos(m.x, 'x', true);
          // (a marker outside the plotted range is not drawn over the axes)
          if (!Number.isFinite(x) || x < u.bbox.left || x > u.bbox.left + u.bbox.width) continue;
          ctx.strokeStyle = m.color || '#b9770e';
          ctx.setLineDash([6, 4]);
          ctx.lineWidth = 2 * uPlot.pxRatio;
          ctx.beginPath();
          ctx.moveTo(x, u.bbox.top);
          ctx.lineTo(x, u.bbox.top + u.bbox.height);
          ctx.stroke();
          if (m.label) {
            ctx.setLineDash([]);
            ctx.fillStyle = '#222';
            ctx.font = `${12 * uPlot.pxRatio}px sans-serif`;
            ctx.fillText(m.label, x + 4 * uPlot.pxRatio, u.bbox.top + 14 * uPlot.pxRatio);
          }
        }
        ctx.restore();
      }],
    },
  };
}

// opts: {id, title, x: {label, log, range: [min, max], integer}, y: {label, log, zero}, series: [{label, color, points, width, dash}],
//        data: [xs, ys...], markers: [{x, label}], bands: [{series: [upper, lower], fill}], height}
export function chart(ctx, opts) {
  const holder = h('div', { class: 'plot' });
  const png = h('button', { type: 'button', class: 'small', onclick: () => exportPng() }, 'PNG');
  const fig = h('figure', { class: 'chart', id: opts.id, 'aria-label': opts.title },
    h('figcaption', {}, h('span', {}, opts.title), png), holder);
  const series = [{ label: opts.x.label }].concat(opts.series.map((s, i) => ({
    label: s.label,
    stroke: s.color || COLORS[i % COLORS.length],
    width: s.width ?? 1.5,
    dash: s.dash,
    spanGaps: s.spanGaps ?? true,
    paths: s.bars ? uPlot.paths.bars({ size: [0.6, 40] }) : s.points ? () => null : undefined,
    fill: s.bars ? (s.color || COLORS[i % COLORS.length]) + '99' : undefined,
    points: s.points ? { show: true, size: 6, fill: s.color || COLORS[i % COLORS.length] } : { show: false },
  })));
  const uopts = {
    width: 600,
    height: opts.height || 240,
    series,
    scales: {
      x: { time: false, distr: opts.x.log ? 3 : 1, ...(opts.x.range ? { range: opts.x.range } : {}) },
      y: { distr: opts.y.log ? 3 : 1, ...(opts.y.zero ? { range: (u, mn, mx) => [Math.min(0, mn), mx > 0 ? mx * 1.1 : 1] } : {}) },
    },
    axes: [
      { label: opts.x.label, stroke: '#222', grid: { stroke: '#e4e4e4' }, ...(opts.x.integer ? { incrs: [1, 2, 5, 10, 20, 50, 100, 200, 500] } : {}) },
      { label: opts.y.label, stroke: '#222', grid: { stroke: '#e4e4e4' }, size: 60 },
    ],
    legend: { live: true },
    cursor: { drag: { x: true, y: false } },
    plugins: opts.markers?.length ? [markerPlugin(opts.markers)] : [],
    // A shaded band between two series (indices into opts.series): [{series: [upper, lower], fill}].
    bands: (opts.bands || []).map((b) => ({ series: [b.series[0] + 1, b.series[1] + 1], fill: b.fill })),
  };
  let u = null;
  const ro = new ResizeObserver(() => {
    const w = Math.max(300, holder.clientWidth);
    if (!u) {
      u = new uPlot(uopts, opts.data, holder);
      fig.dataset.points = String(opts.data[0].length);
      fig.dataset.lastX = String(opts.data[0][opts.data[0].length - 1] ?? '');
      fig.dataset.series = String(opts.series.length);
      fig.dataset.markers = (opts.markers || []).map((m) => m.x).join(' ');
      fig.uplot = u;
      // uPlot's legend is a layout table; mark it so.
      for (const t of holder.querySelectorAll('table')) t.setAttribute('role', 'presentation');
    }
    if (u.width !== w) u.setSize({ width: w, height: uopts.height });
  });
  ro.observe(holder);
  // A chart replaced while its view stays (new data for the same id) is destroyed at once.
  const destroy = () => { ro.disconnect(); u?.destroy(); u = null; };
  ctx.onLeave(destroy);
  fig.destroy = destroy;

  function exportPng() {
    if (!u) return;
    const src = u.ctx.canvas;
    const c = document.createElement('canvas');
    c.width = src.width;
    c.height = src.height;
    const g = c.getContext('2d');
    g.fillStyle = '#fff';
    g.fillRect(0, 0, c.width, c.height);
    g.drawImage(src, 0, 0);
    c.toBlob((b) => download(`${opts.id || 'chart'}.png`, b), 'image/png');
  }
  fig.exportPng = exportPng;
  return fig;
}

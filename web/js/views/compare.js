// Simulated comparison: Table 3's metrics (overshoot, settling, rise, control effort; PI against
// OCC) from the stored analyze jobs (the sampled bench loop on a model, no bench), one row per
// controller and operating point; CSV and PNG export. The bench campaigns are in campaigns.js.
import { h, num, opPoint, select, field, csvCell, download } from '../dom.js';
import { get, all } from '../api.js';
import { chart } from '../plot.js';

const COLS = [
  ['overshoot_deg', 'overshoot (deg)'], ['settling_time_s', 'settling ±1 deg (s)'], ['rise_time_10_90_s', 'rise 10–90 % (s)'],
];

export async function view(root, ctx) {
  const jobs = await all('jobs?kind=analyze&status=succeeded');
  if (!ctx.alive()) return;
  const cache = new Map();
  const fetchOnce = (p) => { if (!cache.has(p)) cache.set(p, get(p).catch(() => null)); return cache.get(p); };
  const rows = [];
  for (const j of jobs) {
    const [c, m] = await Promise.all([fetchOnce(`controllers/${j.result.controller_id}`), fetchOnce(`models/${j.result.model_id}`)]);
    rows.push({ job: j, c, m, a: j.result.analysis });
  }
  if (!ctx.alive()) return;
  const loopSel = select('loop', [['sampled', 'sampled bench loop'], ['linear', 'linear loop']], ctx.query.get('loop') || 'sampled');
  const out = h('div');
  root.append(h('h1', {}, 'Simulated comparison (Table 3 metrics from analyze jobs)'),
    h('p', {}, 'One row per stored analyze job: step metrics of each controller at the operating point of the model it was analysed on. ',
      'The bench step tests, Table 3 in the paper’s layout and the step overlays are in the ', h('a', { href: '#/campaigns' }, 'campaigns'), '.'),
    h('form', { class: 'form filters', onsubmit: (e) => e.preventDefault() }, field('Metrics of', loopSel),
      h('button', { type: 'button', id: 'export-table-csv', onclick: () => exportCsv() }, 'Export CSV')),
    out);
  let shown = [];
  function metricsOf(r) { return loopSel.value === 'sampled' ? (r.a.sampled?.metrics || null) : r.a.step?.metrics; }
  function render() {
    ctx.setQuery({ loop: loopSel.value });
    shown = rows.map((r) => ({ ...r, mt: metricsOf(r) })).filter((r) => r.mt)
      .sort((x, y) => (x.m?.operating_point?.rpm ?? 0) - (y.m?.operating_point?.rpm ?? 0) || (x.c?.kind || '').localeCompare(y.c?.kind || '') || x.job.id - y.job.id);
    const body = shown.map((r) => h('tr', { 'data-job': r.job.id },
      h('td', {}, h('a', { href: `#/controllers/${r.job.result.controller_id}` }, `${r.job.result.controller_id}: ${r.c?.name || ''}`)),
      h('td', {}, r.c?.kind || '—'),
      h('td', {}, h('a', { href: `#/models/${r.job.result.model_id}` }, String(r.job.result.model_id))),
      h('td', {}, opPoint(r.m?.operating_point)), h('td', {}, num(r.a.step?.amplitude_deg)),
      COLS.map(([k]) => h('td', { 'data-metric': k }, num(r.mt[k]))),
      h('td', { 'data-metric': 'int_abs_u' }, num(r.mt.effort?.int_abs_u)), h('td', { 'data-metric': 'u_peak' }, num(r.mt.effort?.u_peak)),
      h('td', {}, h('a', { href: `#/jobs/${r.job.id}` }, String(r.job.id)))));
    const idx = shown.map((_, i) => i + 1);
    out.replaceChildren(
      h('div', { class: 'table-wrap' }, h('table', { id: 'table3' },
        h('thead', {}, h('tr', {}, ['controller', 'kind', 'model', 'operating point', 'step (deg)', ...COLS.map(([, l]) => l),
          '∫|u − u_ref| dt (V s)', 'peak |u − u_ref| (V)', 'job'].map((x) => h('th', { scope: 'col' }, x)))),
        h('tbody', {}, body.length ? body : h('tr', {}, h('td', { colspan: 11, class: 'empty' }, 'no analyze jobs yet'))))),
      shown.length ? h('div', { class: 'grid2' },
        chart(ctx, { id: 'plot-compare-time', title: 'Settling and rise time per table row', x: { label: 'row', integer: true, range: [0.5, shown.length + 0.5] }, y: { label: 's', zero: true },
          series: [{ label: 'settling (s)', bars: true }, { label: 'rise (s)', points: true, color: '#c0392b' }],
          data: [idx, shown.map((r) => r.mt.settling_time_s ?? null), shown.map((r) => r.mt.rise_time_10_90_s ?? null)] }),
        chart(ctx, { id: 'plot-compare-effort', title: 'Control effort ∫|u − u_ref| dt per table row', x: { label: 'row', integer: true, range: [0.5, shown.length + 0.5] }, y: { label: 'V s', zero: true },
          series: [{ label: '∫|u − u_ref| dt', bars: true, color: '#1e8449' }], data: [idx, shown.map((r) => r.mt.effort?.int_abs_u ?? null)] })) : null,
      h('p', { class: 'muted' }, 'Step overlays (Fig. 17) and control effort (Fig. 18) from the bench: see a campaign’s report.'));
  }
  function exportCsv() {
    const head = ['controller_id', 'controller', 'kind', 'model_id', 'rpm', 'oil_psi', 'loop', 'step_deg', ...COLS.map(([k]) => k), 'int_abs_u', 'u_peak', 'job_id'];
    const lines = [head.join(',')].concat(shown.map((r) => [r.job.result.controller_id, r.c?.name, r.c?.kind, r.job.result.model_id,
      r.m?.operating_point?.rpm, r.m?.operating_point?.oil_psi, loopSel.value, r.a.step?.amplitude_deg,
      ...COLS.map(([k]) => r.mt[k]), r.mt.effort?.int_abs_u, r.mt.effort?.u_peak, r.job.id].map(csvCell).join(',')));
    download('table3.csv', new Blob([lines.join('\n') + '\n'], { type: 'text/csv' }));
  }
  loopSel.addEventListener('change', render);
  render();
}

// Experiments: list with filters, one experiment (metadata, r/y and u plots), CSV import/export.
import { h, fmt, num, date, opPoint, dl, table, field, select, status, download } from '../dom.js';
import { get, all, post, del, request, auth } from '../api.js';
import { chart } from '../plot.js';

export async function list(view, ctx) {
  const q = ctx.query;
  const [items, benches] = await Promise.all([
    all(q.get('bench') ? `experiments?bench_id=${encodeURIComponent(q.get('bench'))}` : 'experiments'),
    all('benches'),
  ]);
  if (!ctx.alive()) return;
  const benchName = Object.fromEntries(benches.map((b) => [b.id, b.name]));
  const f = {
    bench: select('bench', [['', 'any bench'], ...benches.map((b) => [b.id, b.name])], q.get('bench')),
    kind: select('kind', [['', 'any kind'], ['import', 'import'], ['prbs', 'prbs'], ['step', 'step']], q.get('kind')),
    status: select('status', [['', 'any status'], ...['pending', 'running', 'complete', 'failed'].map((s) => [s, s])], q.get('status')),
    rpm: h('input', { name: 'rpm', type: 'number', step: 'any', value: q.get('rpm') || '', size: 6 }),
    from: h('input', { name: 'from', type: 'date', value: q.get('from') || '' }),
  };
  const tbody = h('tbody');
  const count = h('p', { class: 'muted', id: 'exp-count' });
  function apply() {
    const want = { bench: f.bench.value, kind: f.kind.value, status: f.status.value, rpm: f.rpm.value, from: f.from.value };
    ctx.setQuery(want);
    // Kind, status, rpm and date are filtered here: the API filters experiments by bench_id only.
    const rows = items.filter((e) =>
      (!want.kind || e.kind === want.kind) && (!want.status || e.status === want.status) &&
      (!want.rpm || e.operating_point?.rpm === Number(want.rpm)) &&
      (!want.from || (e.created_at || '') >= want.from));
    tbody.replaceChildren(...(rows.length ? rows.map((e) => h('tr', { 'data-id': e.id },
      h('td', {}, h('a', { href: `#/experiments/${e.id}` }, String(e.id))),
      h('td', {}, h('a', { href: `#/experiments/${e.id}` }, e.name || '(unnamed)')),
      h('td', {}, e.kind), h('td', {}, status(e.status)),
      h('td', {}, e.bench_id ? benchName[e.bench_id] || String(e.bench_id) : '—'),
      h('td', {}, opPoint(e.operating_point)), h('td', {}, num(e.duration_s)),
      h('td', {}, num(e.kp)), h('td', {}, date(e.created_at)))) :
      [h('tr', {}, h('td', { colspan: 9, class: 'empty' }, 'no experiments match'))]));
    count.textContent = `${rows.length} of ${items.length} experiments`;
  }
  // The bench filter is the API's own (?bench_id=): it reloads the list.
  f.bench.addEventListener('change', () => {
    const qs = new URLSearchParams({ bench: f.bench.value, kind: f.kind.value, status: f.status.value, rpm: f.rpm.value, from: f.from.value });
    for (const [k, v] of [...qs]) if (!v) qs.delete(k);
    location.hash = `#/experiments${qs.toString() ? '?' + qs : ''}`;
  });
  for (const k of ['kind', 'status', 'rpm', 'from']) f[k].addEventListener('input', apply);

  view.append(h('h1', {}, 'Experiments'));
  if (auth.can('operator')) view.append(importForm(benches));
  view.append(
    h('form', { class: 'form filters', 'aria-label': 'Filters', onsubmit: (e) => e.preventDefault() },
      field('Bench', f.bench), field('Kind', f.kind), field('Status', f.status), field('rpm', f.rpm), field('Created from', f.from)),
    count,
    h('div', { class: 'table-wrap' }, h('table', { id: 'experiments' },
      h('thead', {}, h('tr', {}, ['id', 'name', 'kind', 'status', 'bench', 'operating point', 'duration (s)', 'kp (V/deg)', 'created'].map((x) => h('th', { scope: 'col' }, x)))),
      tbody)));
  apply();
}

function importForm(benches) {
  const file = h('input', { type: 'file', name: 'file', accept: '.csv,text/csv', required: true });
  const name = h('input', { name: 'name', type: 'text', size: 24 });
  const bench = select('bench_id', [['', 'none'], ...benches.map((b) => [b.id, b.name])], '');
  const msg = h('div', { role: 'status' });
  const form = h('form', { class: 'form', id: 'import-form', onsubmit: async (e) => {
    e.preventDefault();
    if (!file.files[0]) return;
    const qs = new URLSearchParams();
    if (name.value) qs.set('name', name.value);
    if (bench.value) qs.set('bench_id', bench.value);
    try {
      const text = await file.files[0].text();
      const exp = await post(`experiments${qs.toString() ? '?' + qs : ''}`, text, { type: 'text/csv' });
      location.hash = `#/experiments/${exp.id}`;
    } catch (err) {
      msg.replaceChildren(h('p', { class: 'msg error', role: 'alert' }, `Import refused: ${err.message}${err.problem?.field ? ` (${err.problem.field})` : ''}`));
    }
  } }, field('Experiment CSV', file), field('Name', name), field('Bench', bench),
  h('button', { type: 'submit', 'data-write': 'import' }, 'Import CSV'));
  return h('section', { class: 'card', 'aria-label': 'Import' }, h('h2', {}, 'Import an experiment CSV'), form, msg);
}

export async function one(view, ctx) {
  const id = ctx.params[0];
  const e = await get(`experiments/${id}`);
  if (!ctx.alive()) return;
  const exportBtn = h('button', { type: 'button', id: 'export-csv', onclick: async () => {
    const res = await request('GET', `experiments/${id}/samples.csv`, { raw: true });
    download(`experiment-${id}.csv`, await res.blob());
  } }, 'Export CSV');
  const actions = h('div', { class: 'actions' }, exportBtn,
    h('a', { href: `#/identify?experiment=${id}` }, 'Identify a model from it'),
    auth.can('operator') ? h('button', { type: 'button', class: 'danger', 'data-write': 'delete', onclick: async () => {
      if (!confirm(`Delete experiment ${id}?`)) return;
      try { await del(`experiments/${id}`); location.hash = '#/experiments'; } catch (err) { alert(err.message); }
    } }, 'Delete') : null);
  view.append(h('h1', {}, `Experiment ${e.id}: ${e.name || '(unnamed)'}`), actions,
    h('section', { class: 'card' }, dl([
      ['kind', e.kind], ['status', status(e.status)], ['bench', e.bench_id ? h('a', { href: `#/benches/${e.bench_id}` }, `bench ${e.bench_id}`) : '—'],
      ['operating point', opPoint(e.operating_point)], ['input period (s)', num(e.input_period_s)],
      ['kp (V/deg)', num(e.kp)], ['ticks', num(e.tick_count, 8)], ['measurements', num(e.measurement_count, 8)],
      ['duration (s)', num(e.duration_s)], ['created', date(e.created_at)],
      ['metadata', h('code', {}, JSON.stringify(e.metadata))],
      Object.keys(e.config || {}).length ? ['config', h('code', {}, JSON.stringify(e.config))] : null,
    ])));
  if (e.status === 'running' || e.status === 'pending') {
    // A bench experiment still recording: its status every 2 s, the view again once it is done.
    const note = h('p', { class: 'msg info', id: 'exp-running' }, `Recording on bench ${e.bench_id ?? ''}: the plots show the samples stored so far.`);
    view.append(note);
    const timer = setInterval(async () => {
      try {
        const now = await get(`experiments/${id}`);
        if (!ctx.alive()) return;
        if (now.status !== e.status) { clearInterval(timer); window.dispatchEvent(new HashChangeEvent('hashchange')); }
      } catch { clearInterval(timer); }
    }, 2000);
    ctx.onLeave(() => clearInterval(timer));
  }
  const s = await get(`experiments/${id}/samples`);
  if (!ctx.alive()) return;
  // r and u are per tick, y per measurement (its own times): merge the two time grids so that one
  // chart shows r and y (nulls where a series has no sample).
  const x = [], r = [], y = [];
  let i = 0, j = 0;
  while (i < s.t.length || j < s.y_time.length) {
    if (j >= s.y_time.length || (i < s.t.length && s.t[i] < s.y_time[j])) { x.push(s.t[i]); r.push(s.r[i]); y.push(null); i++; }
    else if (i >= s.t.length || s.y_time[j] < s.t[i]) { x.push(s.y_time[j]); r.push(null); y.push(s.y[j]); j++; }
    else { x.push(s.t[i]); r.push(s.r[i]); y.push(s.y[j]); i++; j++; }
  }
  view.append(
    chart(ctx, { id: 'plot-ry', title: 'Reference r and cam phase y', x: { label: 't (s)' }, y: { label: 'deg' },
      series: [{ label: 'r (deg)' }, { label: 'y (deg)' }], data: [x, r, y] }),
    chart(ctx, { id: 'plot-u', title: 'Actuator command u', x: { label: 't (s)' }, y: { label: 'V' },
      series: [{ label: 'u (V)', color: '#1e8449' }], data: [s.t, s.u] }));
  const models = await all(`models?experiment_id=${id}`);
  if (!ctx.alive()) return;
  view.append(h('h2', {}, 'Models identified from it'), table(['model', 'order', 'q', 'family', 'created'],
    models.map((m) => h('tr', {}, h('td', {}, h('a', { href: `#/models/${m.id}` }, `${m.id} ${m.name || ''}`)),
      h('td', {}, fmt(m.order)), h('td', {}, fmt(m.q)), h('td', {}, m.family_id ? h('a', { href: `#/families/${m.family_id}` }, String(m.family_id)) : '—'),
      h('td', {}, date(m.created_at))))));
}

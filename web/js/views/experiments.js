// Experiments: list with filters, one experiment (metadata, r/y and u plots), CSV import/export.
import { h, append, fmt, num, date, opPoint, dl, table, field, select, status, download } from '../dom.js';
import { get, all, post, del, request, auth, ApiError, problemText } from '../api.js';
import { chart } from '../plot.js';

// The list's filters, named as GET /experiments names them, so the deep link
// (#/experiments?kind=prbs&rpm_min=1000) is the API query itself.
const FILTERS = ['bench_id', 'kind', 'status', 'rpm_min', 'rpm_max', 'created_after', 'created_before'];
// The filter that was changed and the hash it led to: that filter has the focus again once the
// list is re-read there (a keyboard user stepping through a select stays on it).
let refocus = null;

function filterQuery(q) {
  const out = new URLSearchParams();
  if (q.get('bench') && !q.get('bench_id')) out.set('bench_id', q.get('bench'));  // older links
  for (const k of FILTERS) if (q.get(k)) out.set(k, q.get(k));
  return out;
}

export async function list(view, ctx) {
  const q = filterQuery(ctx.query);
  const qs = q.toString();
  // The server filters (the filters combine with AND); a refused filter (rpm_min > rpm_max is
  // 422, a malformed date 400) is shown beside the form, which stays to fix it.
  const [benches, [items, refused]] = await Promise.all([all('benches'),
    all(qs ? `experiments?${qs}` : 'experiments').then((xs) => [xs, null], (err) => {
      if (!(err instanceof ApiError) || ![400, 422].includes(err.status)) throw err;
      return [[], err];
    })]);
  if (!ctx.alive()) return;
  const benchName = Object.fromEntries(benches.map((b) => [b.id, b.name]));
  const opts = (any, xs) => [['', any], ...xs.map((x) => [x, x])];
  // A date filter may be a time in a deep link (the API takes both): a date input would drop it.
  const day = (name) => h('input', { name, type: /T/.test(q.get(name) || '') ? 'text' : 'date', value: q.get(name) || '' });
  const f = {
    bench_id: select('bench_id', [['', 'any bench'], ...benches.map((b) => [b.id, b.name])], q.get('bench_id')),
    kind: select('kind', opts('any kind', ['import', 'prbs', 'step', 'open_loop']), q.get('kind')),
    status: select('status', opts('any status', ['pending', 'running', 'complete', 'failed', 'stopped']), q.get('status')),
    rpm_min: h('input', { name: 'rpm_min', type: 'number', step: 'any', value: q.get('rpm_min') || '', size: 6 }),
    rpm_max: h('input', { name: 'rpm_max', type: 'number', step: 'any', value: q.get('rpm_max') || '', size: 6 }),
    created_after: day('created_after'),
    created_before: day('created_before'),
  };
  // Every change is a new history entry (the back button restores the previous filter); the
  // route then asks the server again.
  function go(changed) {
    const next = new URLSearchParams(FILTERS.map((k) => [k, f[k].value.trim()]).filter(([, v]) => v)).toString();
    const target = `#/experiments${next ? '?' + next : ''}`;
    if (next === qs || location.hash === target) return;  // Enter fires change, then submit
    refocus = changed && { name: changed, hash: target };
    location.hash = target;
  }
  for (const k of FILTERS) f[k].addEventListener('change', () => go(k));
  const rows = items.map((e) => h('tr', { 'data-id': e.id },
    h('td', {}, h('a', { href: `#/experiments/${e.id}` }, String(e.id))),
    h('td', {}, h('a', { href: `#/experiments/${e.id}` }, e.name || '(unnamed)')),
    h('td', {}, e.kind), h('td', {}, status(e.status)),
    h('td', {}, e.bench_id ? benchName[e.bench_id] || String(e.bench_id) : '—'),
    h('td', {}, opPoint(e.operating_point)), h('td', {}, num(e.duration_s)),
    h('td', {}, num(e.kp)), h('td', {}, date(e.created_at))));

  view.append(h('h1', {}, 'Experiments'));
  if (auth.can('operator')) view.append(importForm(benches));
  append(view, [
    h('form', { class: 'form filters', id: 'exp-filters', 'aria-label': 'Filters', onsubmit: (e) => { e.preventDefault(); go(null); } },
      field('Bench', f.bench_id), field('Kind', f.kind), field('Status', f.status),
      field('rpm from', f.rpm_min, 'inclusive'), field('rpm to', f.rpm_max, 'inclusive'),
      field('Created on or after', f.created_after, 'UTC'), field('Created before', f.created_before, 'UTC, that day excluded'),
      h('button', { type: 'submit', class: 'secondary' }, 'Apply'),
      qs ? h('a', { href: '#/experiments', id: 'exp-clear' }, 'Clear filters') : null),
    refused ? h('p', { class: 'msg error', role: 'alert', id: 'exp-refused' },
      `Filter refused: ${problemText(refused)}`) : null,
    h('p', { class: 'muted', id: 'exp-count' }, count(items.length, qs)),
    h('div', { class: 'table-wrap' }, h('table', { id: 'experiments' },
      h('thead', {}, h('tr', {}, ['id', 'name', 'kind', 'status', 'bench', 'operating point', 'duration (s)', 'kp (V/deg)', 'created'].map((x) => h('th', { scope: 'col' }, x)))),
      h('tbody', {}, rows.length ? rows : h('tr', {}, h('td', { colspan: 9, class: 'empty' }, 'no experiments match')))))]);
  if (refocus?.hash === location.hash) f[refocus.name].focus();
  refocus = null;
}

function count(n, filtered) {
  const noun = n === 1 ? 'experiment' : 'experiments';
  return filtered ? `${n} ${noun} ${n === 1 ? 'matches' : 'match'} the filters` : `${n} ${noun}`;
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
      msg.replaceChildren(h('p', { class: 'msg error', role: 'alert' }, `Import refused: ${problemText(err)}`));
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

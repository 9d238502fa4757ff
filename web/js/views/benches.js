// Benches: the list with the status fields the API has today; one bench with its experiments.
// Live r/u/y plots need the stream WebSocket (/api/v1/stream), which the server does not serve yet.
import { h, fmt, date, opPoint, dl, table, field, select, status } from '../dom.js';
import { get, all, post, del, auth } from '../api.js';

// The "live" object of a bench (what its connected agent reports: connected, status {activity,
// progress, controller, controller_version, loop {jitter_p99_us, overruns, ...}}, last_fault), shown
// when the server sends it.
const LIVE = [
  ['connected', 'connected', (l) => (l.connected ? 'yes' : 'no')],
  ['running', 'running', (l) => (l.status ? `${l.status.activity}${l.status.experiment_id ? ` (experiment ${l.status.experiment_id}, ${Math.round((l.status.progress ?? 0) * 100)} %)` : ''}` : '—')],
  ['controller', 'controller', (l) => (l.status ? `${l.status.controller} v${l.status.controller_version}` : '—')],
  ['operating_point', 'live operating point', (l) => opPoint(l.status?.operating_point)],
  ['jitter', 'loop jitter p99 / max (µs)', (l) => (l.status?.loop ? `${fmt(l.status.loop.jitter_p99_us)} / ${fmt(l.status.loop.jitter_max_us)}, ${fmt(l.status.loop.overruns)} overruns` : '—')],
  ['last_fault', 'last fault', (l) => (l.last_fault ? `${l.last_fault.reason} at tick ${l.last_fault.tick}` : '—')],
];

export async function list(view, ctx) {
  const benches = await all('benches');
  if (!ctx.alive()) return;
  view.append(h('h1', {}, 'Benches'));
  if (auth.can('admin')) {
    const name = h('input', { name: 'name', required: true, size: 18 });
    const driver = select('driver', ['sim', 'udp', 'replay', 'real'].map((d) => [d, d]), 'sim');
    const rpm = h('input', { name: 'rpm', type: 'number', step: 'any', value: '1500', size: 6 });
    const psi = h('input', { name: 'oil_psi', type: 'number', step: 'any', value: '60', size: 5 });
    const msg = h('div', { role: 'status' });
    view.append(h('section', { class: 'card' }, h('h2', {}, 'Register a bench'),
      h('form', { class: 'form', id: 'bench-form', onsubmit: async (e) => {
        e.preventDefault();
        try {
          const b = await post('benches', { name: name.value, driver: driver.value, operating_point: { rpm: Number(rpm.value), oil_psi: Number(psi.value) } });
          msg.replaceChildren(h('p', { class: 'msg ok' }, `Bench ${b.id} registered. Its agent token (shown once): `, h('span', { class: 'secret' }, b.agent_token)));
        } catch (err) { msg.replaceChildren(h('p', { class: 'msg error', role: 'alert' }, err.message)); }
      } }, field('Name', name), field('Driver', driver), field('rpm', rpm), field('oil (psi)', psi),
      h('button', { type: 'submit', 'data-write': 'bench' }, 'Register')), msg));
  }
  const live = benches.some((b) => b.live) ? LIVE : [];
  view.append(table(['id', 'name', 'driver', 'status', 'operating point', ...live.map(([, l]) => l), 'last seen', 'description'],
    benches.map((b) => h('tr', { 'data-id': b.id }, h('td', {}, h('a', { href: `#/benches/${b.id}` }, String(b.id))),
      h('td', {}, h('a', { href: `#/benches/${b.id}` }, b.name)), h('td', {}, b.driver), h('td', {}, status(b.status || 'unknown')),
      h('td', {}, opPoint(b.operating_point)), live.map(([k, , f]) => h('td', { 'data-live': k }, b.live ? f(b.live) : '—')),
      h('td', {}, date(b.last_seen_at)), h('td', {}, b.description || ''))), { id: 'benches' }),
  live.length ? null : h('p', { class: 'muted' }, 'Live status (running what, controller version, loop jitter, last fault) comes with the bench agents.'));
}

export async function one(view, ctx) {
  const id = ctx.params[0];
  const [b, exps] = await Promise.all([get(`benches/${id}`), all(`experiments?bench_id=${id}`)]);
  if (!ctx.alive()) return;
  view.append(h('h1', {}, `Bench ${b.id}: ${b.name}`),
    h('section', { class: 'card' }, dl([['driver', b.driver], ['status', status(b.status || 'unknown')], ['operating point', opPoint(b.operating_point)],
      ...(b.live ? LIVE.map(([k, l, f]) => [l, h('span', { 'data-live': k }, f(b.live))]) : []),
      ['last seen', date(b.last_seen_at)], ['created', date(b.created_at)], ['description', b.description || '—']])),
    auth.can('admin') ? h('div', { class: 'actions' }, h('button', { type: 'button', class: 'danger', 'data-write': 'delete-bench', onclick: async () => {
      if (!confirm(`Remove bench ${b.id}?`)) return;
      try { await del(`benches/${b.id}`); location.hash = '#/benches'; } catch (err) { alert(err.message); }
    } }, 'Remove bench')) : null,
    h('h2', {}, 'Live'), h('p', { class: 'muted', id: 'live-note' }, 'Live r/u/y plots and experiment control need the stream (/api/v1/stream), not served yet.'),
    h('h2', {}, 'Experiments on this bench'),
    table(['id', 'name', 'kind', 'status', 'created'], exps.map((e) => h('tr', {}, h('td', {}, h('a', { href: `#/experiments/${e.id}` }, String(e.id))),
      h('td', {}, e.name || ''), h('td', {}, e.kind), h('td', {}, status(e.status)), h('td', {}, date(e.created_at))))));
}

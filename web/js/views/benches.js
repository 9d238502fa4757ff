// Benches: the list with each bench's live status from the stream (one status-only subscription:
// bench_status once a second, no telemetry; REST polling only while the stream is down); one bench
// with its live status, r/u/y plot and progress from the stream (with its telemetry).
import { h, append, fmt, date, opPoint, dl, table, field, select, status } from '../dom.js';
import { get, all, post, del, auth, problemText } from '../api.js';
import { stream } from '../stream.js';
import { LivePlot } from '../live.js';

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
  const row = (b) => h('tr', { 'data-id': b.id }, h('td', {}, h('a', { href: `#/benches/${b.id}` }, String(b.id))),
    h('td', {}, h('a', { href: `#/benches/${b.id}` }, b.name)), h('td', {}, b.driver), h('td', {}, status(b.status || 'unknown')),
    h('td', {}, opPoint(b.operating_point)), live.map(([k, , f]) => h('td', { 'data-live': k }, b.live ? f(b.live) : '—')),
    h('td', {}, date(b.last_seen_at)), h('td', {}, b.description || ''));
  const t = table(['id', 'name', 'driver', 'status', 'operating point', ...live.map(([, l]) => l), 'last seen', 'description'],
    benches.map(row), { id: 'benches' });
  append(view, [t, live.length ? null : h('p', { class: 'muted' }, 'Live status (running what, controller version, loop jitter, last fault) comes with the bench agents.')]);
  if (!live.length) return;
  // Live status: each bench_status replaces its row in place (focus stays where it is); while the
  // stream is down (connecting, reconnecting), the list is read again every 2 s instead.
  const byId = new Map(benches.map((b) => [b.id, b]));
  const show = (b) => {
    const old = t.querySelector(`tr[data-id="${b.id}"]`);
    if (old && !old.contains(document.activeElement)) old.replaceWith(row(b));
  };
  const unsubscribe = stream.subscribeStatus([...byId.keys()], (m) => {
    const b = byId.get(m.bench_id);
    if (!b || !ctx.alive()) return;
    b.live = m.live;
    b.status = m.live?.connected ? 'online' : 'offline';
    show(b);
  });
  const note = h('p', { id: 'benches-stream', class: 'muted small', role: 'status' });
  view.append(note);
  let timer = null;
  const poll = async () => {
    try {
      const fresh = await all('benches');
      if (!ctx.alive() || !timer) return;
      for (const b of fresh) if (byId.has(b.id)) { byId.set(b.id, b); show(b); }
    } catch { /* the next poll, or the stream, tells */ }
  };
  const offState = stream.onState((s) => {
    note.dataset.state = s.state;
    if (s.state === 'open') {
      clearInterval(timer);
      timer = null;
      note.textContent = 'Live status from the stream (every second).';
    } else {
      if (!timer) timer = setInterval(poll, 2000);
      note.textContent = `Stream ${s.state === 'waiting' ? `${s.lastError}; reconnecting` : s.state}: live status read every 2 s meanwhile.`;
    }
  });
  ctx.onLeave(() => { unsubscribe(); offState(); clearInterval(timer); timer = null; });
}

export async function one(view, ctx) {
  const id = Number(ctx.params[0]);
  const [b, exps] = await Promise.all([get(`benches/${id}`), all(`experiments?bench_id=${id}`)]);
  if (!ctx.alive()) return;
  const liveBox = h('div', { id: 'bench-live' });
  const expTable = table(['id', 'name', 'kind', 'status', 'ticks', 'created'], exps.map(expRow), { id: 'bench-experiments' });
  append(view, [h('h1', {}, `Bench ${b.id}: ${b.name}`),
    h('section', { class: 'card' }, dl([['driver', b.driver], ['status', h('span', { id: 'bench-status' }, status(b.status || 'unknown'))],
      ['operating point', opPoint(b.operating_point)],
      ['last seen', date(b.last_seen_at)], ['created', date(b.created_at)], ['description', b.description || '—']]), liveBox),
    auth.can('admin') ? h('div', { class: 'actions' }, h('button', { type: 'button', class: 'danger', 'data-write': 'delete-bench', onclick: async () => {
      if (!confirm(`Remove bench ${b.id}?`)) return;
      try { await del(`benches/${b.id}`); location.hash = '#/benches'; } catch (err) { alert(err.message); }
    } }, 'Remove bench')) : null]);
  if (!b.live) {
    // A server without bench agents: no live status, no stream.
    view.append(h('h2', {}, 'Experiments on this bench'), expTable);
    return;
  }
  // Live status and r/u/y plots from the stream (bench_status every second, telemetry ~10 times a
  // second); REST only while the stream is down (the first status and a fallback poll).
  const progress = h('progress', { id: 'bench-progress', max: 1, value: 0, 'aria-label': 'experiment progress' });
  const outcome = h('p', { id: 'bench-experiment', role: 'status', class: 'muted' });
  // The experiment the bench runs: the one started here, or one seen in the bench's status (the
  // status comes every second, so a short experiment may start and end between two of them).
  let tracking = null;
  let finishing = null;  // the bench's status no longer shows it: waiting for it to be stored
  const ended = new Set();  // stored as ended (a status sent before that is late, not news)
  const refreshExperiments = async () => {
    const fresh = await all(`experiments?bench_id=${id}`);
    if (ctx.alive()) expTable.querySelector('tbody').replaceChildren(...fresh.map(expRow));
  };
  const track = (expId) => {
    tracking = expId;
    finishing = null;
    progress.value = 0;
    delete outcome.dataset.status;
    outcome.replaceChildren(h('a', { href: `#/experiments/${expId}` }, `Experiment ${expId}`), ' running.');
    refreshExperiments().catch(() => {});
  };
  // How it ended, once the server has stored its end (a status sent before it started only delays
  // this until the next status shows it running).
  const finish = async (expId) => {
    finishing = expId;
    for (;;) {
      await new Promise((r) => setTimeout(r, 250));
      if (!ctx.alive() || finishing !== expId) return;
      const e = await get(`experiments/${expId}`);
      if (!ctx.alive() || finishing !== expId) return;
      if (e.status === 'running' || e.status === 'pending') continue;
      finishing = null;
      ended.add(expId);
      if (tracking === expId) tracking = null;
      if (e.status === 'complete') progress.value = 1;
      outcome.dataset.experiment = String(expId);
      outcome.dataset.status = e.status;
      outcome.replaceChildren(h('a', { href: `#/experiments/${expId}` }, `Experiment ${expId}`),
        ` ${e.status}: ${e.tick_count ?? 0} ticks${e.error ? ` (${e.error})` : ''}.`);
      return refreshExperiments();
    }
  };
  const renderLive = (live, benchStatus) => {
    liveBox.replaceChildren(dl(LIVE.map(([k, l, f]) => [l, h('span', { 'data-live': k }, f(live))])));
    document.getElementById('bench-status')?.replaceChildren(status(benchStatus || 'unknown'));
    const st = live?.status;
    if (st?.activity === 'experiment' && st.experiment_id && !ended.has(st.experiment_id)) {
      if (tracking !== st.experiment_id) track(st.experiment_id);
      finishing = null;
      progress.value = st.progress ?? 0;
    } else if (tracking && finishing !== tracking) {
      const expId = tracking;
      finish(expId).catch((err) => { finishing = null; outcome.replaceChildren(`Experiment ${expId}: ${err.message}`); });
    }
  };
  renderLive(b.live, b.status);

  const note = h('span', { id: 'stream-state', class: 'muted' });
  const holder = h('div', { class: 'plot' });
  const fig = h('figure', { class: 'chart live', id: 'live-plot', 'aria-label': 'live r, y and u of this bench' },
    h('figcaption', {}, h('span', {}, 'Live: reference r and cam phase y (deg), command u (V), last 30 s of the bench clock'), note), holder);
  view.append(h('h2', {}, 'Live'), fig, h('div', { class: 'actions' }, h('span', {}, 'experiment progress'), progress), outcome);
  if (auth.can('operator')) view.append(benchControls(b, track));
  view.append(h('h2', {}, 'Experiments on this bench'), expTable);

  const plot = new LivePlot(holder, { title: '', width: Math.max(300, holder.clientWidth || 600), height: 220 });
  const ro = new ResizeObserver(() => plot.resize(Math.max(300, holder.clientWidth)));
  ro.observe(holder);
  let lastStatus = 0;
  const unsubscribe = stream.subscribe(id, {
    onTelemetry: (m) => plot.pushTelemetry(m),
    onStatus: (m) => { lastStatus = performance.now(); renderLive(m.live, m.live?.connected ? 'online' : 'offline'); },
  });
  const offState = stream.onState((s) => {
    note.dataset.state = s.state;
    note.textContent = s.state === 'open' ? 'streaming' : s.state === 'waiting' ? `stream ${s.lastError}; reconnecting…` : `stream ${s.state}`;
  });
  // Fallback: no bench_status for 3 s (the stream is down or reconnecting): the REST status.
  const poll = setInterval(async () => {
    if (performance.now() - lastStatus < 3000) return;
    try { const nb = await get(`benches/${id}`); if (ctx.alive() && performance.now() - lastStatus >= 3000) renderLive(nb.live, nb.status); } catch { /* shown by the next poll */ }
  }, 2000);
  ctx.onLeave(() => { unsubscribe(); offState(); clearInterval(poll); ro.disconnect(); plot.destroy(); });
}

const expRow = (e) => h('tr', { 'data-id': e.id }, h('td', {}, h('a', { href: `#/experiments/${e.id}` }, String(e.id))),
  h('td', {}, e.name || ''), h('td', {}, e.kind), h('td', {}, status(e.status)), h('td', {}, String(e.tick_count ?? '')), h('td', {}, date(e.created_at)));

// Start a PRBS identification experiment, stop, and (simulated benches) set the operating point.
function benchControls(b, onStarted) {
  const msg = h('div', { role: 'status', id: 'bench-msg' });
  const say = (cls, text) => msg.replaceChildren(h('p', { class: `msg ${cls}`, role: cls === 'error' ? 'alert' : null }, text));
  const n = (name, value, attrs = {}) => h('input', { name, type: 'number', step: 'any', value, size: 6, ...attrs });
  const f = { order: n('prbs_order', '13', { step: 1, min: 6, max: 16 }), amplitude: n('amplitude_deg', '12'), nominal: n('nominal_deg', '14'),
    kp: n('kp', '0.1'), periods: n('periods', '1', { step: 1, min: 1 }), settle: n('settle_s', '2'), seed: n('seed', '1', { step: 1, min: 0 }),
    name: h('input', { name: 'name', size: 16 }) };
  const op = { rpm: n('rpm', b.operating_point?.rpm ?? 1500), psi: n('oil_psi', b.operating_point?.oil_psi ?? 60), temp: n('oil_temp_c', b.operating_point?.oil_temp_c ?? 90) };
  const run = async (fn, ok) => { try { const r = await fn(); say('ok', ok(r)); } catch (err) { say('error', problemText(err)); } };
  return h('section', { class: 'card', id: 'bench-controls' }, h('h2', {}, 'Run on this bench'),
    h('form', { class: 'form', id: 'prbs-form', onsubmit: (e) => {
      e.preventDefault();
      const plan = { kind: 'prbs_id', prbs_order: Number(f.order.value), amplitude_deg: Number(f.amplitude.value), nominal_deg: Number(f.nominal.value),
        kp: Number(f.kp.value), periods: Number(f.periods.value), settle_s: Number(f.settle.value) };
      const body = { plan, seed: Number(f.seed.value) };
      if (f.name.value) body.name = f.name.value;
      run(() => post(`benches/${b.id}/experiments`, body), (r) => { onStarted(r.id); return `Experiment ${r.id} started.`; });
    } }, field('PRBS order', f.order), field('amplitude (deg)', f.amplitude), field('nominal (deg)', f.nominal), field('P gain (V/deg)', f.kp),
    field('periods', f.periods), field('settle (s)', f.settle), field('seed', f.seed), field('name', f.name),
    h('button', { type: 'submit', 'data-write': 'start-prbs' }, 'Start PRBS experiment'),
    h('button', { type: 'button', class: 'danger', 'data-write': 'stop', onclick: () => run(() => post(`benches/${b.id}/stop`), () => 'Stopping.') }, 'Stop')),
    b.driver === 'sim' ? h('form', { class: 'form', id: 'op-form', onsubmit: (e) => {
      e.preventDefault();
      run(() => post(`benches/${b.id}/operating-point`, { rpm: Number(op.rpm.value), oil_psi: Number(op.psi.value), oil_temp_c: Number(op.temp.value) }),
        (r) => `Operating point set: ${opPoint(r.operating_point)}.`);
    } }, field('rpm', op.rpm), field('oil (psi)', op.psi), field('oil (°C)', op.temp),
    h('button', { type: 'submit', 'data-write': 'operating-point' }, 'Set operating point')) : null, msg);
}

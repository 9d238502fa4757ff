// Identification: run an identify job with its parameters and watch it; one model's results
// (the job that made it; Markov parameters against the model's, Fig. 6; data-matrix eigenvalues with
// the order, Fig. 7; the model's own Bode, Figs. 8/10, and its family's, Fig. 13; the engine-cycle
// mode and its removal; the closed-loop validation against an experiment, Figs. 11-12).
import { h, fmt, num, date, opPoint, dl, table, field, select, poly } from '../dom.js';
import { get, all, auth } from '../api.js';
import { latestRequest } from '../query_panel.js';
import { chart } from '../plot.js';
import { jobPanel, runJob, madeBy } from '../jobui.js';
import { bodeCharts, bodePair, engineCycleMarkers } from './families.js';

export async function form(view, ctx) {
  const [experiments, families, models] = await Promise.all([all('experiments'), all('families'), all('models')]);
  if (!ctx.alive()) return;
  view.append(h('h1', {}, 'Identification'));
  if (auth.can('operator')) {
    const f = {
      experiment: select('experiment_id', experiments.map((e) => [e.id, `${e.id}: ${e.name || '(unnamed)'} (${opPoint(e.operating_point)})`]), ctx.query.get('experiment')),
      family: select('family_id', [['', 'none'], ...families.map((x) => [x.id, `${x.id}: ${x.name}`])], ctx.query.get('family')),
      method: select('method', [['direct', 'direct'], ['indirect', 'indirect']], 'direct'),
      markov: h('input', { name: 'markov', type: 'number', min: 1, step: 1, placeholder: 'default', size: 6 }),
      order: h('input', { name: 'order', type: 'text', value: 'auto', size: 5, pattern: 'auto|[0-9]+' }),
      covariance: select('covariance', [['markov', 'markov (from the Markov parameters)'], ['data', 'data (plus the residual resonance)']], 'markov'),
      remove: h('input', { name: 'remove_mode_hz', type: 'number', step: 'any', min: 0, size: 7 }),
      refine: select('refine', [['', "the server's default (oe)"], ['oe', 'oe (output-error refinement)'], ['none', "none (the cover's model)"]], ''),
      uncertainty: h('input', { name: 'uncertainty', type: 'checkbox' }),
      kp: h('input', { name: 'kp', type: 'number', step: 'any', placeholder: "the CSV's kp", size: 8 }),
      name: h('input', { name: 'name', type: 'text', size: 20 }),
    };
    const panel = jobPanel();
    const formEl = h('form', { class: 'form', id: 'identify-form', onsubmit: async (e) => {
      e.preventDefault();
      const params = { method: f.method.value, covariance: f.covariance.value };
      params.order = f.order.value === 'auto' ? 'auto' : Number(f.order.value);
      if (f.markov.value) params.markov = Number(f.markov.value);
      if (f.remove.value) params.remove_mode_hz = Number(f.remove.value);
      if (f.kp.value) params.kp = Number(f.kp.value);
      if (f.refine.value) params.refine = f.refine.value;
      if (f.uncertainty.checked) params.uncertainty = true;
      const req = { kind: 'identify', experiment_id: Number(f.experiment.value), params };
      if (f.family.value) req.family_id = Number(f.family.value);
      if (f.name.value) req.name = f.name.value;
      const job = await runJob(ctx, panel, req).catch(() => null);
      if (job?.status === 'succeeded' && ctx.alive()) location.hash = `#/models/${job.result.model_id}`;
    } },
    field('Experiment', f.experiment), field('Family', f.family), field('Method', f.method),
    field('Markov parameters q', f.markov), field('Order', f.order, 'a number or auto'), field('Covariance', f.covariance),
    field('Remove mode (Hz)', f.remove), field('Refinement', f.refine), field('95 % band', f.uncertainty, 'needs the oe refinement'),
    field('P gain kp (V/deg)', f.kp), field('Name', f.name),
    h('button', { type: 'submit', 'data-write': 'identify', disabled: experiments.length ? null : true }, 'Run identification'));
    view.append(h('section', { class: 'card' }, h('h2', {}, 'Run an identification job'), formEl, panel));
  }
  view.append(h('h2', {}, 'Models'), table(['model', 'source', 'experiment', 'operating point', 'order', 'q', 'method', 'Markov NRMSE', 'family', 'created'],
    models.slice().reverse().map((m) => h('tr', { 'data-id': m.id },
      h('td', {}, h('a', { href: `#/models/${m.id}` }, `${m.id}: ${m.name || ''}`)), h('td', {}, m.source),
      h('td', {}, m.experiment_id ? h('a', { href: `#/experiments/${m.experiment_id}` }, String(m.experiment_id)) : '—'),
      h('td', {}, opPoint(m.operating_point)), h('td', {}, fmt(m.order)), h('td', {}, fmt(m.q)), h('td', {}, m.method || '—'),
      h('td', {}, num(m.fit?.markov_nrmse)),
      h('td', {}, m.family_id ? h('a', { href: `#/families/${m.family_id}` }, String(m.family_id)) : '—'), h('td', {}, date(m.created_at))))));
}

export async function model(view, ctx) {
  const id = ctx.params[0];
  const m = await get(`models/${id}`);
  if (!ctx.alive()) return;
  const fit = m.fit || {};
  const ct = m.continuous?.tf, dt = m.tf;
  view.append(h('h1', {}, `Model ${m.id}: ${m.name || ''}`),
    h('div', { class: 'actions' },
      h('a', { href: `#/design?model=${m.id}` }, 'Design a controller for it'), madeBy(m.job_id),
      m.experiment_id ? h('a', { href: `#/experiments/${m.experiment_id}` }, `experiment ${m.experiment_id}`) : null,
      m.family_id ? h('a', { href: `#/families/${m.family_id}` }, `family ${m.family_id}`) : null),
    h('section', { class: 'card', id: 'model-summary' }, dl([
      ['source', m.source], ['kind', m.kind], ['operating point', opPoint(m.operating_point)],
      ['method', m.method || '—'], ['covariance', m.covariance || '—'],
      ['identified order', h('span', { id: 'model-order', class: 'num', 'data-value': m.order ?? '' }, fmt(m.order))],
      ['states', h('span', { id: 'model-states', class: 'num', 'data-value': m.a?.length ?? '' }, fmt(m.a?.length))],
      ['q (Markov parameters)', h('span', { id: 'model-q', class: 'num', 'data-value': m.q ?? '' }, fmt(m.q))],
      ['Markov NRMSE', h('span', { id: 'fit-markov' }, num(fit.markov_nrmse))],
      ['closed-loop output NRMSE', h('span', { id: 'fit-cl' }, num(fit.closed_loop_output_nrmse))],
      ['eigenvalue gap ratio', num(fit.eigenvalue_gap_ratio)], ['max pole magnitude', num(fit.max_pole_magnitude)],
      ['estimator', fit.estimator || '—'],
      m.refinement ? ['output-error refinement', h('span', { id: 'model-refinement', 'data-status': m.refinement.status, 'data-applied': String(m.refinement.applied) },
        `${m.refinement.status}${m.refinement.applied ? '' : ' (not applied)'}, ${fmt(m.refinement.iterations)} iterations, cost `,
        h('span', { id: 'refinement-initial-cost' }, fmt(m.refinement.initial_cost)), ' → ', h('span', { id: 'refinement-final-cost' }, fmt(m.refinement.final_cost)),
        m.refinement.reason ? `: ${m.refinement.reason}` : '')] : null,
      m.diagnostics?.accuracy ? ['predicted accuracy', h('span', { id: 'model-accuracy', 'data-value': m.diagnostics.accuracy.max_relative_half_width },
        `± ${fmt(100 * m.diagnostics.accuracy.max_relative_half_width)} % (${fmt(100 * m.diagnostics.accuracy.level)} %, worst at ${fmt(m.diagnostics.accuracy.at_hz)} Hz, `
        + `${fmt(m.diagnostics.accuracy.f_lo_hz)}–${fmt(m.diagnostics.accuracy.f_hi_hz)} Hz)`)] : null,
      m.diagnostics?.unresolved_modes?.length ? ['unresolved modes', h('span', { id: 'model-unresolved', class: 'warn' },
        m.diagnostics.unresolved_modes.map((u) => u.kind === 'aliased'
          ? `${fmt(u.frequency_hz)} Hz (damping ${fmt(u.damping)}), seen as ${fmt(u.alias_hz)} Hz`
          : `pole ${fmt(u.pole[0])} rad/s, faster than a tick`).join('; '))] : null,
      ct ? ['G(s)', h('span', { class: 'mono', id: 'tf-continuous' }, `(${poly(ct.num, 's')}) / (${poly(ct.den, 's')})`)] : null,
      dt ? [`G(z), Ts ${fmt(m.ts)} s`, h('span', { class: 'mono', id: 'tf-discrete' }, `(${poly(dt.num, 'z')}) / (${poly(dt.den, 'z')})`)] : null,
      m.residual_resonance !== undefined ? ['residual resonance', m.residual_resonance ?
        `${fmt(m.residual_resonance.frequency_hz)} Hz, damping ${fmt(m.residual_resonance.damping)}` : 'none found'] : null,
      m.removed_mode_hz ? ['removed mode (Hz)', num(m.removed_mode_hz)] : null,
      ['created', date(m.created_at)],
    ])));

  if (m.residual_resonance && !m.removed_mode_hz && auth.can('operator') && m.experiment_id) {
    const panel = jobPanel();
    const source = m.job_id != null ? await get(`jobs/${m.job_id}`).catch(() => null) : null;
    const params = { ...(source?.request?.params || { order: m.order, covariance: m.covariance, method: m.method }),
      remove_mode_hz: m.residual_resonance.frequency_hz };
    view.append(h('section', { class: 'card' }, h('h2', {}, 'Engine-cycle mode'),
      h('p', {}, `The residual shows a resonance at ${fmt(m.residual_resonance.frequency_hz)} Hz (engine cycle rpm/120). Identify again without it:`),
      h('button', { type: 'button', 'data-write': 'remove-mode', onclick: async () => {
        const req = { kind: 'identify', experiment_id: m.experiment_id, params };
        if (m.family_id) req.family_id = m.family_id;
        const job = await runJob(ctx, panel, req).catch(() => null);
        if (job?.status === 'succeeded' && ctx.alive()) location.hash = `#/models/${job.result.model_id}`;
      } }, `Remove the ${fmt(m.residual_resonance.frequency_hz)} Hz mode`), panel));
  }

  const charts = h('div', { class: 'grid2' });
  view.append(charts);
  if (m.markov?.length) {
    const n = Math.min(m.markov.length, m.model_markov?.length ?? m.markov.length);
    const k = Array.from({ length: n }, (_, i) => i);
    const series = [{ label: 'estimated', points: true, color: '#1f5fbf' }];
    const data = [k, m.markov.slice(0, n)];
    if (m.model_markov) { series.push({ label: 'identified model', color: '#c0392b', width: 2 }); data.push(m.model_markov.slice(0, n)); }
    charts.append(chart(ctx, { id: 'plot-markov', title: 'Markov parameters (Fig. 6)', x: { label: 'k (ticks)' }, y: { label: 'deg/V' }, series, data }));
  }
  const ev = m.eigenvalues || m.singular_values;
  if (ev?.length) {
    const k = ev.map((_, i) => i + 1);
    charts.append(chart(ctx, { id: 'plot-order', title: 'Data-matrix eigenvalues and the model order (Fig. 7)', x: { label: 'index' }, y: { label: 'eigenvalue', log: true },
      series: [{ label: m.eigenvalues ? 'eigenvalue' : 'singular value', points: true }], data: [k, ev.map((v) => (v > 0 ? v : null))],
      markers: m.order ? [{ x: m.order + 0.5, label: `order ${m.order}` }] : [] }));
  }
  await modelBode(view, ctx, m);
  if (!ctx.alive()) return;
  const band = uncertaintyCard(ctx, m);
  if (band) view.append(band);
  await validation(view, ctx, m);
  if (!ctx.alive()) return;
  if (m.family_id) {
    const bode = await get(`families/${m.family_id}/bode?f_lo_hz=0.1&f_hi_hz=50&points=200`);
    if (!ctx.alive()) return;
    const fam = await get(`families/${m.family_id}`);
    if (!ctx.alive()) return;
    view.append(h('h2', {}, `Bode of family ${m.family_id} (this model highlighted)`), h('div', { class: 'grid2' }, bodeCharts(ctx, bode, fam, Number(id))));
  }
}

// The model's own Bode (Figs. 8, 10; GET /models/{id}/bode): the stored model as it is (discrete,
// at its output period, for an identified model) or its continuous form, with the engine-cycle
// frequency of its operating point marked as on the family's chart. The domain and the frequency
// range are in the hash (the deep link), the server's defaults where absent; a refusal (422: f_hi_hz
// above a discrete model's Nyquist frequency) is the server's reason beside the form.
const BODE = ['domain', 'f_lo_hz', 'f_hi_hz', 'points'];

async function modelBode(view, ctx, m) {
  const q = ctx.query;
  const domains = ['discrete', 'continuous'].map((d) => h('input', { type: 'radio', name: 'domain', value: d, checked: q.get('domain') === d }));
  const n = (name, placeholder, attrs = {}) => h('input', { name, type: 'number', step: 'any', min: 0, size: 6, placeholder, value: q.get(name) || '', ...attrs });
  const range = { f_lo_hz: n('f_lo_hz', '0.1'), f_hi_hz: n('f_hi_hz', '50'), points: n('points', '200', { step: 1, min: 2, max: 5000 }) };
  const msg = h('div', { id: 'bode-msg', role: 'status' });
  const result = h('div', { id: 'model-bode-result', class: 'grid2', 'data-state': 'none' });
  let figs = [];
  const load = latestRequest(ctx, { path: `models/${m.id}/bode`, result, msg, what: 'Bode', alertId: 'bode-refused',
    clear: () => { for (const f of figs) f.destroy(); figs = []; },
    show: (bode) => {
      for (const d of domains) d.checked = d.value === bode.domain;  // the domain the server drew
      figs = bodePair(ctx, { id: 'plot-model-bode', title: ` (${bode.domain})`, frequencies_hz: bode.frequencies_hz,
        curves: [{ label: `model ${m.id}, ${bode.domain}`, width: 2, magnitude_db: bode.magnitude_db, phase_deg: bode.phase_deg }],
        markers: engineCycleMarkers([bode.operating_point]) });
      result.replaceChildren(...figs);
      result.dataset.domain = bode.domain;
    } });
  const apply = () => {
    const params = new URLSearchParams(BODE.map((k) => [k, k === 'domain' ? domains.find((d) => d.checked)?.value : range[k].value.trim()]).filter(([, x]) => x));
    ctx.updateQuery(Object.fromEntries(BODE.map((k) => [k, params.get(k)])));
    load(params);
  };
  for (const d of domains) d.addEventListener('change', apply);
  const form = h('form', { class: 'form', id: 'bode-form', 'aria-label': 'Bode parameters', onsubmit: (e) => { e.preventDefault(); apply(); } },
    h('fieldset', { class: 'toggle' }, h('legend', {}, 'Domain'), domains.map((d) => h('label', {}, d, ` ${d.value}`))),
    field('from (Hz)', range.f_lo_hz), field('to (Hz)', range.f_hi_hz, "at most Nyquist for the discrete model"), field('points', range.points),
    h('button', { type: 'submit', class: 'secondary' }, 'Draw'));
  view.append(h('section', { class: 'card', id: 'model-bode' }, h('h2', {}, 'Bode of this model (Figs. 8, 10)'),
    h('p', { class: 'muted' }, 'Magnitude and unwrapped phase from the server; the dashed line is the engine-cycle frequency (rpm/120) of the model\'s operating point. Empty fields: the server\'s defaults.'),
    form, msg, result));
  await load(new URLSearchParams(BODE.filter((k) => q.get(k)).map((k) => [k, q.get(k)])));
}

// The band of the identified plant's frequency response (identify with uncertainty: true), as the
// server computed it from the output-error refinement: magnitude in dB, phase in degrees, 0.1-20 Hz.
function uncertaintyCard(ctx, m) {
  const u = m.uncertainty;
  if (!u?.bode?.f_hz?.length) return null;
  const b = u.bode;
  const db = (xs) => xs.map((x) => (x > 0 ? 20 * Math.log10(x) : null));
  const pct = Math.round(u.level * 100);
  const series = [{ label: 'model', color: '#1f5fbf', width: 2 },
    { label: `${pct} % upper`, color: '#9db8e0', width: 1 }, { label: `${pct} % lower`, color: '#9db8e0', width: 1 }];
  const plot = (id, title, y, data) => chart(ctx, { id, title, x: { label: 'f (Hz)', log: true }, y: { label: y }, series,
    data: [b.f_hz, ...data], bands: [{ series: [1, 2], fill: 'rgba(31, 95, 191, 0.18)' }] });
  const how = u.method === 'bootstrap' ? 'a bootstrap of the refinement' : "the delta method on the refinement's Jacobian";
  return h('section', { class: 'card', id: 'model-uncertainty', 'data-level': String(u.level), 'data-method': u.method || '' },
    h('h2', {}, `Uncertainty: the ${pct} % band`),
    h('p', { class: 'muted' }, `The plant's frequency response lies inside the shaded band with ${pct} % confidence (${how}).`),
    h('div', { class: 'grid2' },
      plot('plot-uncertainty-mag', `Magnitude with the ${pct} % band`, 'dB', [db(b.mag), db(b.mag_hi), db(b.mag_lo)]),
      plot('plot-uncertainty-phase', `Phase with the ${pct} % band`, 'deg', [b.phase_deg, b.phase_hi_deg, b.phase_lo_deg])));
}

// Closed-loop validation (Figs. 11-12): the server simulates the model in an experiment's own
// P-controlled loop (GET /models/{id}/validation) and this draws it against what was measured. The
// form asks again for another experiment, settle time or kp (also kept in the hash, so the view
// deep-links); a refusal (4xx) is the server's reason beside the form, which stays to fix it.
const VALIDATION = ['experiment_id', 'settle_s', 'kp'];

async function validation(view, ctx, m) {
  const experiments = await all('experiments');
  if (!ctx.alive()) return;
  const q = ctx.query;
  const f = {
    experiment_id: select('experiment_id', [...(m.experiment_id ? [] : [['', 'choose an experiment']]),
      ...experiments.map((e) => [e.id, `${e.id}: ${e.name || '(unnamed)'} (${opPoint(e.operating_point)}, ${fmt(e.duration_s)} s)`])],
    q.get('experiment_id') || m.experiment_id || ''),
    settle_s: h('input', { name: 'settle_s', type: 'number', step: 'any', min: 0, size: 6, placeholder: '2', value: q.get('settle_s') || '' }),
    kp: h('input', { name: 'kp', type: 'number', step: 'any', size: 8, placeholder: "the experiment's", value: q.get('kp') || '' }),
  };
  const msg = h('div', { id: 'validation-msg', role: 'status' });
  const result = h('div', { id: 'validation-result', 'data-state': 'none' });
  let fig = null;
  const load = latestRequest(ctx, { path: `models/${m.id}/validation`, result, msg, what: 'Validation', alertId: 'validation-refused',
    clear: () => { fig?.destroy(); fig = null; },
    show: (v) => {
      const t0 = v.y_time[0], t1 = v.y_time[v.y_time.length - 1];
      const settleAt = t0 + v.settle_s;
      fig = chart(ctx, { id: 'plot-validation', title: `Closed-loop validation on experiment ${v.experiment_id} (Figs. 11-12)`,
        x: { label: 'time (s)' }, y: { label: 'cam phase (deg)' }, height: 300,
        series: [{ label: 'reference r', color: '#b8bfc6', width: 1 }, { label: 'measured y', color: '#1f5fbf' }, { label: 'model y', color: '#c0392b', width: 2 }],
        data: [v.y_time, v.r, v.y_measured, v.y_model],
        markers: settleAt > t0 && settleAt < t1 ? [{ x: settleAt, label: `settle ${fmt(v.settle_s)} s` }] : [] });
      result.replaceChildren(dl([
        ['experiment', h('a', { href: `#/experiments/${v.experiment_id}`, id: 'validation-experiment' }, String(v.experiment_id))],
        ['P gain kp (V/deg)', h('span', { id: 'validation-kp' }, num(v.kp))],
        ['settle time (s)', h('span', { id: 'validation-settle' }, num(v.settle_s))],
        ['output NRMSE after the settle time', h('span', { id: 'validation-nrmse' }, num(v.nrmse))],
        ['output offset (deg)', h('span', { id: 'validation-offset' }, num(v.output_offset))],
        ['samples compared', h('span', { id: 'validation-compared' }, num(v.compared))],
      ]), fig);
      result.dataset.experiment = String(v.experiment_id);
    } });
  const form = h('form', { class: 'form', id: 'validation-form', 'aria-label': 'Validation parameters', onsubmit: (e) => {
    e.preventDefault();
    const params = new URLSearchParams(VALIDATION.map((k) => [k, f[k].value.trim()]).filter(([, x]) => x));
    ctx.updateQuery(Object.fromEntries(VALIDATION.map((k) => [k, params.get(k)])));
    load(params);
  } }, field('Experiment', f.experiment_id), field('Settle time (s)', f.settle_s, 'not compared before; 2 s if empty'),
  field('P gain kp (V/deg)', f.kp, "empty: the experiment's"), h('button', { type: 'submit', class: 'secondary' }, 'Compare'));
  view.append(h('section', { class: 'card', id: 'model-validation' },
    h('h2', {}, 'Closed-loop validation (Figs. 11-12)'),
    h('p', { class: 'muted' }, "The model in the experiment's own P-controlled loop, simulated by the server, against the measured output. Drag across the chart to zoom in on a stretch of it."),
    form, msg, result));
  // The deep link's parameters, else the server's defaults (the model's own experiment).
  const initial = new URLSearchParams(VALIDATION.filter((k) => q.get(k)).map((k) => [k, q.get(k)]));
  if (initial.get('experiment_id') || m.experiment_id) await load(initial);
  else msg.replaceChildren(h('p', { class: 'muted' }, 'This model has no experiment of its own: choose one to compare it with.'));
}

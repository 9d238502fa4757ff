// Design: the OCC form (variant, Wp, V, R, Ybar, domain, bench period, update rule) and the PI form;
// one controller: the job that made it, iteration history, transfer functions, poles, and
// sampled-loop analyses (margins, poles, step metrics, the simulated step's r/y and u) on the nominal
// model and on every member of its family, whose sampled steps are also overlaid on one chart.
import { h, fmt, num, date, opPoint, dl, table, field, select, poly, complex, status } from '../dom.js';
import { get, all, post, auth } from '../api.js';
import { chart, join } from '../plot.js';
import { jobPanel, runJob, madeBy } from '../jobui.js';

const VARIANTS = [['single', 'single (Eq. 29)'], ['integrator', 'integrator (Eq. 30)'], ['dual_input', 'dual input (Eq. 31)']];

function numbers(s) { return s.split(/[ ,]+/).filter(Boolean).map(Number); }

export async function form(view, ctx) {
  const [models, controllers] = await Promise.all([all('models'), all('controllers')]);
  if (!ctx.alive()) return;
  view.append(h('h1', {}, 'Controller design'));
  const modelOptions = models.slice().reverse().map((m) => [m.id, `${m.id}: ${m.name || ''} (${opPoint(m.operating_point)}, order ${fmt(m.order)})`]);
  if (auth.can('operator')) {
    const occ = {
      model: select('model_id', modelOptions, ctx.query.get('model')),
      variant: select('variant', VARIANTS, 'dual_input'),
      domain: select('domain', [['discrete', 'discrete (the stored model)'], ['continuous', 'continuous form']], 'continuous'),
      wp: h('input', { name: 'wp', type: 'number', step: 'any', value: '1', size: 6 }),
      v: h('input', { name: 'v', type: 'number', step: 'any', value: '0.01', size: 6 }),
      r: h('input', { name: 'r', type: 'text', value: '1, 20', size: 8 }),
      ybar: h('input', { name: 'ybar', type: 'number', step: 'any', value: '200', size: 7 }),
      ts: h('input', { name: 'bench_ts', type: 'number', step: 'any', value: '0.005', size: 7 }),
      update: select('update', [['secant', 'secant (default)'], ['fixed', 'fixed: q ← q (Y/Ȳ)^α']], 'secant'),
      alpha: h('input', { name: 'alpha', type: 'number', step: 'any', placeholder: '1', size: 5 }),
      name: h('input', { name: 'name', size: 18 }),
    };
    occ.variant.addEventListener('change', () => { occ.r.value = occ.variant.value === 'dual_input' ? '1, 20' : '1'; });
    const occPanel = jobPanel();
    const submit = async (panel, req) => {
      const job = await runJob(ctx, panel, req).catch(() => null);
      if (job?.status === 'succeeded' && ctx.alive()) location.hash = `#/controllers/${job.result.controller_id}`;
    };
    view.append(h('section', { class: 'card' }, h('h2', {}, 'OCC design'),
      h('form', { class: 'form', id: 'occ-form', onsubmit: (e) => {
        e.preventDefault();
        const params = { variant: occ.variant.value, domain: occ.domain.value, wp: Number(occ.wp.value), v: Number(occ.v.value),
          r: numbers(occ.r.value), ybar: Number(occ.ybar.value), bench_ts: Number(occ.ts.value), update: occ.update.value };
        if (occ.alpha.value) params.alpha = Number(occ.alpha.value);
        const req = { kind: 'design', model_id: Number(occ.model.value), params };
        if (occ.name.value) req.name = occ.name.value;
        submit(occPanel, req);
      } }, field('Model', occ.model), field('Variant', occ.variant), field('Domain', occ.domain), field('Wp', occ.wp), field('V', occ.v),
      field('R', occ.r, 'one entry, two for dual input'), field('Ȳ (deg²)', occ.ybar), field('bench period ts (s)', occ.ts),
      field('Update rule', occ.update), field('α', occ.alpha), field('Name', occ.name),
      h('button', { type: 'submit', 'data-write': 'design', disabled: models.length ? null : true }, 'Design OCC controller')), occPanel));

    const pi = {
      model: select('model_id', modelOptions, ctx.query.get('model')),
      kp: h('input', { name: 'kp', type: 'number', step: 'any', value: '0.2', size: 6 }),
      ki: h('input', { name: 'ki', type: 'number', step: 'any', value: '0.1', size: 6 }),
      name: h('input', { name: 'name', size: 18 }),
    };
    const piPanel = jobPanel();
    view.append(h('section', { class: 'card' }, h('h2', {}, 'PI controller'),
      h('form', { class: 'form', id: 'pi-form', onsubmit: (e) => {
        e.preventDefault();
        const req = { kind: 'design', model_id: Number(pi.model.value), params: { variant: 'pi', kp: Number(pi.kp.value), ki: Number(pi.ki.value) } };
        if (pi.name.value) req.name = pi.name.value;
        submit(piPanel, req);
      } }, field('Model', pi.model), field('Kp (V/deg)', pi.kp), field('Ki (V/deg/s)', pi.ki), field('Name', pi.name),
      h('button', { type: 'submit', 'data-write': 'design-pi', disabled: models.length ? null : true }, 'Design PI controller')), piPanel));
  }
  view.append(h('h2', {}, 'Controllers'), table(['controller', 'kind', 'model', 'verdict', 'created'],
    controllers.slice().reverse().map((c) => h('tr', { 'data-id': c.id },
      h('td', {}, h('a', { href: `#/controllers/${c.id}` }, `${c.id}: ${c.name || ''}`)), h('td', {}, c.kind),
      h('td', {}, c.model_id ? h('a', { href: `#/models/${c.model_id}` }, String(c.model_id)) : '—'),
      h('td', {}, c.design?.verdict ? status(c.design.verdict) : '—'), h('td', {}, date(c.created_at))))));
}

function tf(m, v) { return m?.tf ? `(${poly(m.tf.num, v)}) / (${poly(m.tf.den, v)})` : '—'; }

export async function controller(view, ctx) {
  const id = Number(ctx.params[0]);
  const c = await get(`controllers/${id}`);
  if (!ctx.alive()) return;
  const d = c.design || {};
  view.append(h('h1', {}, `Controller ${c.id}: ${c.name || ''}`),
    c.job_id != null ? h('div', { class: 'actions' }, madeBy(c.job_id)) : '',
    h('section', { class: 'card', id: 'controller-summary' }, dl([
      ['kind', c.kind], ['source', c.source],
      ['model', c.model_id ? h('a', { href: `#/models/${c.model_id}` }, `model ${c.model_id}`) : '—'],
      ['limits (V)', c.limits ? `${fmt(c.limits.u_min)} … ${fmt(c.limits.u_max)}` : '—'],
      d.verdict ? ['verdict', h('span', { id: 'design-verdict' }, status(d.verdict))] : null,
      d.cost !== undefined ? ['cost', h('span', { id: 'design-cost' }, num(d.cost))] : null,
      d.q ? ['output weight q', h('span', { id: 'design-q' }, d.q.map((x) => num(x)))] : null,
      d.y ? ['achieved Y (deg²)', h('span', { id: 'design-y' }, d.y.flat().map((x) => num(x)))] : null,
      d.ybar ? ['Ȳ (deg²)', d.ybar.map((x) => fmt(x)).join(', ')] : null,
      d.iterations ? ['iterations', h('span', { id: 'design-iterations', 'data-value': d.iterations.length }, String(d.iterations.length))] : null,
      d.update ? ['update rule', d.update] : null,
      d.kp !== undefined ? ['Kp', num(d.kp)] : null, d.ki !== undefined ? ['Ki', num(d.ki)] : null,
      ['K(s)', h('span', { class: 'mono', id: 'k-continuous' }, tf(c.continuous, 's'))],
      ['K(z)', h('span', { class: 'mono', id: 'k-discrete' }, `${tf(c.discrete, 'z')}${c.discrete?.ts ? `, Ts ${fmt(c.discrete.ts)} s` : ''}`)],
      d.closed_loop_poles ? ['closed-loop poles (design)', h('span', { class: 'mono', id: 'design-poles' }, d.closed_loop_poles.map(complex).join(', '))] : null,
      ['created', date(c.created_at)],
    ])));
  if (d.iterations?.length) {
    const k = d.iterations.map((_, i) => i + 1);
    const charts = h('div', { class: 'grid2' });
    const ybar = d.ybar?.[0];
    charts.append(
      chart(ctx, { id: 'plot-iter-y', title: 'Achieved output variance per iteration', x: { label: 'iteration', integer: true }, y: { label: 'Y (deg²)', log: true },
        series: [{ label: 'Y', points: true }, ...(ybar ? [{ label: 'Ȳ', color: '#b9770e', dash: [6, 4] }] : [])],
        data: [k, d.iterations.map((it) => it.y?.[0]?.[0] ?? null), ...(ybar ? [k.map(() => ybar)] : [])] }),
      chart(ctx, { id: 'plot-iter-q', title: 'Output weight q per iteration', x: { label: 'iteration', integer: true }, y: { label: 'q', log: true },
        series: [{ label: 'q', points: true, color: '#1e8449' }], data: [k, d.iterations.map((it) => it.q?.[0] ?? null)] }));
    view.append(h('h2', {}, 'Iteration history'), charts,
      table(['iteration', 'q', 'Y (deg²)', 'U (V²)'], d.iterations.map((it, i) => h('tr', {},
        h('td', {}, String(i + 1)), h('td', {}, (it.q || []).map((x) => num(x))), h('td', {}, (it.y || []).flat().map((x) => num(x))),
        h('td', {}, (it.u || []).map((row) => row.map((x) => fmt(x)).join('  ')).join(' ; ')))), { id: 'iterations' }));
  }

  view.append(await deploySection(c, ctx));

  // Analyses: stored analyze jobs of this controller, and a form for new ones.
  const section = h('section', { id: 'analyses' });
  view.append(h('h2', {}, 'Loop analysis (sampled bench loop, step)'), section);
  const model = c.model_id ? await get(`models/${c.model_id}`).catch(() => null) : null;
  const family = model?.family_id ? await get(`families/${model.family_id}`).catch(() => null) : null;
  if (!ctx.alive()) return;
  if (auth.can('operator') && c.model_id) {
    const f = {
      model: select('model_id', [[c.model_id, `model ${c.model_id} (design model)`],
        ...(family?.models || []).filter((m) => m.id !== c.model_id).map((m) => [m.id, `model ${m.id} (${opPoint(m.operating_point)})`])], c.model_id),
      step: h('input', { name: 'step', type: 'number', step: 'any', value: '20', size: 5 }),
      ratio: h('input', { name: 'ratio', type: 'number', step: 1, min: 1, value: '4', size: 4 }),
      quant: h('input', { name: 'quant', type: 'number', step: 'any', min: 0, value: '1', size: 4 }),
      u0: h('input', { name: 'u0', type: 'number', step: 'any', value: '2.5', size: 4 }),
      duration: h('input', { name: 'duration', type: 'number', step: 'any', value: '3', size: 4 }),
    };
    const panel = jobPanel();
    const params = () => ({ step: Number(f.step.value), sampled: true, ratio: Number(f.ratio.value), quant: Number(f.quant.value),
      u0: Number(f.u0.value), duration: Number(f.duration.value), trajectory: true });
    const reload = () => { if (ctx.alive()) window.dispatchEvent(new HashChangeEvent('hashchange')); };
    section.append(h('form', { class: 'form', id: 'analyze-form', onsubmit: async (e) => {
      e.preventDefault();
      const job = await runJob(ctx, panel, { kind: 'analyze', model_id: Number(f.model.value), controller_id: id, params: params() }).catch(() => null);
      if (job?.status === 'succeeded') reload();
    } }, field('On model', f.model), field('step (deg)', f.step), field('measurement ratio', f.ratio), field('quantisation (deg)', f.quant),
    field('u0 (V)', f.u0), field('duration (s)', f.duration),
    h('button', { type: 'submit', 'data-write': 'analyze' }, 'Analyze'),
    family?.models?.length > 1 ? h('button', { type: 'button', class: 'secondary', 'data-write': 'analyze-family', onclick: async () => {
      for (const m of family.models) {
        const job = await runJob(ctx, panel, { kind: 'analyze', model_id: m.id, controller_id: id, params: params() }).catch(() => null);
        if (!job || job.status !== 'succeeded' || !ctx.alive()) return;
      }
      reload();
    } }, 'Analyze on every family member') : null), panel);
  }
  const jobs = (await all('jobs?kind=analyze&status=succeeded')).filter((j) => j.request?.controller_id === id).reverse();
  if (!ctx.alive()) return;
  const members = Object.fromEntries((family?.models || []).map((m) => [m.id, m]));
  if (!jobs.length) section.append(h('p', { class: 'muted' }, 'No analysis yet.'));
  const overlay = familySteps(ctx, jobs, family);
  if (overlay) section.append(overlay);
  for (const j of jobs) section.append(analysisCard(ctx, j, members, family?.nominal_model_id));
}

const stepAxis = { x: { label: 't (s)' }, height: 200 };
const R_SERIES = { label: 'r', color: '#566573', dash: [6, 4], width: 1 };

// One loop's simulated step (its trajectory {t, r, y, u, stride}): r and y, and u, against t.
function stepCharts(ctx, id, what, trajectory, uLabel) {
  const { t, r, y, u, stride } = trajectory;
  const every = stride > 1 ? `, every ${stride}th sample` : '';
  return [
    chart(ctx, { id: `plot-step-${id}`, title: `${what}: reference r and cam phase y${every}`, ...stepAxis, y: { label: 'deg' },
      series: [R_SERIES, { label: 'y', color: '#1f5fbf' }], data: [t, r, y] }),
    chart(ctx, { id: `plot-u-${id}`, title: `${what}: command u${every}`, ...stepAxis, y: { label: uLabel },
      series: [{ label: 'u', color: '#1e8449' }], data: [t, u] }),
  ];
}

// "Analyze on every family member": the members' sampled steps on one chart. The analyses shown
// are those with the same parameters that cover the most members (the newest such set; one per
// member, its newest).
function familySteps(ctx, jobs, family) {
  if (!(family?.models?.length > 1)) return null;
  const members = new Set(family.models.map((m) => m.id));
  const key = (j) => JSON.stringify(Object.entries(j.request?.params || {}).sort(([a], [b]) => (a < b ? -1 : 1)));
  const groups = new Map();  // params -> model id -> job, newest first
  for (const j of jobs) {
    const mid = j.result.model_id;
    if (!j.result.analysis.sampled?.trajectory || !members.has(mid)) continue;
    if (!groups.has(key(j))) groups.set(key(j), new Map());
    const g = groups.get(key(j));
    if (!g.has(mid)) g.set(mid, j);
  }
  const best = [...groups.values()].reduce((b, g) => (!b || g.size > b.size ? g : b), null);
  if (!best || best.size < 2) return null;
  const runs = family.models.filter((m) => best.has(m.id)).map((m) => ({ m, job: best.get(m.id), tr: best.get(m.id).result.analysis.sampled.trajectory }));
  const label = (m) => `model ${m.id}, ${opPoint(m.operating_point)}${m.id === family.nominal_model_id ? ' (nominal)' : ''}`;
  return h('section', { class: 'card', id: 'family-steps', 'data-jobs': runs.map(({ job }) => job.id).join(' ') },
    h('h3', {}, `Sampled bench-loop step on every family member (${runs.length} models)`),
    h('p', { class: 'muted' }, `Step ${fmt(runs[0].job.result.analysis.step?.amplitude_deg ?? runs[0].job.request.params?.step)} deg; jobs `,
      runs.map(({ job }, i) => [i ? ', ' : '', h('a', { href: `#/jobs/${job.id}` }, String(job.id))]), '.'),
    h('div', { class: 'grid2' },
      chart(ctx, { id: 'plot-family-step', title: 'Cam phase y on every member, and the reference r', ...stepAxis, height: 260, y: { label: 'deg' },
        series: [...runs.map(({ m }) => ({ label: `y ${label(m)}` })), R_SERIES],
        data: join([...runs.map(({ tr }) => [tr.t, tr.y]), [runs[0].tr.t, runs[0].tr.r]]) }),
      chart(ctx, { id: 'plot-family-u', title: 'Command u on every member', ...stepAxis, height: 260, y: { label: 'u (V)' },
        series: runs.map(({ m }) => ({ label: `u ${label(m)}` })), data: join(runs.map(({ tr }) => [tr.t, tr.u])) })));
}

const METRICS = [
  ['overshoot_deg', 'overshoot (deg)'], ['overshoot_percent', 'overshoot (%)'], ['rise_time_10_90_s', 'rise 10–90 % (s)'],
  ['settling_time_s', 'settling (s)'], ['final_value_deg', 'final value (deg)'],
];

export function analysisCard(ctx, job, members = {}, nominalId) {
  const a = job.result.analysis;
  const mid = job.result.model_id;
  const op = members[mid]?.operating_point;
  const loop = a.sampled?.loop || a.loop || {};
  const rows = [];
  for (const [label, part] of [['linear loop', a.step?.metrics], ['sampled bench loop', a.sampled?.metrics]]) {
    if (!part) continue;
    rows.push(h('tr', {}, h('th', { scope: 'row' }, label), METRICS.map(([k]) => h('td', { 'data-metric': `${label === 'linear loop' ? 'linear' : 'sampled'}.${k}` }, num(part[k]))),
      h('td', { 'data-metric': `${label === 'linear loop' ? 'linear' : 'sampled'}.int_abs_u` }, num(part.effort?.int_abs_u)),
      h('td', {}, num(part.effort?.u_peak))));
  }
  return h('section', { class: 'card analysis', id: `analysis-${job.id}`, 'data-job': job.id },
    h('h3', {}, `Job ${job.id}: on model ${mid}${mid === nominalId ? ' (nominal)' : ''}${op ? `, ${opPoint(op)}` : ''}`),
    dl([
      ['loop stable', h('span', { 'data-metric': 'loop.stable' }, status(loop.stable ? 'yes' : 'no'))],
      a.sampled?.multirate ? ['bench loop (held measurement)', h('span', { 'data-metric': 'multirate.spectral_radius' },
        `${a.sampled.multirate.stable ? 'stable' : 'unstable'}, spectral radius ${fmt(a.sampled.multirate.spectral_radius)} over ${fmt(a.sampled.multirate.period_s)} s`)] : null,
      ['gain margin (dB)', h('span', { 'data-metric': 'loop.gain_margin_db' }, num(loop.gain_margin_db))],
      ['phase margin (deg)', h('span', { 'data-metric': 'loop.phase_margin_deg' }, num(loop.phase_margin_deg))],
      ['delay margin (s)', h('span', { 'data-metric': 'loop.delay_margin_s' }, num(loop.delay_margin_s))],
      ['gain crossover (rad/s)', num(loop.gain_crossover_rad_s)],
      loop.closed_loop_poles ? ['closed-loop poles', h('span', { class: 'mono' }, loop.closed_loop_poles.map(complex).join(', '))] : null,
    ]),
    h('div', { class: 'table-wrap' }, h('table', { class: 'metrics' },
      h('thead', {}, h('tr', {}, h('th', { scope: 'col' }, `step ${fmt(a.step?.amplitude_deg)} deg`), METRICS.map(([, l]) => h('th', { scope: 'col' }, l)),
        h('th', { scope: 'col' }, '∫|u − u_ref| dt (V s)'), h('th', { scope: 'col' }, 'peak |u − u_ref| (V)'))),
      h('tbody', {}, rows))),
    stepPlots(ctx, job));
}

// The steps of the sampled bench loop (absolute u) and of the linear loop (u about the operating
// point), when the analysis was asked with trajectory: true.
function stepPlots(ctx, job) {
  const a = job.result.analysis;
  const loops = [['sampled', 'Sampled bench loop', a.sampled, 'u (V)'], ['linear', 'Linear loop', a.step, 'u − u_ref (V)']]
    .filter(([, , part]) => part?.trajectory);
  if (!loops.length) {
    return h('p', { class: 'muted no-trajectory' }, job.request?.params?.trajectory ? 'No simulated step in this analysis (an unstable linear loop and no sampled loop).'
      : 'Stored without its step trajectory (an analysis asked without trajectory, or from before they were kept): metrics only. Analyze again to plot the step.');
  }
  return h('div', { class: 'grid2 steps' }, loops.flatMap(([k, what, part, uLabel]) => stepCharts(ctx, `${job.id}-${k}`, what, part.trajectory, uLabel)));
}

// The validation verdict (any role) and deploy to a bench (operator). POST .../validate is the
// server's dry run of the pre-deploy checks on every model of the family (sampled bench loop
// stable, margins above the minima). Deploy shows that verdict first and sends nothing until a
// passing verdict is confirmed; the server checks again on deploy (422 naming the model).
async function deploySection(c, ctx) {
  const writer = auth.can('operator');
  const benches = writer ? await all('benches') : [];
  const out = h('section', { class: 'card', id: 'deploy' }, h('h2', {}, writer ? 'Validate and deploy to a bench' : 'Validation on the family'));
  const msg = h('div', { role: 'status', id: 'deploy-result' });
  const say = (cls, text, ...rest) => msg.replaceChildren(h('p', { class: `msg ${cls}`, role: cls === 'error' ? 'alert' : null }, text), ...rest.filter(Boolean));
  async function verdict() {
    say('info', 'validating on every model of the family…');
    try {
      const v = await post(`controllers/${c.id}/validate`, {});
      return ctx.alive() ? v : null;
    } catch (err) {
      if (ctx.alive()) say('error', `Validation failed: ${err.message}`);
      return null;
    }
  }
  const check = h('button', { type: 'button', class: 'secondary', id: 'validate', onclick: async () => {
    const v = await verdict();
    if (v) say(v.passed ? 'ok' : 'error', v.passed ? 'Validation passed on every model of the family.' : `Validation failed: ${v.failure}`, validationTable(v));
  } }, 'Validate on the family');
  if (!writer || !benches.length) {
    out.append(h('div', { class: 'actions' }, check), writer ? h('p', { class: 'muted' }, 'No bench is registered to deploy to.') : null, msg);
    return out;
  }
  const bench = select('bench_id', benches.map((b) => [b.id, `${b.id}: ${b.name} (${b.status || 'unknown'})`]), '');
  async function send(benchId) {
    say('info', `sending to bench ${benchId}…`);
    try {
      const r = await post(`controllers/${c.id}/deploy`, { bench_id: benchId });
      if (!ctx.alive()) return;
      say('ok', `Validated and sent: deployment ${r.id} (version ${r.version}), ${r.status}.`, validationTable(r.validation));
    } catch (err) {
      if (!ctx.alive()) return;
      say('error', err.status === 422 ? `Refused by validation, nothing was sent: ${err.message}` : `Deploy failed: ${err.message}`,
        validationTable(err.problem?.validation));
    }
  }
  out.append(h('form', { class: 'form', onsubmit: async (e) => {
    e.preventDefault();
    const benchId = Number(bench.value);
    const v = await verdict();
    if (!v) return;
    if (!v.passed) { say('error', `Refused by validation, nothing was sent: ${v.failure}`, validationTable(v)); return; }
    const go = h('button', { type: 'button', id: 'deploy-send', 'data-write': 'deploy-send', onclick: () => send(benchId) }, `Send to bench ${benchId}`);
    say('ok', `Validation passed on every model of the family. Nothing is sent yet: confirm to deploy to bench ${benchId}.`, validationTable(v), go);
    go.focus();
  } }, field('Bench', bench), h('button', { type: 'submit', 'data-write': 'deploy' }, 'Deploy'), check), msg);
  return out;
}

// The server's validation report: the sampled bench loop and the margins on every model.
function validationTable(v) {
  if (!v?.models) return null;
  return h('div', {}, h('p', {}, `Minima: gain margin ${fmt(v.minima?.gain_margin_db)} dB, phase margin ${fmt(v.minima?.phase_margin_deg)} deg.`),
    table(['model', 'rpm', 'bench loop', 'spectral radius', 'gain margin (dB)', 'phase margin (deg)', 'verdict'],
      v.models.map((m) => h('tr', { 'data-model': m.id, 'data-passed': String(m.passed) },
        h('td', {}, h('a', { href: `#/models/${m.id}` }, `${m.id}: ${m.name || ''}`)), h('td', {}, fmt(m.rpm)),
        h('td', {}, m.stable ? 'stable' : 'unstable'), h('td', { 'data-metric': 'spectral_radius' }, num(m.spectral_radius)),
        h('td', { 'data-metric': 'gain_margin_db' }, num(m.gain_margin_db)), h('td', { 'data-metric': 'phase_margin_deg' }, num(m.phase_margin_deg)),
        h('td', {}, m.passed ? status('yes') : h('span', {}, status('no'), ' ', m.reason)))), { id: 'validation' }));
}

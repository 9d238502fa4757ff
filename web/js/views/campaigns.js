// Comparison: the bench campaigns (api/campaign.md). The list with each campaign's step progress;
// one campaign with its steps (polled while it runs) and, once a compare job has built it, its
// report: Table 3 (PI against OCC at every operating point), the step overlays (Fig. 17), the
// control effort (Fig. 18), the family's Bode (Fig. 13), the designs with their validation and OCC
// iteration history. Every number comes from the report; every cell links to where it came from.
import { h, append, fmt, num, date, dl, table, status, csvCell, download } from '../dom.js';
import { get, auth } from '../api.js';
import { chart, join } from '../plot.js';
import { jobPanel, runJob } from '../jobui.js';

const POLL_MS = 2000;
// The order in which vvtctl campaign records its steps (the step key's first part).
const PHASES = ['family', 'identify', 'nominal', 'design', 'validate', 'step', 'compare'];
const METRICS = [
  ['overshoot_deg', 'overshoot (deg)'], ['settling_s', 'settling (s)'], ['rise_s', 'rise (s)'], ['effort_vs', 'effort (V\u00a0s)'],
];
const SIDES = [['advance', 'Advance'], ['retard', 'Retard']];
// Where an id in a step result links to.
const ID_LINKS = {
  experiment_id: 'experiments', model_id: 'models', model4_id: 'models', controller_id: 'controllers', job_id: 'jobs',
  family_id: 'families', bench_id: 'benches',
};

function counts(steps) {
  const n = { done: 0, started: 0, failed: 0, total: 0 };
  for (const s of Object.values(steps || {})) { n.total++; if (s.status in n) n[s.status]++; }
  return n;
}

// Finished: the report exists and no recorded step is still started or failed.
const finished = (c) => Boolean(c.has_report) && Object.values(c.steps || {}).every((s) => s.status === 'done');

function countsText(n) {
  if (!n.total) return 'no steps recorded yet';
  return [`${n.done} of ${n.total} done`, n.started ? `${n.started} started` : null, n.failed ? `${n.failed} failed` : null].filter(Boolean).join(' · ');
}

// replaceChildren for h()-style children (arrays flattened, null and false left out).
function fill(el, children) { el.replaceChildren(); return append(el, children); }

const phaseOf = (key) => key.split(':')[0];
function sortedSteps(steps) {
  const rank = (k) => { const i = PHASES.indexOf(phaseOf(k)); return i < 0 ? PHASES.length : i; };
  return Object.entries(steps || {}).sort(([a], [b]) => rank(a) - rank(b) || a.localeCompare(b, 'en', { numeric: true }));
}

function idLink(key, value) {
  const where = ID_LINKS[key];
  const text = `${key.replace(/_id$/, '').replace('model4', 'model (4th order)')} ${value}`;
  return where && Number.isInteger(value) ? h('a', { href: `#/${where}/${value}` }, text) : text;
}

// The ids and scalar values of a step result (nested objects, such as a validation report, as a summary).
function resultCell(result) {
  const parts = [];
  for (const [k, v] of Object.entries(result || {})) {
    if (/_id$/.test(k) && v != null) parts.push(idLink(k, v));
    else if (v === null || typeof v !== 'object') parts.push(`${k} ${fmt(v)}`);
  }
  const out = [];
  parts.forEach((p, i) => { if (i) out.push(', '); out.push(p); });
  return out.length ? out : '—';
}

// The options the campaign was started with (vvtctl stores its points and hold); others as JSON.
function configRows(config) {
  const { points, hold_s: hold, ...rest } = config;
  const rows = [];
  if (Array.isArray(points)) rows.push(['operating points', points.map((p) => (Array.isArray(p) ? `${fmt(p[0])} rpm, ${fmt(p[1])} psi` : JSON.stringify(p))).join('; ')]);
  else if (points != null) rows.push(['operating points', String(points)]);
  if (hold != null) rows.push(['hold per step (s)', fmt(hold)]);
  if (Object.keys(rest).length) rows.push(['options', h('code', { id: 'campaign-config' }, JSON.stringify(rest))]);
  return rows;
}

// Shown again every two seconds while a campaign runs, but never under the keyboard focus.
function focusedIn(el) {
  return el.contains(document.activeElement) && document.activeElement !== document.body;
}

// A scope for the charts of a part of the page that is drawn again (its uPlots are freed then).
function subScope(ctx) {
  let fns = [];
  const scope = { alive: ctx.alive, onLeave: (fn) => fns.push(fn), reset: () => { for (const fn of fns.splice(0)) { try { fn(); } catch { /* gone */ } } } };
  ctx.onLeave(() => scope.reset());
  return scope;
}

export async function list(view, ctx) {
  const limit = 100;
  const page = await get(`campaigns?limit=${limit}`);
  // The list has no steps: each campaign is read for them (only those still running on a refresh).
  const items = await Promise.all(page.items.map((c) => (c.steps ? c : get(`campaigns/${c.id}`).catch(() => c))));
  if (!ctx.alive()) return;
  const body = h('tbody');
  const note = h('p', { class: 'muted', id: 'campaign-count' });
  view.append(h('h1', {}, 'Comparison: bench campaigns'),
    h('p', {}, 'A campaign is the paper’s study run through the benches with ', h('code', {}, 'vvtctl campaign'),
      ': identification, designs, validation, PI and OCC step tests at every operating point, and the comparison report (Table 3, Figs. 13, 17, 18).'),
    h('p', {}, 'The ', h('a', { href: '#/compare', id: 'link-analyze-compare' }, 'simulated comparison of stored analyze jobs'),
      ' (the sampled bench loop on the models, no bench) is still there.'),
    note,
    h('div', { class: 'table-wrap' }, h('table', { id: 'campaigns' },
      h('thead', {}, h('tr', {}, ['campaign', 'name', 'created', 'steps', 'report'].map((x) => h('th', { scope: 'col' }, x)))), body)));
  let timer = null;
  ctx.onLeave(() => clearTimeout(timer));
  function render() {
    body.replaceChildren(...(items.length ? items.map((c) => {
      const n = counts(c.steps);
      return h('tr', { 'data-id': c.id, 'data-done': n.done, 'data-total': n.total, 'data-report': c.has_report ? '1' : '0' },
        h('td', {}, h('a', { href: `#/campaigns/${c.id}` }, String(c.id))),
        h('td', {}, h('a', { href: `#/campaigns/${c.id}` }, c.name || '(unnamed)')),
        h('td', {}, date(c.created_at)),
        h('td', { class: 'steps' }, c.steps ? countsText(n) : '—', n.started ? [' ', status('running')] : null, n.failed ? [' ', status('failed')] : null),
        h('td', {}, c.has_report ? [h('a', { href: `#/campaigns/${c.id}` }, 'Table 3'), c.report_job_id ? [' (', h('a', { href: `#/jobs/${c.report_job_id}` }, `job ${c.report_job_id}`), ')'] : null] : 'not built yet'));
    }) : [h('tr', {}, h('td', { colspan: 5, class: 'empty' }, 'no campaigns yet: vvtctl campaign runs one'))]));
    note.textContent = page.total > items.length ? `the ${items.length} most recent of ${page.total} campaigns` : `${items.length} campaign${items.length === 1 ? '' : 's'}`;
  }
  async function refresh() {
    if (focusedIn(body)) { timer = setTimeout(refresh, POLL_MS); return; }
    const running = items.filter((c) => !finished(c));
    await Promise.all(running.map(async (c) => {
      const next = await get(`campaigns/${c.id}`).catch(() => null);
      if (next) items[items.indexOf(c)] = next;
    }));
    if (!ctx.alive()) return;
    render();
    schedule();
  }
  function schedule() { if (ctx.alive() && items.some((c) => !finished(c))) timer = setTimeout(refresh, POLL_MS); }
  render();
  schedule();
}

export async function one(view, ctx) {
  const id = Number(ctx.params[0]);
  let c = await get(`campaigns/${id}`);
  let report = c.has_report ? await get(`campaigns/${id}/report`) : null;
  if (!ctx.alive()) return;
  const summary = h('section', { class: 'card', id: 'campaign-summary' });
  const progress = h('section', { class: 'card', id: 'campaign-progress', 'aria-labelledby': 'campaign-progress-h' });
  const stepsBox = h('details', { id: 'campaign-steps', open: !finished(c) });
  const reportBox = h('div', { id: 'campaign-report' });
  const panel = jobPanel();
  const scope = subScope(ctx);
  const rebuild = auth.can('operator') ? h('button', { type: 'button', id: 'rebuild-report', 'data-write': 'rebuild', onclick: () => rebuildReport() }, '') : null;
  append(view, [h('h1', {}, `Campaign ${c.id}: ${c.name || ''}`), summary,
    rebuild ? h('div', { class: 'actions' }, rebuild) : null, panel, progress, reportBox]);
  const counter = h('p', { id: 'campaign-counts' });
  progress.append(h('h2', { id: 'campaign-progress-h' }, 'Steps'), counter, stepsBox);

  function renderSummary() {
    summary.replaceChildren(dl([
      ['created', date(c.created_at)], ['updated', date(c.updated_at)],
      ['report', c.has_report ? h('span', { id: 'campaign-has-report' }, 'built',
        c.report_job_id ? [' by ', h('a', { href: `#/jobs/${c.report_job_id}` }, `job ${c.report_job_id}`)] : null,
        report?.generated_at ? `, ${date(report.generated_at)}` : null) : h('span', { id: 'campaign-has-report' }, 'not built yet')],
      ...configRows(c.config || {}),
    ]));
    if (rebuild) rebuild.textContent = c.has_report ? 'Rebuild report' : 'Build report';
  }

  function renderProgress() {
    const n = counts(c.steps);
    Object.assign(progress.dataset, { done: n.done, started: n.started, failed: n.failed, total: n.total, finished: finished(c) ? '1' : '0' });
    fill(counter, [countsText(n), finished(c) ? null : [' ', status(n.failed ? 'failed' : 'running'), h('span', { class: 'muted' }, ' (refreshed every 2 s)')]]);
    // Phases at a glance: how many of each kind of step are done.
    const phases = new Map();
    for (const [k, s] of Object.entries(c.steps || {})) {
      const p = phases.get(phaseOf(k)) || { done: 0, total: 0 };
      p.total++; if (s.status === 'done') p.done++;
      phases.set(phaseOf(k), p);
    }
    const phaseList = [...phases].sort(([a], [b]) => PHASES.indexOf(a) - PHASES.indexOf(b))
      .map(([p, x]) => h('li', { 'data-phase': p, class: x.done === x.total ? 'done' : '' }, `${p} ${x.done}/${x.total}`));
    stepsBox.replaceChildren(h('summary', {}, 'Every recorded step'), h('ul', { class: 'phases', 'aria-label': 'steps done per phase' }, phaseList),
      table(['step', 'status', 'result', 'updated'], sortedSteps(c.steps).map(([k, s]) => h('tr', { 'data-key': k, 'data-status': s.status },
        h('td', {}, h('code', {}, k)), h('td', {}, status(s.status)), h('td', {}, resultCell(s.result)), h('td', {}, date(s.updated_at)))), { id: 'steps' }));
  }

  function renderReport() {
    scope.reset();
    if (!report) {
      reportBox.replaceChildren(h('p', { class: 'muted', id: 'no-report' }, 'No report yet: the campaign’s compare step builds it',
        auth.can('operator') ? ' (or Build report above).' : '.'));
      return;
    }
    fill(reportBox, reportParts(scope, report));
  }

  let timer = null;
  ctx.onLeave(() => clearTimeout(timer));
  async function refresh() {
    clearTimeout(timer);
    try {
      const next = await get(`campaigns/${id}`);
      if (!ctx.alive()) return;
      const newReport = next.has_report && (!report || next.report_job_id !== c.report_job_id);
      c = next;
      if (newReport) {
        report = await get(`campaigns/${id}/report`);
        if (!ctx.alive()) return;
        renderReport();
      }
      renderSummary();
      if (focusedIn(stepsBox)) { timer = setTimeout(refresh, POLL_MS); return; }
      renderProgress();
    } catch (e) {
      if (!ctx.alive()) return;
      ctx.announce(`Campaign refresh failed: ${e.message}`);
    }
    if (ctx.alive() && !finished(c)) timer = setTimeout(refresh, POLL_MS);
  }

  async function rebuildReport() {
    rebuild.disabled = true;
    try {
      const job = await runJob(ctx, panel, { kind: 'compare', campaign_id: id });
      if (job.status === 'succeeded' && ctx.alive()) {
        await refresh();
        ctx.announce(`Report rebuilt by job ${job.id}.`);
      }
    } catch { /* the panel shows the refusal */ } finally {
      rebuild.disabled = false;
    }
  }

  renderSummary();
  renderProgress();
  renderReport();
  if (!finished(c)) timer = setTimeout(refresh, POLL_MS);
}

// The side columns of Table 3: the step labels of the rows, PI first, OCC second.
function labelsOf(rows) {
  const seen = new Set();
  for (const r of rows) for (const [k, v] of Object.entries(r)) if (v && typeof v === 'object' && 'experiment_id' in v) seen.add(k);
  return [...seen].sort((a, b) => labelOrder(a) - labelOrder(b) || a.localeCompare(b));
}
const labelOrder = (l) => (l === 'pi' ? 0 : l === 'occ' ? 1 : 2);
const labelText = (l) => (l === 'pi' ? 'PI' : l === 'occ' ? 'OCC' : l);
const opText = (x) => `${fmt(x.rpm)} rpm, ${fmt(x.oil_psi)} psi`;
const opKey = (x) => `${x.rpm}:${x.oil_psi}`;
const idPart = (x) => String(x).replace(/[^0-9a-z]/gi, '_');

function lineageText(side, label) {
  return [labelText(label), side.experiment_id != null ? `experiment ${side.experiment_id}` : null,
    side.deployment_id != null ? `deployment ${side.deployment_id}` : null, side.controller_id != null ? `controller ${side.controller_id}` : null,
    side.bench_id != null ? `bench ${side.bench_id}` : null].filter(Boolean).join(' · ');
}

function reportParts(scope, r) {
  const t3 = r.table3 || { rows: [] };
  const rows = t3.rows || [];
  const labels = labelsOf(rows);
  const parts = [h('h2', {}, 'Report'), h('p', { class: 'muted' }, `Built ${date(r.generated_at)}`,
    r.job_id ? [' by ', h('a', { href: `#/jobs/${r.job_id}` }, `job ${r.job_id}`)] : null, '.')];

  // Table 3 in the paper's layout.
  const csvButton = h('button', { type: 'button', class: 'small secondary', id: 'export-campaign-csv', onclick: () => exportCsv(r, labels) }, 'Export CSV');
  const leaf = SIDES.flatMap(() => METRICS.flatMap(() => labels.map((l) => h('th', { scope: 'col' }, labelText(l)))));
  const span = METRICS.length * labels.length;
  const ncol = 2 + SIDES.length * span;
  const body = rows.flatMap((row) => {
    const cells = SIDES.flatMap(([side]) => METRICS.flatMap(([m]) => labels.map((l) => {
      const s = row[l];
      const x = s?.[side]?.[m] ?? null;
      const unsettled = s?.[side] && s[side].settled === false && m === 'settling_s';
      const attrs = { 'data-side': side, 'data-metric': m, 'data-label': l, class: unsettled ? 'unsettled' : null };
      if (!s || s.experiment_id == null) return h('td', attrs, num(x));
      return h('td', attrs, h('a', { href: `#/experiments/${s.experiment_id}`, title: lineageText(s, l) + (unsettled ? ' · never settled into the band' : '') }, num(x)));
    })));
    const lineage = labels.filter((l) => row[l]).map((l) => {
      const s = row[l];
      return h('span', { class: 'lin', 'data-label': l }, `${labelText(l)}: `,
        s.experiment_id != null ? h('a', { href: `#/experiments/${s.experiment_id}`, 'data-lineage': 'experiment' }, `experiment ${s.experiment_id}`) : null,
        s.deployment_id != null ? ` · deployment ${s.deployment_id}` : null,
        s.controller_id != null ? [' · ', h('a', { href: `#/controllers/${s.controller_id}`, 'data-lineage': 'controller' }, `controller ${s.controller_id}`)] : null,
        s.bench_id != null ? [' · ', h('a', { href: `#/benches/${s.bench_id}` }, `bench ${s.bench_id}`)] : null,
        s.status && s.status !== 'complete' ? [' ', status(s.status)] : null);
    });
    return [
      h('tr', { class: 'op', 'data-rpm': row.rpm, 'data-psi': row.oil_psi },
        h('th', { scope: 'row' }, fmt(row.rpm)), h('td', {}, fmt(row.oil_psi)), cells),
      h('tr', { class: 'lineage' }, h('td', { colspan: ncol }, lineage.flatMap((x, i) => (i ? [' — ', x] : [x])))),
    ];
  });
  parts.push(h('h2', {}, 'Table 3: bench step tests, PI against OCC'),
    h('div', { class: 'table-wrap' }, h('table', { id: 'campaign-table3', class: 'table3' },
      h('caption', { class: 'sr-only' }, 'Step metrics per operating point, advance and retard, PI against OCC'),
      h('thead', {},
        h('tr', {}, h('th', { scope: 'col', rowspan: 3 }, 'rpm'), h('th', { scope: 'col', rowspan: 3 }, 'oil (psi)'),
          SIDES.map(([, name]) => h('th', { scope: 'colgroup', colspan: span, class: 'group' }, name))),
        h('tr', {}, SIDES.flatMap(() => METRICS.map(([, name]) => h('th', { scope: 'colgroup', colspan: labels.length, class: 'group' }, name)))),
        h('tr', {}, leaf)),
      h('tbody', {}, body.length ? body : h('tr', {}, h('td', { colspan: ncol, class: 'empty' }, 'no step tests recorded'))))),
    h('p', { class: 'muted small' }, `Settling into ± ${fmt(t3.settling_band_deg)} deg; rise 10–90 %; effort ∫|u − u_before| dt over the ${fmt(t3.effort_window_s)} s after the step. — : the metric does not exist (never settled, 90 % never reached). Each number links to its experiment; the line under each row gives its lineage.`),
    h('div', { class: 'actions' }, csvButton));

  // Figs. 17 and 18: one pair of charts per operating point.
  const groups = new Map();
  for (const s of r.steps || []) {
    const k = opKey(s);
    if (!groups.has(k)) groups.set(k, { rpm: s.rpm, oil_psi: s.oil_psi, runs: [] });
    groups.get(k).runs.push(s);
  }
  if (groups.size) {
    parts.push(h('h2', {}, 'Step responses (Fig. 17) and control effort (Fig. 18)'));
    for (const g of groups.values()) {
      const runs = g.runs.sort((a, b) => labelOrder(a.label) - labelOrder(b.label) || a.label.localeCompare(b.label));
      const ref = runs.find((x) => x.ticks?.t_s?.length);
      const markers = [];
      if (ref?.advance_at_s != null) markers.push({ x: ref.advance_at_s, label: 'advance' });
      if (ref?.retard_at_s != null) markers.push({ x: ref.retard_at_s, label: 'retard' });
      const pid = `${idPart(g.rpm)}-${idPart(g.oil_psi)}`;
      const stepData = join([
        ...(ref ? [[ref.ticks.t_s, ref.ticks.r_deg]] : []),
        ...runs.map((x) => [x.measurements?.t_s || [], x.measurements?.y_deg || []]),
      ]);
      const effortData = join(runs.map((x) => [x.ticks?.t_s || [], x.ticks?.u_v || []]));
      parts.push(h('h3', {}, opText(g), ' ', h('span', { class: 'muted small' }, runs.map((x, i) => [i ? ', ' : '', `${labelText(x.label)}: `,
        h('a', { href: `#/experiments/${x.experiment_id}` }, `experiment ${x.experiment_id}`)]))),
      h('div', { class: 'grid2' },
        chart(scope, { id: `plot-step-${pid}`, title: `Step response, ${opText(g)} (Fig. 17)`, x: { label: 't (s)' }, y: { label: 'cam phase (deg)' },
          series: [...(ref ? [{ label: 'r', color: '#566573', dash: [6, 4], width: 1 }] : []), ...runs.map((x, i) => ({ label: `y ${labelText(x.label)}`, color: SERIES_COLORS[i % 2 ? 1 : 0] }))],
          data: stepData, markers }),
        chart(scope, { id: `plot-effort-${pid}`, title: `Control effort u, ${opText(g)} (Fig. 18)`, x: { label: 't (s)' }, y: { label: 'u (V)' },
          series: runs.map((x, i) => ({ label: `u ${labelText(x.label)}`, color: SERIES_COLORS[i % 2 ? 1 : 0] })), data: effortData, markers })));
    }
  }

  // Fig. 13: the family's Bode.
  const fam = r.family;
  if (fam) {
    const models = fam.models || [];
    const withBode = models.filter((m) => m.bode?.f_hz?.length);
    const label = (m) => `model ${m.model_id} ${opText(m)}${m.nominal ? ' (nominal)' : ''}`;
    const series = withBode.map((m) => ({ label: label(m), width: m.nominal ? 3.5 : 1.25 }));
    const removed = (r.mode_removal || []).filter((x) => x.removed_mode_hz);
    const markers = removed.map((x) => ({ x: x.removed_mode_hz }));
    parts.push(h('h2', {}, 'Family Bode (Fig. 13)'),
      h('p', {}, 'Family ', h('a', { href: `#/families/${fam.id}` }, `${fam.id}: ${fam.name || ''}`),
        fam.nominal_model_id ? [', nominal ', h('a', { href: `#/models/${fam.nominal_model_id}` }, `model ${fam.nominal_model_id}`)] : null, '.'),
      table(['model', 'experiment', 'operating point', 'order', 'nominal', 'G(s)'], models.map((m) => h('tr', { 'data-model': m.model_id },
        h('td', {}, h('a', { href: `#/models/${m.model_id}` }, String(m.model_id))),
        h('td', {}, m.experiment_id != null ? h('a', { href: `#/experiments/${m.experiment_id}` }, String(m.experiment_id)) : '—'),
        h('td', {}, opText(m)), h('td', {}, fmt(m.order)), h('td', {}, m.nominal ? h('strong', {}, 'nominal') : ''),
        h('td', { class: 'mono' }, m.bode ? tfText(m.tf) : `no Bode: ${m.bode_error || 'not given'}`))), { id: 'family-models' }),
      withBode.length ? h('div', { class: 'grid2' },
        chart(scope, { id: 'plot-family-mag', title: 'Magnitude (Fig. 13)', x: { label: 'f (Hz)', log: true }, y: { label: 'dB' }, series,
          data: join(withBode.map((m) => [m.bode.f_hz, m.bode.mag_db])), markers }),
        chart(scope, { id: 'plot-family-phase', title: 'Phase (Fig. 13)', x: { label: 'f (Hz)', log: true }, y: { label: 'deg' }, series,
          data: join(withBode.map((m) => [m.bode.f_hz, m.bode.phase_deg])), markers })) : null,
      removed.length ? h('p', { class: 'muted small' }, 'Dashed lines: the engine-cycle modes removed from the 4th-order models (',
        removed.map((x) => `${fmt(x.removed_mode_hz)} Hz at ${fmt(x.rpm)} rpm`).join(', '), '); the thick line is the nominal model.') : null);
  }
  if (r.mode_removal?.length) {
    parts.push(h('h2', {}, 'Engine-cycle mode removal'),
      table(['operating point', '4th-order model', 'experiment', 'order', 'removed mode (Hz)', 'residual resonance'], r.mode_removal.map((x) => h('tr', {},
        h('td', {}, opText(x)), h('td', {}, x.model_id != null ? h('a', { href: `#/models/${x.model_id}` }, String(x.model_id)) : '—'),
        h('td', {}, x.experiment_id != null ? h('a', { href: `#/experiments/${x.experiment_id}` }, String(x.experiment_id)) : '—'),
        h('td', {}, fmt(x.order)), h('td', {}, num(x.removed_mode_hz)), h('td', {}, resonanceText(x.residual_resonance)))), { id: 'mode-removal' }));
  }

  // The designs: verdict, validation on every family model, OCC iteration history.
  if (r.designs?.length) {
    parts.push(h('h2', {}, 'Designs and their validation'), h('div', { class: 'designs' }, r.designs.map((d) => designCard(scope, d))));
  }
  return parts;
}

const SERIES_COLORS = ['#1f5fbf', '#c0392b'];

function tfText(tf) {
  if (!tf?.num) return '—';
  const p = (c) => c.map((x) => fmt(x)).join(', ');
  return `num [${p(tf.num)}] / den [${p(tf.den)}]`;
}

// residual_resonance: a number, or the model's {frequency_hz, ...} object.
function resonanceText(x) {
  if (x === null || x === undefined) return '—';
  if (typeof x === 'object') return x.frequency_hz != null ? `${fmt(x.frequency_hz)} Hz` : JSON.stringify(x);
  return fmt(x);
}

function designCard(scope, d) {
  const v = d.validation || {};
  const vm = v.models || [];
  const ok = v.ok ?? v.passed;
  const its = d.iterations || [];
  const card = h('section', { class: 'card design', 'data-label': d.label, id: `design-${idPart(d.label)}` },
    h('h3', {}, `${d.label}`, d.variant && d.variant !== d.label ? ` (${d.variant})` : ''),
    dl([
      ['controller', d.controller_id != null ? h('a', { href: `#/controllers/${d.controller_id}`, 'data-lineage': 'controller' }, `controller ${d.controller_id}`) : '—'],
      ['design model', d.model_id != null ? h('a', { href: `#/models/${d.model_id}` }, `model ${d.model_id}`) : '—'],
      ['design job', d.job_id != null ? h('a', { href: `#/jobs/${d.job_id}` }, `job ${d.job_id}`) : '—'],
      ['verdict', d.verdict ? h('span', { class: 'verdict' }, status(d.verdict)) : '—'],
      d.inputs != null ? ['inputs', String(d.inputs)] : null,
      ['parameters', h('code', {}, JSON.stringify(d.params || {}))],
      ['validation', h('span', { class: 'validation-verdict', 'data-ok': ok ? '1' : '0' }, status(ok ? 'passed' : 'refused'),
        v.family_id != null ? [' on ', h('a', { href: `#/families/${v.family_id}` }, `family ${v.family_id}`)] : null,
        v.failure ? `: ${v.failure}` : null)],
    ]));
  if (vm.length) {
    card.append(table(['model', 'passed', 'stable', 'GM (dB)', 'PM (deg)', 'spectral radius', 'reason'], vm.map((m) => {
      const mid = m.model_id ?? m.id;
      const passed = m.ok ?? m.passed;
      return h('tr', { 'data-model': mid },
        h('td', {}, mid != null ? h('a', { href: `#/models/${mid}` }, `model ${mid}${m.name ? ` ${m.name}` : ''}`) : '—'),
        h('td', {}, status(passed ? 'yes' : 'no')), h('td', {}, fmt(m.stable)),
        h('td', { 'data-metric': 'gain_margin_db' }, num(m.gain_margin_db)), h('td', { 'data-metric': 'phase_margin_deg' }, num(m.phase_margin_deg)),
        h('td', { 'data-metric': 'spectral_radius' }, num(m.spectral_radius)), h('td', { class: 'reason' }, m.reason || ''));
    }), { class: 'validation' }));
  }
  if (its.length) {
    // Y per iteration is a matrix (outputs × outputs): one series per diagonal element.
    const n = Math.max(...its.map((it) => (Array.isArray(it.y) ? it.y.length : 0)));
    if (n > 0) {
      const k = its.map((_, i) => i + 1);
      const ybar = [].concat(d.params?.ybar ?? []);
      const series = [];
      const data = [k];
      for (let i = 0; i < n; i++) {
        series.push({ label: n > 1 ? `Y${i + 1}${i + 1}` : 'Y', points: true });
        data.push(its.map((it) => it.y?.[i]?.[i] ?? null));
      }
      ybar.forEach((yb, i) => {
        if (typeof yb !== 'number' || i >= n) return;
        series.push({ label: n > 1 ? `Ȳ${i + 1}` : 'Ȳ', color: '#b9770e', dash: [6, 4] });
        data.push(k.map(() => yb));
      });
      card.append(chart(scope, { id: `plot-iter-${idPart(d.label)}`, title: `OCC iteration history: output variance per iteration (${its.length})`, height: 180,
        x: { label: 'iteration', integer: true, range: [0.5, its.length + 0.5] }, y: { label: 'Y (deg²)', log: true }, series, data }));
    }
  } else {
    card.append(h('p', { class: 'muted' }, 'No iteration history (a fixed design).'));
  }
  return card;
}

function exportCsv(r, labels) {
  const head = ['rpm', 'oil_psi', 'bench_id'];
  for (const l of labels) head.push(`${l}_experiment_id`, `${l}_deployment_id`, `${l}_controller_id`);
  for (const [side] of SIDES) for (const [m] of METRICS) for (const l of labels) head.push(`${side}_${m}_${l}`);
  const lines = [head.join(',')];
  for (const row of r.table3?.rows || []) {
    const cells = [row.rpm, row.oil_psi, row.bench_id];
    for (const l of labels) cells.push(row[l]?.experiment_id, row[l]?.deployment_id, row[l]?.controller_id);
    for (const [side] of SIDES) for (const [m] of METRICS) for (const l of labels) cells.push(row[l]?.[side]?.[m]);
    lines.push(cells.map(csvCell).join(','));
  }
  download(`campaign-${r.campaign?.id ?? ''}-table3.csv`, new Blob([lines.join('\n') + '\n'], { type: 'text/csv' }));
}

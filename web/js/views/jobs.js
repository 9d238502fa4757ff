// Jobs: list with status and kind filters, progress, cancel and rerun; one job in full.
import { h, fmt, date, table, field, select, status } from '../dom.js';
import { get, all, post, auth } from '../api.js';

function resultLink(j) {
  const r = j.result || {};
  if (r.model_id && j.kind === 'identify') return h('a', { href: `#/models/${r.model_id}` }, `model ${r.model_id}`);
  if (r.controller_id && j.kind === 'design') return h('a', { href: `#/controllers/${r.controller_id}` }, `controller ${r.controller_id}`);
  if (j.kind === 'analyze' && r.controller_id) return h('a', { href: `#/controllers/${r.controller_id}` }, `analysis of controller ${r.controller_id}`);
  const campaign = r.campaign_id ?? j.request?.campaign_id;
  if (j.kind === 'compare' && campaign) return h('a', { href: `#/campaigns/${campaign}` }, `report of campaign ${campaign}`);
  return '—';
}

function actions(j, after) {
  if (!auth.can('operator')) return null;
  const act = (path) => async () => {
    try { await post(path); after(); } catch (e) { alert(e.message); }
  };
  return h('span', { class: 'actions' },
    ['queued', 'running'].includes(j.status) ? h('button', { type: 'button', class: 'small danger', 'data-write': 'cancel', onclick: act(`jobs/${j.id}/cancel`) }, 'Cancel') : null,
    ['succeeded', 'failed', 'cancelled'].includes(j.status) ? h('button', { type: 'button', class: 'small secondary', 'data-write': 'rerun', onclick: act(`jobs/${j.id}/rerun`) }, 'Rerun') : null);
}

let refocus = null;  // {name, hash}: the filter just changed keeps the focus once its list is read

export async function list(view, ctx) {
  const st = select('status', [['', 'any status'], ...['queued', 'running', 'succeeded', 'failed', 'cancelled'].map((s) => [s, s])], ctx.query.get('status'));
  const kind = select('kind', [['', 'any kind'], ['identify', 'identify'], ['design', 'design'], ['analyze', 'analyze'], ['compare', 'compare']], ctx.query.get('kind'));
  const out = h('div');
  view.append(h('h1', {}, 'Jobs'), h('form', { class: 'form filters', id: 'jobs-filters', 'aria-label': 'Filters', onsubmit: (e) => e.preventDefault() }, field('Status', st), field('Kind', kind)), out);
  let timer = null;
  ctx.onLeave(() => clearTimeout(timer));
  async function load() {
    clearTimeout(timer);
    const qs = new URLSearchParams();
    if (st.value) qs.set('status', st.value);
    if (kind.value) qs.set('kind', kind.value);
    const jobs = (await all(`jobs${qs.toString() ? '?' + qs : ''}`)).reverse();
    if (!ctx.alive()) return;
    out.replaceChildren(table(['job', 'kind', 'status', 'progress', 'request', 'result', 'created', 'finished', 'error', ...(auth.can('operator') ? ['actions'] : [])],
      jobs.map((j) => h('tr', { 'data-id': j.id }, h('td', {}, h('a', { href: `#/jobs/${j.id}` }, String(j.id))), h('td', {}, j.kind),
        h('td', {}, status(j.status)), h('td', {}, h('progress', { max: 1, value: j.progress ?? 0, 'aria-label': `job ${j.id} progress` })),
        h('td', {}, h('code', {}, JSON.stringify(j.request.params || {}))), h('td', {}, resultLink(j)),
        h('td', {}, date(j.created_at)), h('td', {}, date(j.finished_at)), h('td', {}, j.error || ''),
        auth.can('operator') ? h('td', {}, actions(j, load)) : null)), { id: 'jobs' }));
    if (jobs.some((j) => ['queued', 'running'].includes(j.status))) timer = setTimeout(refresh, 1000);
  }
  // While jobs are active the list is read again every second, but not re-drawn under the
  // keyboard focus (a focused Cancel button would be lost).
  function refresh() {
    if (out.contains(document.activeElement) && document.activeElement !== document.body) { timer = setTimeout(refresh, 1000); return; }
    load();
  }
  // A filter change is a history entry (as in the experiments list): back restores the filter.
  const go = (changed) => () => {
    const qs = new URLSearchParams([['status', st.value], ['kind', kind.value]].filter(([, v]) => v)).toString();
    refocus = { name: changed, hash: `#/jobs${qs ? '?' + qs : ''}` };
    location.hash = refocus.hash;
  };
  st.addEventListener('change', go('status'));
  kind.addEventListener('change', go('kind'));
  await load();
  if (refocus?.hash === location.hash) (refocus.name === 'status' ? st : kind).focus();
  refocus = null;
}

export async function one(view, ctx) {
  const j = await get(`jobs/${ctx.params[0]}`);
  if (!ctx.alive()) return;
  view.append(h('h1', {}, `Job ${j.id} (${j.kind})`), h('div', { class: 'actions' }, status(j.status), resultLink(j),
    actions(j, () => window.dispatchEvent(new HashChangeEvent('hashchange'))),
    j.rerun_of ? h('a', { href: `#/jobs/${j.rerun_of}` }, `rerun of job ${j.rerun_of}`) : null),
  h('section', { class: 'card' }, h('dl', { class: 'meta' },
    [['progress', fmt(j.progress)], ['created', date(j.created_at)], ['started', date(j.started_at)], ['finished', date(j.finished_at)],
      ['error', j.error || '—'], ['request', h('code', {}, JSON.stringify(j.request))]].map(([k, v]) => [h('dt', {}, k), h('dd', {}, v)]))),
  h('h2', {}, 'Result'), h('pre', { class: 'mono', tabindex: 0 }, JSON.stringify(j.result, null, 2)));
}

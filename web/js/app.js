// The dashboard shell: token entry, role, navigation and hash routes (#/experiments/12).
import { h, append } from './dom.js';
import { auth, probeRole, ApiError } from './api.js';
import * as benches from './views/benches.js';
import * as experiments from './views/experiments.js';
import * as identify from './views/identify.js';
import * as families from './views/families.js';
import * as design from './views/design.js';
import * as compare from './views/compare.js';
import * as campaigns from './views/campaigns.js';
import * as jobs from './views/jobs.js';
import * as tokens from './views/tokens.js';

const NAV = [
  ['#/benches', 'Benches', 'viewer'],
  ['#/experiments', 'Experiments', 'viewer'],
  ['#/identify', 'Identification', 'viewer'],
  ['#/families', 'Families', 'viewer'],
  ['#/design', 'Design', 'viewer'],
  ['#/campaigns', 'Comparison', 'viewer'],
  ['#/jobs', 'Jobs', 'viewer'],
  ['#/tokens', 'Tokens', 'admin'],
];

const ROUTES = [
  [/^\/benches$/, benches.list, 'Benches'],
  [/^\/benches\/(\d+)$/, benches.one, 'Bench'],
  [/^\/experiments$/, experiments.list, 'Experiments'],
  [/^\/experiments\/(\d+)$/, experiments.one, 'Experiment'],
  [/^\/identify$/, identify.form, 'Identification'],
  [/^\/models$/, identify.form, 'Identification'],
  [/^\/models\/(\d+)$/, identify.model, 'Model'],
  [/^\/families$/, families.list, 'Families'],
  [/^\/families\/(\d+)$/, families.one, 'Family'],
  [/^\/design$/, design.form, 'Design'],
  [/^\/controllers$/, design.form, 'Design'],
  [/^\/controllers\/(\d+)$/, design.controller, 'Controller'],
  [/^\/campaigns$/, campaigns.list, 'Comparison'],
  [/^\/campaigns\/(\d+)$/, campaigns.one, 'Campaign'],
  [/^\/compare$/, compare.view, 'Simulated comparison'],
  [/^\/jobs$/, jobs.list, 'Jobs'],
  [/^\/jobs\/(\d+)$/, jobs.one, 'Job'],
  [/^\/tokens$/, tokens.list, 'Tokens'],
];

const main = document.getElementById('main');
let current = null;  // the view context being shown

function renderNav(path) {
  const nav = document.getElementById('nav');
  nav.replaceChildren(...(auth.token ? NAV.filter(([, , need]) => auth.can(need)) : []).map(([href, label]) => {
    const active = path === href.slice(1) || path.startsWith(href.slice(1) + '/') ||
      (href === '#/identify' && path.startsWith('/models')) || (href === '#/design' && path.startsWith('/controllers')) ||
      (href === '#/campaigns' && path === '/compare');
    return h('a', { href, 'aria-current': active ? 'page' : null }, label);
  }));
  const who = document.getElementById('who');
  who.replaceChildren(...(auth.token ? [
    h('span', { id: 'role', 'data-role': auth.role }, `role: ${auth.role}`),
    h('button', { type: 'button', class: 'small', onclick: logout }, 'Sign out'),
  ] : []));
}

function logout() {
  auth.clear();
  route();
}

function loginView() {
  document.title = 'Sign in · vvtlab';
  const tokenInput = h('input', { id: 'token', name: 'token', type: 'password', autocomplete: 'off', required: true, size: 40 });
  const msg = h('div', { role: 'alert' });
  const form = h('form', { class: 'form login', onsubmit: async (e) => {
    e.preventDefault();
    msg.replaceChildren();
    const token = tokenInput.value.trim();
    try {
      const role = await probeRole(token);
      auth.set(token, role);
      route();
    } catch (err) {
      msg.replaceChildren(h('p', { class: 'msg error' },
        err instanceof ApiError && err.status === 401 ? 'That token is not valid.' : `Sign-in failed: ${err.message}`));
    }
  } },
  h('div', { class: 'field' }, h('label', { for: 'token' }, 'API token'), tokenInput,
    h('small', {}, 'Kept in this tab\'s session storage only.')),
  h('button', { type: 'submit' }, 'Sign in'));
  main.replaceChildren(h('h1', {}, 'Sign in'), h('p', {}, 'Enter a vvtlab API token (viewer, operator or admin).'), form, msg);
  tokenInput.focus();
}

function parseHash() {
  const raw = location.hash.replace(/^#/, '') || '/benches';
  const [path, qs] = raw.split('?');
  return { path, query: new URLSearchParams(qs || '') };
}

async function route() {
  if (current) { current.leave(); current = null; }
  const { path, query } = parseHash();
  renderNav(path);
  if (!auth.token) return loginView();
  if (path === '/' || path === '') { location.replace('#/benches'); return; }
  const match = ROUTES.map(([re, fn, title]) => [path.match(re), fn, title]).find(([m]) => m);
  const leaveFns = [];
  const ctx = current = {
    params: match ? match[0].slice(1) : [],
    query,
    alive: () => current === ctx,
    onLeave: (fn) => leaveFns.push(fn),
    leave: () => { for (const fn of leaveFns.splice(0)) { try { fn(); } catch { /* view teardown */ } } },
    // Replace the query part of the current hash without a new history entry.
    setQuery: (q) => {
      const s = new URLSearchParams(Object.entries(q).filter(([, v]) => v !== '' && v != null)).toString();
      history.replaceState(null, '', `#${path}${s ? '?' + s : ''}`);
      view.dataset.hash = location.hash;
      ctx.query = new URLSearchParams(s);
    },
    // Change some keys of the query (empty or null: removed), keeping the others (a view with
    // two parts that each keep their state in the hash).
    updateQuery: (q) => ctx.setQuery({ ...Object.fromEntries(ctx.query), ...q }),
    announce: (text) => { document.getElementById('live').textContent = text; },
  };
  const view = h('div', { class: 'view', 'data-view': path.split('/')[1] || 'home', 'data-hash': location.hash });
  main.replaceChildren(view);
  if (!match) {
    document.title = 'Not found · vvtlab';
    append(view, [h('h1', {}, 'Not found'), h('p', {}, `No view at ${path}.`)]);
    return;
  }
  document.title = `${match[2]}${ctx.params[0] ? ' ' + ctx.params[0] : ''} · vvtlab`;
  try {
    await match[1](view, ctx);
    if (ctx.alive()) view.dataset.ready = '1';
  } catch (err) {
    if (!ctx.alive()) return;
    view.append(h('p', { class: 'msg error', role: 'alert' }, `Could not load: ${err.message}`));
    view.dataset.ready = 'error';
  }
}

window.addEventListener('hashchange', () => {
  route();
  main.focus({ preventScroll: true });
});
window.addEventListener('vvt-logout', () => route());
route();

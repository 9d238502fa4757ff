// Browser tests of the dashboard (web/): Debian's chromium, driven by playwright-core, against a real
// vvt-server with a temporary database, seeded through REST. Run by tests/web/run.sh.
import { test, before, after } from 'node:test';
import assert from 'node:assert/strict';
import { readFileSync, mkdirSync, writeFileSync } from 'node:fs';
import { dirname, join, resolve } from 'node:path';
import { fileURLToPath } from 'node:url';
import { chromium } from 'playwright-core';
import AxeBuilder from '@axe-core/playwright';
import { existsSync } from 'node:fs';
import { loadavg, cpus } from 'node:os';
import { spawn, spawnSync } from 'node:child_process';
import { startServer, client } from './server.mjs';

const root = resolve(dirname(fileURLToPath(import.meta.url)), '../..');
const bin = resolve(root, process.env.VVT_SERVER_BIN || 'build/release/server/vvt-server');
const artifacts = resolve(root, process.env.VVT_WEB_ARTIFACTS || 'build/web-artifacts');
const csvPath = join(root, 'tests/data/example-prbs-1500rpm.csv');
const ctlBin = resolve(root, process.env.VVT_CTL_BIN || 'build/release/server/vvtctl');
// The bench agent of the live tests (deploy/test.sh builds the release one before this stage).
const agentPath = resolve(root, process.env.VVT_AGENT_BIN || 'build/release/agent/vvt-agent');
const agentBin = existsSync(agentPath) ? agentPath : null;
mkdirSync(artifacts, { recursive: true });

let server, admin, browser;
const seed = {};
const tokens = {};
const metrics = {};

// The role probe of a server without GET /whoami: GET /tokens?limit=1 and a malformed POST
// /families are refused for non-admins and viewers by design, during sign-in only.
const PROBES = [/\/api\/v1\/whoami$/, /\/api\/v1\/tokens\?limit=1$/, /\/api\/v1\/families$/];
const isProbe = (url) => PROBES.some((re) => re.test(url));

before(async () => {
  server = await startServer({ bin, webRoot: join(root, 'web') });
  admin = client(server.url, server.adminToken);
  tokens.admin = server.adminToken;
  tokens.viewer = (await admin.post('tokens', { name: 'web viewer', role: 'viewer' })).token;
  tokens.operator = (await admin.post('tokens', { name: 'web operator', role: 'operator' })).token;
  seed.bench = (await admin.post('benches', { name: 'sim bench 1', driver: 'sim', operating_point: { rpm: 1500, oil_psi: 60 } })).id;
  seed.family = (await admin.post('families', { name: 'phaser A', description: 'web test family' })).id;
  const exp = await admin.post('experiments?name=PRBS%201500%20rpm', readFileSync(csvPath, 'utf8'), 'text/csv');
  seed.experiment = exp.id;
  seed.ticks = exp.tick_count;
  const ident = await admin.job({ kind: 'identify', experiment_id: exp.id, family_id: seed.family, params: { order: 2 } });
  seed.model = ident.result.model_id;
  await admin.put(`families/${seed.family}/nominal`, { model_id: seed.model });
  seed.pi = (await admin.job({ kind: 'design', model_id: seed.model, params: { variant: 'pi' } })).result.controller_id;
  seed.occ = (await admin.job({ kind: 'design', model_id: seed.model,
    params: { variant: 'integrator', domain: 'continuous', wp: 1, v: 0.01, r: [1], ybar: 10 } })).result.controller_id;
  const sampled = { step: 20, sampled: true, ratio: 4, quant: 1, u0: 2.5 };
  for (const c of [seed.pi, seed.occ]) await admin.job({ kind: 'analyze', model_id: seed.model, controller_id: c, params: sampled });
  seed.job = (await admin.get('jobs?limit=1')).items[0].id;
  // A server with campaigns (api/campaign.md) has the Comparison view's list to show.
  seed.campaigns = (await admin.call('GET', 'campaigns?limit=1')).status === 200;
  browser = await chromium.launch({ executablePath: process.env.CHROMIUM || '/usr/bin/chromium', args: ['--no-sandbox'], headless: true });
});

after(async () => {
  writeFileSync(join(artifacts, 'metrics.json'), JSON.stringify(metrics, null, 2) + '\n');
  await browser?.close();
  await server?.stop();
});

// A page that records every console error, page error, failed request and HTTP error response.
async function openPage({ width = 1280, height = 900 } = {}) {
  const context = await browser.newContext({ viewport: { width, height }, acceptDownloads: true });
  const page = await context.newPage();
  page.problems = [];
  page.on('console', (m) => {
    if (m.type() !== 'error') return;
    if (/^Failed to load resource/.test(m.text()) && isProbe(m.location().url || '') && page.signingIn) return;
    page.problems.push(`console: ${m.text()} (${m.location().url})`);
  });
  page.on('pageerror', (e) => page.problems.push(`page error: ${e.message}`));
  // Chromium ends a fetch answered 204 No Content with net::ERR_ABORTED although the fetch
  // succeeds (microsoft/playwright#32752): such requests had their response first.
  const noContent = new WeakSet();
  page.on('requestfailed', (r) => {
    if (r.failure()?.errorText === 'net::ERR_ABORTED' && noContent.has(r)) return;
    page.problems.push(`request failed: ${r.method()} ${r.url()} ${r.failure()?.errorText}`);
  });
  page.on('response', (r) => {
    if (r.status() === 204) noContent.add(r.request());
    if (r.status() < 400) return;
    if (page.signingIn && isProbe(r.url()) && [400, 403, 404].includes(r.status())) return;
    page.problems.push(`HTTP ${r.status()}: ${r.request().method()} ${r.url()}`);
  });
  return page;
}

async function signIn(page, role, hash = '#/benches') {
  await page.goto(`${server.url}/${hash}`);
  await page.fill('#token', tokens[role]);
  page.signingIn = true;
  await page.click('form.login button[type=submit]');
  await page.waitForSelector(`#role[data-role="${role}"]`);
  page.signingIn = false;
}

// Waits until the view for the current hash (matching re) has loaded; fails if it reports an error.
async function settled(page, re = /./, timeout = 15000) {
  await page.waitForFunction((src) => {
    const v = document.querySelector('.view');
    return v && !v.dataset.stale && v.dataset.hash === location.hash && new RegExp(src).test(location.hash) && v.dataset.ready;
  }, re.source, { timeout }).catch(async (e) => {
    const state = await page.evaluate(() => ({ hash: location.hash, views: [...document.querySelectorAll('.view')].map((v) => ({ ...v.dataset })), main: document.querySelector('main')?.innerText.slice(0, 300) }));
    throw new Error(`waiting for a view at ${re}: ${JSON.stringify(state)}; ${page.problems.join('; ')}`, { cause: e });
  });
  const [ready, hash] = await page.$eval('.view', (e) => [e.dataset.ready, e.dataset.hash]);
  assert.equal(ready, '1', `${hash} did not load: ${await page.$eval('main', (e) => e.innerText)}`);
  // The view's requests are done when it says ready; wait for its charts to draw (ResizeObserver).
  await page.waitForFunction(() => [...document.querySelectorAll('figure.chart')].every((f) => f.querySelector('canvas')));
  return hash;
}

async function show(page, hash) {
  // Shown again if it is the current hash (the stale view must not count as loaded).
  await page.evaluate((h) => {
    const v = document.querySelector('.view');
    if (v) v.dataset.stale = '1';
    if (location.hash === h) window.dispatchEvent(new HashChangeEvent('hashchange')); else location.hash = h;
  }, hash);
  // A view may add its filters to the hash (#/compare?loop=sampled).
  const exact = hash.replace(/[?.*+()[\]\\]/g, '\\$&');
  await settled(page, new RegExp(`^${exact}${hash.includes('?') ? '' : '(\\?.*)?'}$`));
}

const num = (s) => Number(String(s).replace(/[−–]/g, '-').trim());
function close(shown, exact, what) {
  const x = num(shown);
  assert.ok(Number.isFinite(x), `${what}: shown "${shown}" is not a number`);
  const tol = Math.max(Math.abs(exact) * 6e-4, 1e-12);  // four significant digits
  assert.ok(Math.abs(x - exact) <= tol, `${what}: shown ${shown}, REST ${exact}`);
}
// The numbers of a shown fraction "(num) / (den)" against the REST coefficients (descending
// powers): zero coefficients are not shown, nor a unit coefficient of a power of s or z.
function polyNumbers(text) {
  return [...text.replace(/\^\d+/g, '').matchAll(/\d+(\.\d+)?(e[−-]?\d+)?/g)].map((m) => num(m[0]));
}
function assertPoly(text, numer, denom, what) {
  const parts = text.split(') / (');
  assert.equal(parts.length, 2, `${what}: "${text}" is not a fraction`);
  [[parts[0], numer], [parts[1], denom]].forEach(([shownText, coeffs], side) => {
    const shown = polyNumbers(shownText);
    const n = coeffs.length - 1;
    const want = coeffs.map((c, i) => [Math.abs(c), n - i]).filter(([c, p]) => c !== 0 && !(p > 0 && Math.abs(c - 1) < 5e-4)).map(([c]) => c);
    assert.equal(shown.length, want.length, `${what} ${side ? 'denominator' : 'numerator'}: "${shownText}" vs ${JSON.stringify(coeffs)}`);
    shown.forEach((x, i) => close(x, want[i], `${what} coefficient ${i}`));
  });
}

function views() {
  return [
    ['benches', '#/benches'], ['bench', `#/benches/${seed.bench}`],
    ['experiments', '#/experiments'], ['experiment', `#/experiments/${seed.experiment}`],
    ['identification', '#/identify'], ['model', `#/models/${seed.model}`],
    ['families', '#/families'], ['family', `#/families/${seed.family}`],
    ['design', '#/design'], ['controller', `#/controllers/${seed.occ}`],
    ...(seed.campaigns ? [['campaigns', '#/campaigns']] : []),
    ['comparison', '#/compare'], ['jobs', '#/jobs'], ['job', `#/jobs/${seed.job}`], ['tokens', '#/tokens'],
  ];
}

test('sign-in: the token is asked once, kept in sessionStorage, and the role is found', async () => {
  const page = await openPage();
  await page.goto(server.url + '/');
  assert.ok(await page.isVisible('#token'), 'the sign-in form is shown without a token');
  await page.fill('#token', 'not-a-token-0123456789');
  page.signingIn = true;
  await page.click('form.login button[type=submit]');
  await page.waitForSelector('.msg.error');
  page.problems = page.problems.filter((p) => !/401/.test(p));  // the refused token, on purpose
  await page.fill('#token', tokens.operator);
  await page.click('form.login button[type=submit]');
  await page.waitForSelector('#role[data-role="operator"]');
  page.signingIn = false;
  assert.equal(await page.evaluate(() => sessionStorage.getItem('vvt.token')), tokens.operator);
  // A server with GET /whoami is asked that, with no failing probe requests.
  if ((await admin.call('GET', 'whoami')).status === 200) {
    const viewer = await openPage();
    const asked = [];
    viewer.on('request', (r) => asked.push(`${r.method()} ${new URL(r.url()).pathname}${new URL(r.url()).search}`));
    await viewer.goto(server.url + '/');
    await viewer.fill('#token', tokens.viewer);
    await viewer.click('form.login button[type=submit]');
    await viewer.waitForSelector('#role[data-role="viewer"]');
    assert.ok(asked.includes('GET /api/v1/whoami'), asked.join(', '));
    assert.deepEqual(asked.filter((a) => /tokens\?limit=1|POST \/api\/v1\/families/.test(a)), [], 'no probes');
    assert.deepEqual(viewer.problems, []);
    await viewer.context().close();
  }
  await page.reload();
  await page.waitForSelector('.view[data-ready="1"]');
  assert.equal(await page.isVisible('#token'), false, 'no second sign-in after a reload');
  assert.equal(await page.$$eval('nav#nav a', (a) => a.some((x) => x.textContent === 'Tokens')), false, 'operators see no Tokens view');
  assert.deepEqual(page.problems, []);
  await page.context().close();
});

test('every view loads with no console error or failed request, passes axe, is screenshotted; page weight', async () => {
  const page = await openPage();
  const sizes = {};
  page.on('response', async (r) => {
    const u = new URL(r.url());
    if (u.origin !== server.url || !/\.(js|css)$/.test(u.pathname)) return;
    sizes[u.pathname] = (await r.body()).length;
  });
  await signIn(page, 'admin');
  const axeReport = {};
  const timing = {};
  for (const [name, hash] of views()) {
    const t0 = Date.now();
    await show(page, hash);
    const t1 = Date.now();
    assert.deepEqual(page.problems, [], `${name} (${hash})`);
    assert.doesNotMatch(await page.innerText('main'), /^(null|undefined)$/m, `${name}: a stray null or undefined is shown`);
    await page.screenshot({ path: join(artifacts, `${name}.png`), fullPage: true });
    const t2 = Date.now();
    const result = await new AxeBuilder({ page }).setLegacyMode(true).options({ resultTypes: ['violations'] }).analyze();
    timing[name] = { load_ms: t1 - t0, screenshot_ms: t2 - t1, axe_ms: Date.now() - t2 };
    const bad = result.violations.filter((v) => ['serious', 'critical'].includes(v.impact));
    axeReport[name] = result.violations.map((v) => `${v.impact} ${v.id} (${v.nodes.length})`);
    assert.deepEqual(bad.map((v) => `${v.id}: ${v.help} — ${v.nodes.map((n) => n.target.join(' ')).slice(0, 3).join(', ')}`), [], `axe on ${name}`);
  }
  metrics.axe = axeReport;
  metrics.view_timing = timing;
  // Page weight: the dashboard's own JS and CSS (every module is loaded by now), without uPlot.
  const own = Object.entries(sizes).filter(([p]) => !p.startsWith('/vendor/')).reduce((s_, [, n]) => s_ + n, 0);
  const vendor = Object.entries(sizes).filter(([p]) => p.startsWith('/vendor/')).reduce((s_, [, n]) => s_ + n, 0);
  metrics.page_weight = { own_js_css_bytes: own, uplot_bytes: vendor, files: sizes };
  assert.ok(Object.keys(sizes).length >= 10, `every module was loaded: ${Object.keys(sizes)}`);
  assert.ok(own < 300 * 1024, `dashboard JS + CSS is ${own} bytes`);
  // Charts drew their data: the Markov chart has every estimated parameter.
  await show(page, `#/models/${seed.model}`);
  const model = await admin.get(`models/${seed.model}`);
  assert.equal(await page.$eval('#plot-markov', (f) => Number(f.dataset.points)), model.markov.length);
  assert.equal(await page.$$eval('#plot-markov canvas', (c) => c.length), 1);
  await page.context().close();
});

test('layout holds at 768 px: no view scrolls sideways', async () => {
  const page = await openPage({ width: 768, height: 1024 });
  await signIn(page, 'admin');
  for (const [name, hash] of views()) {
    await show(page, hash);
    const [sw, w] = await page.evaluate(() => [document.documentElement.scrollWidth, window.innerWidth]);
    assert.ok(sw <= w, `${name} is ${sw} px wide in a ${w} px window`);
    if (['experiment', 'model', 'controller'].includes(name)) await page.screenshot({ path: join(artifacts, `${name}-768.png`), fullPage: true });
  }
  assert.deepEqual(page.problems, []);
  await page.context().close();
});

test('identification from the UI: the job runs and the numbers shown are the REST model', async () => {
  const page = await openPage();
  await signIn(page, 'operator', `#/identify?experiment=${seed.experiment}`);
  await page.waitForSelector('#identify-form');
  await page.selectOption('#identify-form select[name=family_id]', String(seed.family));
  await page.fill('#identify-form input[name=order]', '2');
  await page.fill('#identify-form input[name=markov]', '50');
  await page.selectOption('#identify-form select[name=method]', 'indirect');
  // The job's progress bar must show, however soon the job ends and the view moves on: watched
  // from before the click (waiting for it afterwards raced a fast job and failed).
  await page.evaluate(() => {
    window.sawJobProgress = false;
    const seen = () => { if (document.querySelector('.job-panel progress')) window.sawJobProgress = true; };
    new MutationObserver(seen).observe(document.body, { subtree: true, childList: true });
  });
  await page.click('#identify-form button[type=submit]');
  await settled(page, /^#\/models\/\d+$/, 30000);
  assert.ok(await page.evaluate(() => window.sawJobProgress), 'the job panel showed a progress bar');
  const id = Number(page.url().match(/models\/(\d+)$/)[1]);
  const m = await admin.get(`models/${id}`);
  const jobs = (await admin.get('jobs?kind=identify&limit=1000')).items;
  const job = jobs.find((j) => j.result?.model_id === id);
  assert.deepEqual(job.request.params, { method: 'indirect', covariance: 'markov', order: 2, markov: 50 }, 'the form sent its parameters');
  assert.equal(job.request.family_id, seed.family);
  assert.equal(await page.textContent('#model-order'), String(m.order));
  assert.equal(await page.textContent('#model-q'), String(m.q));
  close(await page.textContent('#fit-markov'), m.fit.markov_nrmse, 'Markov NRMSE');
  close(await page.textContent('#fit-cl'), m.fit.closed_loop_output_nrmse, 'closed-loop NRMSE');
  assertPoly(await page.textContent('#tf-continuous'), m.continuous.tf.num, m.continuous.tf.den, 'G(s)');
  assert.equal(await page.$eval('#plot-markov', (f) => Number(f.dataset.points)), m.markov.length);
  assert.equal(await page.$eval('#plot-order', (f) => Number(f.dataset.points)), (m.eigenvalues || m.singular_values).length);
  seed.uiModel = id;
  await page.screenshot({ path: join(artifacts, 'identification-result.png'), fullPage: true });
  assert.deepEqual(page.problems, []);
  await page.context().close();
});

test('identification with the 95 % band from the UI: the refinement and the band shown are the REST model\'s', async () => {
  const page = await openPage();
  await signIn(page, 'operator', `#/identify?experiment=${seed.experiment}`);
  await page.waitForSelector('#identify-form');
  await page.fill('#identify-form input[name=order]', '2');
  await page.selectOption('#identify-form select[name=refine]', 'oe');
  await page.check('#identify-form input[name=uncertainty]');
  await page.click('#identify-form button[type=submit]');
  await settled(page, /^#\/models\/\d+$/, 60000);
  const id = Number(page.url().match(/models\/(\d+)$/)[1]);
  const m = await admin.get(`models/${id}`);
  const job = (await admin.get('jobs?kind=identify&limit=1000')).items.find((j) => j.result?.model_id === id);
  assert.deepEqual(job.request.params, { method: 'direct', covariance: 'markov', order: 2, refine: 'oe', uncertainty: true }, 'the form sent its parameters');
  assert.ok(m.refinement && m.uncertainty, 'the REST model has its refinement and its band');
  assert.equal(await page.$eval('#model-refinement', (e) => e.dataset.status), m.refinement.status);
  close(await page.textContent('#refinement-initial-cost'), m.refinement.initial_cost, 'initial cost');
  close(await page.textContent('#refinement-final-cost'), m.refinement.final_cost, 'final cost');
  assert.ok(m.refinement.final_cost < m.refinement.initial_cost, 'the refinement lowered its cost');
  assert.ok(m.diagnostics.accuracy, 'the REST model has its predicted accuracy');
  assert.equal(Number(await page.$eval('#model-accuracy', (e) => e.dataset.value)), m.diagnostics.accuracy.max_relative_half_width);
  close((await page.textContent('#model-accuracy')).match(/± ([\d.e+-]+) %/)[1], 100 * m.diagnostics.accuracy.max_relative_half_width, 'predicted accuracy shown');
  await page.waitForSelector('#plot-uncertainty-mag[data-points]');
  const band = await page.$eval('#model-uncertainty', (e) => ({ level: Number(e.dataset.level), method: e.dataset.method }));
  assert.deepEqual(band, { level: m.uncertainty.level, method: m.uncertainty.method });
  for (const plot of ['#plot-uncertainty-mag', '#plot-uncertainty-phase']) {
    await page.waitForSelector(`${plot}[data-points]`);
    const shown = await page.$eval(plot, (f) => {
      const u = f.uplot;
      return { points: Number(f.dataset.points), series: Number(f.dataset.series), bands: u.bands.length, x: Array.from(u.data[0]), ys: u.data.slice(1).map((d) => Array.from(d)) };
    });
    assert.equal(shown.points, m.uncertainty.bode.f_hz.length);
    assert.equal(shown.series, 3);
    assert.equal(shown.bands, 1, 'one shaded band, between the upper and the lower bound');
    assert.deepEqual(shown.x, m.uncertainty.bode.f_hz);
    const b = m.uncertainty.bode;
    const expected = plot.endsWith('mag') ? [b.mag, b.mag_hi, b.mag_lo].map((xs) => xs.map((x) => 20 * Math.log10(x))) : [b.phase_deg, b.phase_hi_deg, b.phase_lo_deg];
    for (let k = 0; k < 3; ++k) {
      for (let i = 0; i < b.f_hz.length; i += 11) close(String(shown.ys[k][i]), expected[k][i], `${plot} series ${k} point ${i}`);
    }
    // The model lies inside its band at every frequency.
    for (let i = 0; i < b.f_hz.length; ++i) assert.ok(shown.ys[2][i] <= shown.ys[0][i] + 1e-9 && shown.ys[0][i] <= shown.ys[1][i] + 1e-9, `${plot} at ${b.f_hz[i]} Hz`);
  }
  await page.screenshot({ path: join(artifacts, 'identification-band.png'), fullPage: true });
  assert.deepEqual(page.problems, []);
  await page.context().close();
});

test('OCC design and its analysis from the UI: the numbers shown are the REST results', async () => {
  const page = await openPage();
  await signIn(page, 'operator', `#/design?model=${seed.model}`);
  await page.waitForSelector('#occ-form');
  await page.selectOption('#occ-form select[name=variant]', 'dual_input');
  await page.selectOption('#occ-form select[name=domain]', 'continuous');
  await page.fill('#occ-form input[name=wp]', '1');
  await page.fill('#occ-form input[name=v]', '0.01');
  await page.fill('#occ-form input[name=r]', '1, 20');
  await page.fill('#occ-form input[name=ybar]', '200');
  await page.selectOption('#occ-form select[name=update]', 'fixed');
  await page.click('#occ-form button[type=submit]');
  await settled(page, /^#\/controllers\/\d+$/, 30000);
  const id = Number(page.url().match(/controllers\/(\d+)$/)[1]);
  const c = await admin.get(`controllers/${id}`);
  assert.equal(c.kind, 'occ_dual_input');
  assert.equal(c.design.update, 'fixed');
  assert.deepEqual(c.design.ybar, [200]);
  close(await page.textContent('#design-cost'), c.design.cost, 'cost');
  close(await page.textContent('#design-q'), c.design.q[0], 'q');
  close(await page.textContent('#design-y'), c.design.y[0][0], 'Y');
  assert.equal(Number(await page.textContent('#design-iterations')), c.design.iterations.length);
  assert.equal(await page.$eval('#plot-iter-y', (f) => Number(f.dataset.points)), c.design.iterations.length);
  assert.equal(await page.$$eval('#iterations tbody tr', (r) => r.length), c.design.iterations.length);
  assertPoly(await page.textContent('#k-continuous'), c.continuous.tf.num, c.continuous.tf.den, 'K(s)');
  // The design job that made it, linked.
  const designJob = (await admin.get('jobs?kind=design&limit=1000')).items.find((j) => j.result?.controller_id === id);
  assert.equal(c.job_id, designJob.id);
  assert.equal(await page.getAttribute('#made-by-job', 'href'), `#/jobs/${designJob.id}`);
  assert.equal(await page.textContent('#made-by-job'), `made by job ${designJob.id}`);

  // The sampled-loop analysis, from the controller's page.
  await page.fill('#analyze-form input[name=step]', '20');
  await page.click('#analyze-form button[type=submit]');
  await page.waitForSelector('#analyses .analysis', { timeout: 30000 });
  await settled(page, /^#\/controllers\/\d+$/);
  const jobId = Number(await page.$eval('#analyses .analysis', (e) => e.dataset.job));
  const job = await admin.get(`jobs/${jobId}`);
  assert.equal(job.request.controller_id, id);
  const a = job.result.analysis;
  const card = `#analysis-${jobId}`;
  const cell = (k) => page.textContent(`${card} [data-metric="${k}"]`);
  close(await cell('loop.gain_margin_db'), a.sampled.loop.gain_margin_db, 'gain margin');
  close(await cell('loop.phase_margin_deg'), a.sampled.loop.phase_margin_deg, 'phase margin');
  close(await cell('sampled.settling_time_s'), a.sampled.metrics.settling_time_s, 'sampled settling');
  close(await cell('sampled.rise_time_10_90_s'), a.sampled.metrics.rise_time_10_90_s, 'sampled rise');
  close(await cell('sampled.int_abs_u'), a.sampled.metrics.effort.int_abs_u, 'sampled effort');
  close(await cell('linear.overshoot_deg') || '0', a.step.metrics.overshoot_deg, 'linear overshoot');
  // Its step plots: the plotted data are the job's trajectories (sampled bench loop and linear loop).
  assert.equal(job.request.params.trajectory, true, 'an analysis from the UI asks for the trajectory');
  const plotData = (sel) => page.$eval(sel, (f) => f.uplot.data);
  for (const [k, part] of [['sampled', a.sampled], ['linear', a.step]]) {
    const tr = part.trajectory;
    assert.ok(tr?.t?.length > 100, `${k}: a trajectory of ${tr?.t?.length} samples`);
    assert.deepEqual(await plotData(`${card} #plot-step-${jobId}-${k}`), [tr.t, tr.r, tr.y], `${k}: r and y against t`);
    assert.deepEqual(await plotData(`${card} #plot-u-${jobId}-${k}`), [tr.t, tr.u], `${k}: u against t`);
  }
  assert.equal(await page.$(`${card} .no-trajectory`), null);
  // The same analysis on every member of the design model's family, one job each.
  const family = await admin.get(`families/${seed.family}`);
  const members = family.models.map((m) => m.id);
  assert.ok(members.length > 1, 'the identification test added a second member to the family');
  {
    await page.click('#analyze-form button[data-write=analyze-family]');
    await page.waitForFunction((n) => document.querySelectorAll('#analyses .analysis').length === n && document.querySelector('.view')?.dataset.ready === '1',
      1 + members.length, { timeout: 60000 });
    const mine = (await admin.get('jobs?kind=analyze&limit=1000')).items.filter((j) => j.request.controller_id === id && j.id !== jobId);
    assert.deepEqual(mine.map((j) => j.request.model_id).sort(), members.slice().sort());
    for (const j of mine) {
      close(await page.textContent(`#analysis-${j.id} [data-metric="loop.phase_margin_deg"]`), j.result.analysis.sampled.loop.phase_margin_deg, `phase margin on model ${j.request.model_id}`);
    }
    // All members' sampled steps on one chart, labelled by model and operating point.
    const runs = family.models.map((m) => ({ m, j: mine.find((j) => j.request.model_id === m.id) }));
    assert.equal(await page.$eval('#family-steps', (e) => e.dataset.jobs), runs.map(({ j }) => j.id).join(' '), 'the family run is shown');
    const trs = runs.map(({ j }) => j.result.analysis.sampled.trajectory);
    for (const tr of trs) assert.deepEqual(tr.t, trs[0].t, "the members' steps share their instants");
    const overlay = await page.$eval('#plot-family-step', (f) => ({ data: f.uplot.data, labels: f.uplot.series.slice(1).map((x) => x.label) }));
    assert.deepEqual(overlay.data, [trs[0].t, ...trs.map((tr) => tr.y), trs[0].r], 'y of every member, and r');
    runs.forEach(({ m }, i) => {
      assert.match(overlay.labels[i], new RegExp(`^y model ${m.id}, ${m.operating_point.rpm} rpm, ${m.operating_point.oil_psi} psi`), 'model and operating point');
      assert.equal(overlay.labels[i].endsWith(' (nominal)'), m.id === family.nominal_model_id);
    });
    assert.deepEqual(await plotData('#plot-family-u'), [trs[0].t, ...trs.map((tr) => tr.u)], 'u of every member');
  }
  await page.screenshot({ path: join(artifacts, 'design-result.png'), fullPage: true });
  seed.uiController = id;
  // Analyses stored without trajectories (the seeded ones) still show their metrics, with a note.
  await show(page, `#/controllers/${seed.occ}`);
  const old = await page.$$eval('#analyses .analysis', (cards) => cards.map((x) => ({ note: !!x.querySelector('.no-trajectory'), charts: x.querySelectorAll('figure').length,
    metric: x.querySelector('[data-metric="sampled.settling_time_s"]')?.textContent })));
  assert.ok(old.length >= 1);
  for (const o of old) assert.deepEqual([o.note, o.charts, Number.isFinite(num(o.metric))], [true, 0, true], JSON.stringify(o));
  assert.equal(await page.$('#family-steps'), null, 'no overlay without trajectories');
  assert.deepEqual(page.problems, []);
  await page.context().close();
});

test('model view: the closed-loop validation (Figs. 11-12) is the REST one; another experiment and the settle time from the form, a refusal beside it', async () => {
  // The REST answers, asked with a viewer's token (the endpoint's role).
  const api = client(server.url, tokens.viewer);
  const path = `models/${seed.model}/validation`;
  const rest = await api.get(path);
  const n = rest.y_time.length;
  assert.ok(n > 100, `${n} samples`);
  for (const k of ['r', 'y_measured', 'y_model']) assert.equal(rest[k].length, n, `${k} has one value per y_time`);
  assert.equal(rest.model_id, seed.model);
  assert.equal(rest.experiment_id, seed.experiment, "the model's own experiment by default");
  assert.ok(Number.isFinite(rest.nrmse), `nrmse ${rest.nrmse}`);
  // Another experiment: the first 40 s of the same CSV, so its series differ and its duration is
  // one a settle time can exceed.
  const lines = readFileSync(csvPath, 'utf8').split('\n');
  const head = lines.findIndex((l) => l.startsWith('t,'));
  const short = lines.filter((l, i) => i <= head || (l && Number(l.split(',')[0]) < 40)).join('\n') + '\n';
  const exp2 = await admin.post('experiments?name=PRBS%201500%20rpm%2C%20first%2040%20s', short, 'text/csv');
  const rest2 = await api.get(`${path}?experiment_id=${exp2.id}`);
  assert.equal(rest2.experiment_id, exp2.id);
  assert.notEqual(rest2.y_time.length, n, 'the other experiment has other series (so the re-render check can fail)');
  const tooLong = Math.ceil(exp2.duration_s) + 10;
  const refusal = await api.call('GET', `${path}?experiment_id=${exp2.id}&settle_s=${tooLong}`);
  assert.equal(refusal.status, 422, refusal.text);
  assert.equal(refusal.body.field, 'settle_s');
  const rest3 = await api.get(`${path}?experiment_id=${exp2.id}&settle_s=1`);
  assert.notEqual(rest3.nrmse, rest2.nrmse, 'the settle time changes the NRMSE');

  const page = await openPage();
  const asked = [];
  page.on('request', (r) => { const u = new URL(r.url()); if (u.pathname === `/api/v1/${path}`) asked.push(u.search); });
  await signIn(page, 'viewer', `#/models/${seed.model}`);
  await settled(page, new RegExp(`^#/models/${seed.model}$`));
  // The uPlot data itself, and the numbers (data-value is the API's exact value).
  const plotted = () => page.$eval('#plot-validation', (f) => ({ data: f.uplot.data, labels: f.uplot.series.slice(1).map((s) => s.label) }));
  const value = (id) => page.$eval(`#${id} .num`, (e) => e.dataset.value);
  const assertShown = async (v, what) => {
    const p = await plotted();
    assert.deepEqual(p.labels, ['reference r', 'measured y', 'model y'], what);
    assert.deepEqual(p.data, [v.y_time, v.r, v.y_measured, v.y_model], `${what}: the plotted series are the REST ones`);
    assert.equal(await value('validation-nrmse'), String(v.nrmse), `${what}: nrmse`);
    close(await page.textContent('#validation-nrmse'), v.nrmse, `${what}: nrmse shown`);
    assert.equal(await value('validation-offset'), String(v.output_offset), `${what}: output offset`);
    assert.equal(await value('validation-compared'), String(v.compared), `${what}: compared`);
    assert.equal(await value('validation-settle'), String(v.settle_s), `${what}: settle time`);
    assert.equal(await page.textContent('#validation-experiment'), String(v.experiment_id), `${what}: experiment`);
  };
  await assertShown(rest, 'default');
  assert.deepEqual(asked, [''], 'the first request is the default one');
  assert.equal(await page.inputValue('#validation-form select[name=experiment_id]'), String(seed.experiment));
  metrics.axe_model_validation = await axeCheck(page, 'the model validation');
  await page.screenshot({ path: join(artifacts, 'model-validation.png'), fullPage: true });

  // Another experiment from the form: the request carries it, the chart is drawn again.
  const redrawn = (query) => page.waitForFunction((q) => {
    const r = document.querySelector('#validation-result');
    return r?.dataset.state === 'shown' && r.dataset.query === q && document.querySelector('#plot-validation')?.uplot;
  }, query, { timeout: 15000 }).catch(async (e) => {
    const r = await page.$eval('#validation-result', (x) => ({ ...x.dataset }));
    throw new Error(`the validation for ${query} was not drawn: ${JSON.stringify(r)}, asked ${asked.join(' ')}`, { cause: e });
  });
  await page.selectOption('#validation-form select[name=experiment_id]', String(exp2.id));
  await page.click('#validation-form button[type=submit]');
  await redrawn(`experiment_id=${exp2.id}`);
  assert.equal(asked.at(-1), `?experiment_id=${exp2.id}`);
  assert.equal(await page.$$eval('#plot-validation', (f) => f.length), 1, 'one chart, replaced');
  await assertShown(rest2, `experiment ${exp2.id}`);
  // The parameters are in the hash: a reload shows the same.
  assert.equal(await page.evaluate(() => location.hash), `#/models/${seed.model}?experiment_id=${exp2.id}`);
  await page.reload();
  await settled(page, new RegExp(`^#/models/${seed.model}\\?experiment_id=${exp2.id}$`));
  await assertShown(rest2, `experiment ${exp2.id} after a reload`);
  assert.equal(await page.inputValue('#validation-form select[name=experiment_id]'), String(exp2.id));

  // A settle time past the experiment's end: the server's 422, beside the form, which stays.
  await page.fill('#validation-form input[name=settle_s]', String(tooLong));
  await page.click('#validation-form button[type=submit]');
  await page.waitForSelector('#validation-refused', { timeout: 15000 });
  assert.equal(asked.at(-1), `?experiment_id=${exp2.id}&settle_s=${tooLong}`);
  assert.equal(await page.textContent('#validation-refused'), `Validation refused: ${refusal.body.detail || refusal.body.title} (settle_s)`);
  assert.equal(await page.$('#plot-validation'), null, 'no chart for the refused parameters');
  assert.ok(await page.isEnabled('#validation-form button[type=submit]') && await page.isEditable('#validation-form input[name=settle_s]'), 'the form stays usable');
  await axeCheck(page, 'a refused validation');
  await page.screenshot({ path: join(artifacts, 'model-validation-refused.png'), fullPage: true });
  await page.fill('#validation-form input[name=settle_s]', '1');
  await page.click('#validation-form button[type=submit]');
  await redrawn(`experiment_id=${exp2.id}&settle_s=1`);
  assert.equal(await page.$('#validation-refused'), null, 'the refusal is gone');
  await assertShown(rest3, `experiment ${exp2.id}, settle 1 s`);
  // The refusal is the answer asked for (Chromium logs every 4xx as a failed resource).
  assert.deepEqual(page.problems.filter((p) => !new RegExp(`(HTTP 422: GET|status of 422).*settle_s=${tooLong}`).test(p)), []);
  await page.context().close();
});

test('model view: its own Bode (Figs. 8, 10) is the REST one in both domains, deep-linked, with the engine-cycle marker; a refusal beside it; made by its job', async () => {
  // A model outside any family (identified without one): before, the view had no Bode for it.
  const ident = await admin.job({ kind: 'identify', experiment_id: seed.experiment, params: { order: 2 } });
  const id = ident.result.model_id;
  const m = await admin.get(`models/${id}`);
  assert.equal(m.family_id, null);
  assert.equal(m.job_id, ident.id, 'the model names the job that made it');
  const api = client(server.url, tokens.viewer);
  const path = `models/${id}/bode`;
  const byDefault = await api.get(path);
  const discrete = await api.get(`${path}?domain=discrete`);
  const continuous = await api.get(`${path}?domain=continuous`);
  assert.equal(byDefault.domain, 'discrete', 'an identified model is drawn as stored, discrete');
  assert.notDeepEqual(continuous.phase_deg, discrete.phase_deg, 'the domains differ, so the equality checks can fail');
  const refusal = await api.call('GET', `${path}?domain=discrete&f_hi_hz=500`);
  assert.equal(refusal.status, 422, refusal.text);
  assert.equal(refusal.body.field, 'f_hi_hz');
  const wide = await api.get(`${path}?domain=continuous&f_hi_hz=500`);

  const page = await openPage();
  const asked = [];
  page.on('request', (r) => { const u = new URL(r.url()); if (u.pathname === `/api/v1/${path}`) asked.push(u.search); });
  await signIn(page, 'viewer', `#/models/${id}`);
  await settled(page, new RegExp(`^#/models/${id}$`));
  const plotted = (which) => page.$eval(`#plot-model-bode-${which}`, (f) => ({ data: f.uplot.data, markers: f.dataset.markers }));
  const assertBode = async (b, what) => {
    const mag = await plotted('mag');
    const phase = await plotted('phase');
    assert.deepEqual(mag.data, [b.frequencies_hz, b.magnitude_db], `${what}: the plotted magnitude is the REST one`);
    assert.deepEqual(phase.data, [b.frequencies_hz, b.phase_deg], `${what}: the plotted phase is the REST one`);
    // The engine-cycle frequency of the model's operating point, marked as on the family's chart.
    const cycle = b.operating_point.rpm / 120;
    assert.ok(b.frequencies_hz[0] < cycle && cycle < b.frequencies_hz.at(-1), `${what}: the engine cycle is in the range`);
    assert.equal(mag.markers, String(cycle), `${what}: magnitude marker`);
    assert.equal(phase.markers, String(cycle), `${what}: phase marker`);
    assert.equal(await page.$eval('#bode-form input[name=domain]:checked', (e) => e.value), b.domain, `${what}: the toggle shows the domain drawn`);
  };
  await assertBode(byDefault, 'default');
  assert.deepEqual(asked, [''], "the first request leaves the range to the server's defaults");
  assert.equal(await page.$('#plot-bode-mag'), null, 'no family Bode for a model outside a family');
  assert.equal(await page.getAttribute('#made-by-job', 'href'), `#/jobs/${ident.id}`);
  assert.equal(await page.textContent('#made-by-job'), `made by job ${ident.id}`);

  // The toggle: continuous, in the hash (a reload shows the same), then discrete again.
  const drawn = (query) => page.waitForFunction((q) => {
    const r = document.querySelector('#model-bode-result');
    return r?.dataset.state === 'shown' && r.dataset.query === q && document.querySelector('#plot-model-bode-phase')?.uplot;
  }, query, { timeout: 15000 }).catch(async (e) => {
    throw new Error(`the Bode for ${query} was not drawn: ${JSON.stringify(await page.$eval('#model-bode-result', (x) => ({ ...x.dataset })))}`, { cause: e });
  });
  await page.check('#bode-form input[name=domain][value=continuous]');
  await drawn('domain=continuous');
  assert.equal(asked.at(-1), '?domain=continuous');
  await assertBode(continuous, 'continuous');
  assert.equal(await page.evaluate(() => location.hash), `#/models/${id}?domain=continuous`);
  await page.reload();
  await settled(page, new RegExp(`^#/models/${id}\\?domain=continuous$`));
  await assertBode(continuous, 'continuous after a reload');
  await page.check('#bode-form input[name=domain][value=discrete]');
  await drawn('domain=discrete');
  await assertBode(discrete, 'discrete');

  // Above the discrete model's Nyquist frequency: the server's 422, beside the form, which stays.
  await page.fill('#bode-form input[name=f_hi_hz]', '500');
  await page.click('#bode-form button[type=submit]');
  await page.waitForSelector('#bode-refused', { timeout: 15000 });
  assert.equal(asked.at(-1), '?domain=discrete&f_hi_hz=500');
  assert.equal(await page.textContent('#bode-refused'), `Bode refused: ${refusal.body.detail} (f_hi_hz)`);
  assert.equal(await page.$('#plot-model-bode-mag'), null, 'no chart for the refused range');
  assert.equal(await page.evaluate(() => location.hash), `#/models/${id}?domain=discrete&f_hi_hz=500`);
  await axeCheck(page, 'a refused Bode');
  await page.screenshot({ path: join(artifacts, 'model-bode-refused.png'), fullPage: true });
  // No console error of the page's own and no page error: only Chromium's log of the 422 asked for.
  assert.deepEqual(page.problems.filter((p) => !/(HTTP 422: GET|status of 422).*bode\?domain=discrete&f_hi_hz=500/.test(p)), []);
  assert.ok(page.problems.every((p) => !/^page error/.test(p)));
  // The continuous form has no Nyquist limit: the same range is drawn.
  await page.check('#bode-form input[name=domain][value=continuous]');
  await drawn('domain=continuous&f_hi_hz=500');
  assert.equal(await page.$('#bode-refused'), null, 'the refusal is gone');
  await assertBode(wide, 'continuous to 500 Hz');
  await page.screenshot({ path: join(artifacts, 'model-bode.png'), fullPage: true });

  // "made by job N" opens that job; back returns to the same Bode.
  await page.click('#made-by-job');
  await settled(page, new RegExp(`^#/jobs/${ident.id}$`));
  assert.match(await page.textContent('h1'), new RegExp(`^Job ${ident.id}\\b`));
  await page.goBack();
  await settled(page, new RegExp(`^#/models/${id}\\?domain=continuous&f_hi_hz=500$`));
  await assertBode(wide, 'back from the job');

  // A family member: its own Bode and the family's, the same engine-cycle marker on both.
  await show(page, `#/models/${seed.model}`);
  const own = await plotted('mag');
  const fam = await page.$eval('#plot-bode-mag', (f) => f.dataset.markers);
  assert.equal(own.markers, '12.5');
  assert.ok(fam.split(' ').includes(own.markers), `family markers ${fam}`);
  // An entered model: no job made it, so no link; its Bode is the continuous one it was entered as.
  const entered = await admin.post('models', { name: 'entered by hand', model: { domain: 'continuous', a: [[-2]], b: [[1]], c: [[3]], d: [[0]] },
    operating_point: { rpm: 1200, oil_psi: 60 } });
  assert.equal(entered.job_id, null);
  await show(page, `#/models/${entered.id}`);
  assert.equal(await page.$('#made-by-job'), null, 'no "made by" for an entered model');
  const enteredBode = await api.get(`models/${entered.id}/bode`);
  await assertBode(enteredBode, 'entered model');
  assert.deepEqual(page.problems.filter((p) => !/(HTTP 422: GET|status of 422).*bode\?domain=discrete&f_hi_hz=500/.test(p)), []);
  await page.context().close();
});

test('engine-cycle mode: removed with one click from the model view', { skip: !existsSync(ctlBin) && `no vvtctl at ${ctlBin}` }, async () => {
  // A closed-loop PRBS experiment on the simulated phaser (its cam-torque ripple at rpm/120 Hz), and
  // the 4th-order model with output covariances from the data that carries that mode.
  const { execFileSync } = await import('node:child_process');
  const csv = execFileSync(ctlBin, ['simulate', '--plan', 'prbs_id', '--kp', '0.1', '--prbs-order', '13', '--amplitude', '12', '--nominal', '14',
    '--periods', '1', '--settle', '2', '--rpm', '1500', '--oil-psi', '60', '--seed', '1500'], { encoding: 'utf8', maxBuffer: 64 << 20 });
  const exp = await admin.post('experiments?name=simulated%20PRBS%201500%20rpm', csv, 'text/csv');
  const ident = await admin.job({ kind: 'identify', experiment_id: exp.id, params: { order: 4, covariance: 'data' } });
  const m4 = await admin.get(`models/${ident.result.model_id}`);
  assert.ok(m4.residual_resonance, 'the simulated data shows the engine-cycle resonance');
  const page = await openPage();
  await signIn(page, 'operator', `#/models/${m4.id}`);
  await settled(page, /^#\/models\/\d+$/);
  const button = page.locator('button[data-write=remove-mode]');
  assert.match(await button.textContent(), /Remove the 12\.5\d* Hz mode/);
  await button.click();
  await page.waitForFunction((id) => location.hash !== `#/models/${id}`, m4.id, { timeout: 30000 });
  await settled(page, /^#\/models\/\d+$/, 30000);
  const id = Number(page.url().match(/models\/(\d+)$/)[1]);
  const m = await admin.get(`models/${id}`);
  close(String(m.removed_mode_hz), m4.residual_resonance.frequency_hz, 'removed mode');
  assert.equal(await page.textContent('#model-order'), String(m.order));
  assert.equal(await page.textContent('#model-states'), String(m.a.length));
  assert.ok(m.a.length < m4.a.length, `states ${m4.a.length} -> ${m.a.length}`);
  assertPoly(await page.textContent('#tf-continuous'), m.continuous.tf.num, m.continuous.tf.den, 'G(s) without the mode');
  assert.deepEqual(page.problems, []);
  await page.context().close();
});

test('comparison: Table 3 from the stored analyses, CSV and PNG export', async () => {
  const page = await openPage();
  await signIn(page, 'viewer', '#/compare');
  await page.waitForSelector('.view[data-ready="1"] #table3');
  const jobs = (await admin.get('jobs?kind=analyze&status=succeeded&limit=1000')).items;
  const rows = await page.$$eval('#table3 tbody tr', (r) => r.map((x) => ({ job: Number(x.dataset.job),
    settling: x.querySelector('[data-metric=settling_time_s]')?.textContent, effort: x.querySelector('[data-metric=int_abs_u]')?.textContent })));
  assert.equal(rows.length, jobs.length, 'one row per analyze job');
  for (const r of rows) {
    const j = jobs.find((x) => x.id === r.job);
    close(r.settling, j.result.analysis.sampled.metrics.settling_time_s, `settling of job ${r.job}`);
    close(r.effort, j.result.analysis.sampled.metrics.effort.int_abs_u, `effort of job ${r.job}`);
  }
  const [csv] = await Promise.all([page.waitForEvent('download'), page.click('#export-table-csv')]);
  const text = readFileSync(await csv.path(), 'utf8').trim().split('\n');
  assert.match(text[0], /^controller_id,controller,kind,model_id,rpm,oil_psi,loop,step_deg,overshoot_deg,settling_time_s/);
  assert.equal(text.length, jobs.length + 1);
  const [png] = await Promise.all([page.waitForEvent('download'), page.click('#plot-compare-time figcaption button')]);
  const bytes = readFileSync(await png.path());
  assert.equal(bytes.subarray(1, 4).toString(), 'PNG');
  assert.ok(bytes.length > 2000, 'the PNG has a drawing');
  assert.deepEqual(page.problems, []);
  await page.context().close();
});

// The campaign report of api/campaign.md as the view reads it: what a value is shown as ("—" for
// null), and the lineage every Table 3 cell carries.
const SIDES = ['advance', 'retard'];
const METRICS = ['overshoot_deg', 'settling_s', 'rise_s', 'effort_vs'];
const labelsOf = (rows) => [...new Set(rows.flatMap((r) => Object.keys(r).filter((k) => r[k] && typeof r[k] === 'object' && 'experiment_id' in r[k])))]
  .sort((a, b) => ['pi', 'occ'].indexOf(a) - ['pi', 'occ'].indexOf(b));
const plotId = (x) => String(x).replace(/[^0-9a-z]/gi, '_');

// Table 3 as shown against the report: every cell, its link to the experiment and its lineage.
async function assertTable3(page, report) {
  const rows = report.table3.rows;
  const labels = labelsOf(rows);
  assert.deepEqual(labels.slice(0, 2), ['pi', 'occ'], 'PI and OCC columns');
  const shown = await page.$$eval('#campaign-table3 tbody tr.op', (trs) => trs.map((tr) => ({
    rpm: Number(tr.dataset.rpm), psi: Number(tr.dataset.psi),
    cells: [...tr.querySelectorAll('td[data-metric]')].map((td) => ({ side: td.dataset.side, metric: td.dataset.metric, label: td.dataset.label,
      text: td.textContent.trim(), value: td.querySelector('.num')?.dataset.value, href: td.querySelector('a')?.getAttribute('href'), title: td.querySelector('a')?.title })),
    lineage: [...tr.nextElementSibling.querySelectorAll('a')].map((a) => a.getAttribute('href')),
  })));
  assert.equal(shown.length, rows.length, 'one table row per operating point');
  rows.forEach((row, i) => {
    const r = shown[i];
    assert.deepEqual([r.rpm, r.psi], [row.rpm, row.oil_psi], `row ${i} operating point`);
    assert.equal(r.cells.length, SIDES.length * METRICS.length * labels.length, `row ${i} cells`);
    for (const c of r.cells) {
      const side = row[c.label];
      const want = side?.[c.side]?.[c.metric] ?? null;
      const what = `${row.rpm} rpm ${row.oil_psi} psi ${c.side} ${c.metric} ${c.label}`;
      if (want === null) assert.equal(c.text, '—', `${what}: null is shown as —`);
      else close(c.text, want, what);
      assert.equal(c.href, `#/experiments/${side.experiment_id}`, `${what} links to its experiment`);
      for (const [k, v] of [['experiment', side.experiment_id], ['deployment', side.deployment_id], ['controller', side.controller_id]]) {
        if (v != null) assert.match(c.title, new RegExp(`${k} ${v}\\b`), `${what}: lineage ${k}`);
      }
    }
    for (const l of labels) {
      if (!row[l]) continue;
      assert.ok(r.lineage.includes(`#/experiments/${row[l].experiment_id}`), `row ${i} ${l}: experiment lineage link`);
      if (row[l].controller_id != null) assert.ok(r.lineage.includes(`#/controllers/${row[l].controller_id}`), `row ${i} ${l}: controller lineage link`);
    }
  });
}

// Every chart of the report drew, with its number of series.
async function assertReportCharts(page, report) {
  const fig = (id) => page.$eval(`#${id}`, (f) => {
    const c = f.querySelector('canvas');
    return { series: f.uplot.series.length - 1, points: f.uplot.data[0].length, w: c.width, h: c.height,
      widths: f.uplot.series.slice(1).map((s) => s.width), labels: f.uplot.series.slice(1).map((s) => s.label) };
  });
  const groups = new Map();
  for (const s of report.steps) groups.set(`${s.rpm}:${s.oil_psi}`, [...(groups.get(`${s.rpm}:${s.oil_psi}`) || []), s]);
  assert.ok(groups.size >= 1, 'the report has step overlays');
  for (const runs of groups.values()) {
    const pid = `${plotId(runs[0].rpm)}-${plotId(runs[0].oil_psi)}`;
    const step = await fig(`plot-step-${pid}`);
    assert.ok(step.w > 0 && step.h > 0, `step overlay ${pid} canvas ${step.w}x${step.h}`);
    assert.equal(step.series, 1 + runs.length, `step overlay ${pid}: r and y of each controller (${step.labels})`);
    assert.ok(step.points >= Math.max(...runs.map((x) => x.measurements.t_s.length)), `step overlay ${pid}: every measurement`);
    const effort = await fig(`plot-effort-${pid}`);
    assert.ok(effort.w > 0 && effort.h > 0, `effort ${pid} canvas`);
    assert.equal(effort.series, runs.length, `effort ${pid}: u of each controller`);
    assert.deepEqual(effort.labels.map((l) => l.replace(/^u /, '').toLowerCase()), runs.map((x) => x.label).sort((a, b) => ['pi', 'occ'].indexOf(a) - ['pi', 'occ'].indexOf(b)));
  }
  const withBode = report.family.models.filter((m) => m.bode);
  for (const id of ['plot-family-mag', 'plot-family-phase']) {
    const b = await fig(id);
    assert.ok(b.w > 0 && b.h > 0, `${id} canvas`);
    assert.equal(b.series, withBode.length, `${id}: one series per family model`);
    withBode.forEach((m, i) => assert.equal(b.widths[i] > 2, m.nominal, `${id}: the nominal model is highlighted (${b.labels[i]})`));
  }
  for (const d of report.designs.filter((x) => x.iterations?.length)) {
    const n = Math.max(...d.iterations.map((it) => it.y.length));
    const ybar = [].concat(d.params?.ybar ?? []).filter((x, i) => typeof x === 'number' && i < n).length;
    const it = await fig(`plot-iter-${plotId(d.label)}`);
    assert.equal(it.points, d.iterations.length, `${d.label}: one point per iteration`);
    assert.equal(it.series, n + ybar, `${d.label}: each diagonal of Y (and Ȳ)`);
  }
}

async function axeCheck(page, what) {
  const result = await new AxeBuilder({ page }).setLegacyMode(true).options({ resultTypes: ['violations'] }).analyze();
  const bad = result.violations.filter((v) => ['serious', 'critical'].includes(v.impact));
  assert.deepEqual(bad.map((v) => `${v.id}: ${v.help} — ${v.nodes.map((n) => n.target.join(' ')).slice(0, 3).join(', ')}`), [], `axe on ${what}`);
  return result.violations.map((v) => `${v.impact} ${v.id} (${v.nodes.length})`);
}

// The campaign resource the server would give for the example report (every step done).
function fixtureCampaign(report, id = report.campaign.id) {
  const steps = {};
  const put = (k, result) => { steps[k] = { status: 'done', result, updated_at: report.generated_at }; };
  put('family', { family_id: report.family.id });
  for (const m of report.mode_removal) put(`identify:${m.rpm}:${m.oil_psi}`, { experiment_id: m.experiment_id, model4_id: m.model_id });
  put('nominal', { model_id: report.family.nominal_model_id });
  for (const d of report.designs) put(`design:${d.label}`, { controller_id: d.controller_id, job_id: d.job_id });
  for (const d of report.designs) put(`validate:${d.label}`, { ok: d.validation.ok });
  for (const row of report.table3.rows) for (const l of ['pi', 'occ']) {
    put(`step:${row.rpm}:${row.oil_psi}:${l}`, { bench_id: row.bench_id, deployment_id: row[l].deployment_id, controller_id: row[l].controller_id, experiment_id: row[l].experiment_id });
  }
  put('compare', { job_id: report.job_id });
  return { id, name: report.campaign.name, config: { points: report.table3.rows.map((r) => [r.rpm, r.oil_psi]), hold_s: 4 }, steps, has_report: true, report_job_id: report.job_id,
    created_at: report.campaign.created_at, updated_at: report.generated_at };
}

// Serves the example report (tests/data/campaign-report-example.json) for campaign 3, and a
// campaign 4 that runs (one step started, no report) until finish() is called, then has it too.
async function routeFixture(page) {
  const report = JSON.parse(readFileSync(join(root, 'tests/data/campaign-report-example.json'), 'utf8'));
  const done = fixtureCampaign(report);
  const later = { ...fixtureCampaign(report, 4), name: 'running campaign' };
  const report4 = { ...report, campaign: { ...report.campaign, id: 4, name: later.name } };
  let built = false;
  const running = () => {
    const steps = Object.fromEntries(Object.entries(later.steps).filter(([k]) => k !== 'compare'));
    steps['step:1500:60:occ'] = { ...steps['step:1500:60:occ'], status: 'started' };
    return { ...later, steps, has_report: false, report_job_id: null };
  };
  await page.route(/\/api\/v1\/campaigns(\/|\?|$)/, (route) => {
    const u = new URL(route.request().url());
    const m = u.pathname.match(/^\/api\/v1\/campaigns(?:\/(\d+)(\/report)?)?$/);
    let body = null;
    if (m && !m[1]) body = { items: [later, done].map(({ steps, config, ...rest }) => rest), total: 2, limit: 100, offset: 0, next: null };
    else if (m?.[1] === '3') body = m[2] ? report : done;
    else if (m?.[1] === '4') body = m[2] ? report4 : (built ? later : running());
    if (!body) return route.fulfill({ status: 404, contentType: 'application/problem+json', body: '{"title":"Not Found"}' });
    return route.fulfill({ status: 200, contentType: 'application/json', body: JSON.stringify(body) });
  });
  return { report, finish: () => { built = true; } };
}

test('comparison view on the example report (routed fixture): Table 3, lineage, plots, designs, refresh while running, roles, axe, 1280 and 768 px', async () => {
  const page = await openPage();
  const fixture = await routeFixture(page);
  const { report } = fixture;
  await signIn(page, 'viewer', '#/campaigns');
  await settled(page, /^#\/campaigns$/);
  assert.equal(await page.$eval('nav#nav a[aria-current=page]', (a) => a.textContent), 'Comparison');
  const listed = await page.$$eval('#campaigns tbody tr[data-id]', (r) => r.map((x) => ({ ...x.dataset })));
  assert.deepEqual(listed.map((x) => x.id), ['4', '3']);
  const c3 = fixtureCampaign(report);
  assert.equal(Number(listed[1].done), Object.keys(c3.steps).length);
  assert.equal(listed[1].report, '1');
  assert.equal(listed[0].report, '0');
  assert.ok(await page.$('#link-analyze-compare[href="#/compare"]'), 'the simulated comparison is linked');

  await page.click('#campaigns tr[data-id="3"] a >> nth=1');
  await settled(page, /^#\/campaigns\/3$/);
  // Names and reasons from the API are text, never markup.
  assert.equal(await page.textContent('h1'), `Campaign 3: ${report.campaign.name}`);
  assert.equal(await page.$$eval('main b', (b) => b.length), 0, 'no markup from the report');
  assert.doesNotMatch(await page.innerText('main'), /^(null|undefined)$|\[object /m, 'a stray null, undefined or object is shown');
  assert.equal(await page.$eval('#campaign-progress', (e) => e.dataset.finished), '1');
  await assertTable3(page, report);
  // The PI retard at 1500 rpm never settled: "—", marked.
  assert.equal(await page.textContent('#campaign-table3 tr[data-rpm="1500"] td[data-side=retard][data-metric=settling_s][data-label=pi]'), '—');
  assert.ok(await page.$('#campaign-table3 tr[data-rpm="1500"] td.unsettled[data-side=retard][data-label=pi]'));
  await assertReportCharts(page, report);
  // Designs: verdict, validation per family model with the server's reason, shown as text.
  for (const d of report.designs) {
    const card = `#design-${plotId(d.label)}`;
    assert.equal(await page.$eval(`${card} .validation-verdict`, (e) => e.dataset.ok), d.validation.ok ? '1' : '0', `${d.label} validation`);
    assert.equal(await page.$eval(`${card} a[data-lineage=controller]`, (a) => a.getAttribute('href')), `#/controllers/${d.controller_id}`);
    for (const m of d.validation.models) {
      const tr = `${card} table.validation tr[data-model="${m.model_id}"]`;
      close(await page.textContent(`${tr} [data-metric=gain_margin_db]`), m.gain_margin_db, `${d.label} GM on ${m.model_id}`);
      close(await page.textContent(`${tr} [data-metric=phase_margin_deg]`), m.phase_margin_deg, `${d.label} PM on ${m.model_id}`);
      close(await page.textContent(`${tr} [data-metric=spectral_radius]`), m.spectral_radius, `${d.label} spectral radius on ${m.model_id}`);
      assert.equal(await page.textContent(`${tr} td.reason`), m.reason);
    }
  }
  // CSV: the report's numbers, empty where null.
  const [csv] = await Promise.all([page.waitForEvent('download'), page.click('#export-campaign-csv')]);
  const lines = readFileSync(await csv.path(), 'utf8').trim().split('\n');
  assert.equal(await page.$$eval('a[download]', (a) => a.length), 0, 'the download anchor is gone (an empty link fails axe)');
  assert.equal(lines.length, 1 + report.table3.rows.length);
  const head = lines[0].split(',');
  const row1500 = lines[2].split(',');
  assert.equal(row1500[head.indexOf('retard_settling_s_pi')], '');
  assert.equal(Number(row1500[head.indexOf('advance_overshoot_deg_occ')]), report.table3.rows[1].occ.advance.overshoot_deg);
  assert.equal(await page.$$eval('[data-write]', (e) => e.length), 0, 'a viewer sees no Rebuild button');
  metrics.axe_campaign_fixture = await axeCheck(page, 'the campaign (fixture)');
  await page.screenshot({ path: join(artifacts, 'campaign-fixture.png'), fullPage: true });

  // A running campaign: its steps are read again every 2 s, and the report shows up when built.
  await show(page, '#/campaigns/4');
  assert.equal(await page.$eval('#campaign-progress', (e) => e.dataset.finished), '0');
  assert.equal(await page.$eval('#campaign-progress', (e) => e.dataset.started), '1');
  assert.ok(await page.$('#no-report'));
  await new Promise((r) => setTimeout(r, 2500));
  assert.ok(await page.$('#no-report'), 'still running after a refresh');
  fixture.finish();
  await page.waitForSelector('#campaign-progress[data-finished="1"] ~ #campaign-report #campaign-table3', { timeout: 10000 });
  await page.waitForFunction(() => [...document.querySelectorAll('figure.chart')].every((f) => f.querySelector('canvas')));
  await assertTable3(page, report);
  assert.deepEqual(page.problems, []);

  // An operator gets the Rebuild button; at 768 px the page does not scroll sideways.
  const op = await openPage({ width: 768, height: 1024 });
  await routeFixture(op);
  await signIn(op, 'operator', '#/campaigns/3');
  await settled(op, /^#\/campaigns\/3$/);
  assert.equal(await op.textContent('#rebuild-report'), 'Rebuild report');
  const [sw, w] = await op.evaluate(() => [document.documentElement.scrollWidth, window.innerWidth]);
  assert.ok(sw <= w, `the campaign is ${sw} px wide in a ${w} px window`);
  await op.screenshot({ path: join(artifacts, 'campaign-fixture-768.png'), fullPage: true });
  assert.deepEqual(op.problems, []);
  await op.context().close();
  await page.context().close();
});

// vvtctl with the campaign verb (the server's campaigns and the CLI that drives them).
function ctlHasCampaign() {
  if (!existsSync(ctlBin)) return false;
  const r = spawnSync(ctlBin, ['campaign', '--help'], { encoding: 'utf8', timeout: 10000 });
  return !/unknown verb/.test(`${r.stdout}${r.stderr}`) && r.error === undefined;
}

test('comparison view of a real campaign (3 vvt-agents accelerated 20, vvtctl campaign): progress while it runs, Table 3 equal to the report, lineage, plots, rebuild, viewer, axe, 768 px', async (t) => {
  if (!seed.campaigns || !ctlHasCampaign()) {
    t.skip(!seed.campaigns ? 'the server has no /api/v1/campaigns' : `no campaign verb in ${ctlBin} (VVT_CTL_BIN)`);
    return;
  }
  assert.ok(agentBin, `no vvt-agent binary at ${agentPath} (VVT_AGENT_BIN)`);
  await Promise.all([1, 2, 3].map((i) => startAgent(t, `campaign bench ${i}`, 20)));
  const last = (await admin.get('campaigns?limit=1')).items[0]?.id ?? 0;
  const ctl = spawn(ctlBin, ['campaign', '--points', '1500:60', '--hold', '2'], {
    env: { ...process.env, VVT_SERVER: server.url, VVT_TOKEN: tokens.operator }, stdio: ['ignore', 'pipe', 'pipe'] });
  let ctlOut = '';
  ctl.stdout.on('data', (d) => { ctlOut = (ctlOut + d).slice(-4000); });
  ctl.stderr.on('data', (d) => { ctlOut = (ctlOut + d).slice(-4000); });
  const exited = new Promise((r) => ctl.on('exit', (code, signal) => r(code ?? signal)));
  t.after(() => { if (ctl.exitCode === null) ctl.kill('SIGTERM'); });
  let id = null;
  for (let i = 0; i < 300 && !id; i++) {
    const c = (await admin.get('campaigns?limit=1')).items[0];
    if (c && c.id > last) id = c.id;
    else {
      assert.equal(ctl.exitCode, null, `vvtctl campaign exited before creating its campaign: ${ctlOut}`);
      await new Promise((r) => setTimeout(r, 100));
    }
  }
  assert.ok(id, `no campaign created: ${ctlOut}`);
  const t0 = Date.now();

  // The page follows the campaign while it runs: its steps are read again until the report is there.
  const page = await openPage();
  await signIn(page, 'operator', `#/campaigns/${id}`);
  await settled(page, new RegExp(`^#/campaigns/${id}$`));
  const first = await page.$eval('#campaign-progress', (e) => ({ ...e.dataset }));
  assert.equal(first.finished, '0', 'the campaign was still running when the page opened');
  await page.waitForSelector('#campaign-progress[data-finished="1"] ~ #campaign-report #campaign-table3', { timeout: 200000 }).catch((e) => {
    throw new Error(`the campaign did not finish in the page: ${ctlOut}`, { cause: e });
  });
  await page.waitForFunction(() => [...document.querySelectorAll('figure.chart')].every((f) => f.querySelector('canvas')));
  assert.equal(await exited, 0, `vvtctl campaign: ${ctlOut}`);
  const campaign = await admin.get(`campaigns/${id}`);
  const report = await admin.get(`campaigns/${id}/report`);
  const steps = Object.values(campaign.steps);
  const last_ = await page.$eval('#campaign-progress', (e) => ({ ...e.dataset }));
  assert.equal(Number(last_.done), steps.filter((s) => s.status === 'done').length);
  assert.equal(Number(last_.total), steps.length);
  assert.ok(Number(first.done) < Number(last_.done), `steps done ${first.done} -> ${last_.done} in the page`);
  metrics.campaign = { id, seconds: (Date.now() - t0) / 1000, steps: steps.length, rows: report.table3.rows.length, overlays: report.steps.length,
    agents: 'vvt-agent --driver sim --accelerated 20 (3)', command: 'vvtctl campaign --points 1500:60 --hold 2' };

  // Table 3: one row (1500 rpm, 60 psi), every number the report's, every cell its experiment.
  assert.equal(report.table3.rows.length, 1);
  await assertTable3(page, report);
  await assertReportCharts(page, report);
  const row = report.table3.rows[0];
  for (const l of ['pi', 'occ']) {
    const key = `step:${row.rpm}:${row.oil_psi}:${l}`;
    const step = Object.entries(campaign.steps).find(([k]) => k === key || k === `step:${Number(row.rpm)}:${Number(row.oil_psi)}:${l}`)?.[1];
    assert.ok(step, `the campaign recorded ${key}: ${Object.keys(campaign.steps)}`);
    assert.equal(row[l].experiment_id, step.result.experiment_id, `${key}: the report's experiment is the recorded one`);
  }
  for (const d of report.designs) {
    assert.equal(await page.$eval(`#design-${plotId(d.label)} a[data-lineage=controller]`, (a) => a.getAttribute('href')), `#/controllers/${d.controller_id}`);
    assert.equal(await page.$eval(`#design-${plotId(d.label)} .validation-verdict`, (e) => e.dataset.ok), d.validation.ok ? '1' : '0', `${d.label} validation verdict`);
  }
  assert.doesNotMatch(await page.innerText('main'), /^(null|undefined)$|\[object /m, 'a stray null, undefined or object is shown');
  metrics.axe_campaign = await axeCheck(page, 'the campaign');
  await page.screenshot({ path: join(artifacts, 'campaign.png'), fullPage: true });
  // A cell's link opens the experiment it came from, recorded on the bench of the row; back returns.
  const cell = `#campaign-table3 tr.op td[data-side=advance][data-metric=overshoot_deg][data-label=pi] a`;
  await page.click(cell);
  await settled(page, new RegExp(`^#/experiments/${row.pi.experiment_id}$`));
  assert.match(await page.textContent('h1'), new RegExp(`^Experiment ${row.pi.experiment_id}:`));
  const exp = await admin.get(`experiments/${row.pi.experiment_id}`);
  assert.equal(exp.bench_id, row.pi.bench_id ?? row.bench_id, 'the experiment ran on the row\'s bench');
  await page.goBack();
  await settled(page, new RegExp(`^#/campaigns/${id}$`));

  // Rebuild the report (an operator): a compare job, followed, and the new report shown.
  const before_ = campaign.report_job_id;
  await page.click('#rebuild-report');
  await page.waitForSelector('.job-panel[data-status]', { timeout: 60000 });
  assert.equal(await page.$eval('.job-panel', (e) => e.dataset.status), 'succeeded');
  const rebuilt = await admin.get(`campaigns/${id}`);
  assert.notEqual(rebuilt.report_job_id, before_);
  await page.waitForFunction((j) => document.querySelector('#campaign-has-report a')?.textContent === `job ${j}`, rebuilt.report_job_id);
  const job = await admin.get(`jobs/${rebuilt.report_job_id}`);
  assert.equal(job.kind, 'compare');
  assert.equal(job.request.campaign_id, id);
  await page.waitForSelector('#campaign-table3');
  await assertTable3(page, await admin.get(`campaigns/${id}/report`));

  // The list shows it with its steps and report.
  await show(page, '#/campaigns');
  const listed = await page.$eval(`#campaigns tr[data-id="${id}"]`, (e) => ({ ...e.dataset }));
  assert.equal(listed.report, '1');
  assert.equal(Number(listed.done), steps.filter((s) => s.status === 'done').length);
  await page.screenshot({ path: join(artifacts, 'campaigns.png'), fullPage: true });
  assert.deepEqual(page.problems, []);
  await page.context().close();

  // A viewer: the same page, no Rebuild button; at 768 px nothing scrolls sideways.
  const viewer = await openPage({ width: 768, height: 1024 });
  await signIn(viewer, 'viewer', `#/campaigns/${id}`);
  await settled(viewer, new RegExp(`^#/campaigns/${id}$`));
  assert.equal(await viewer.$('#rebuild-report'), null, 'a viewer sees no Rebuild button');
  assert.equal(await viewer.$$eval('[data-write]', (e) => e.length), 0);
  await assertTable3(viewer, await admin.get(`campaigns/${id}/report`));
  const [sw, w] = await viewer.evaluate(() => [document.documentElement.scrollWidth, window.innerWidth]);
  assert.ok(sw <= w, `the campaign is ${sw} px wide in a ${w} px window`);
  await viewer.screenshot({ path: join(artifacts, 'campaign-768.png'), fullPage: true });
  assert.equal((await client(server.url, tokens.viewer).call('POST', 'jobs', { kind: 'compare', campaign_id: id })).status, 403, 'a forged rebuild is refused');
  assert.deepEqual(viewer.problems, []);
  await viewer.context().close();
});

test('experiments: CSV import and export through the UI round-trip', async () => {
  const page = await openPage();
  await signIn(page, 'operator', '#/experiments');
  await page.waitForSelector('#import-form');
  await page.setInputFiles('#import-form input[type=file]', csvPath);
  await page.fill('#import-form input[name=name]', 'imported from the browser');
  await page.click('#import-form button[type=submit]');
  await settled(page, /^#\/experiments\/\d+$/, 30000);
  const id = Number(page.url().match(/experiments\/(\d+)$/)[1]);
  const e = await admin.get(`experiments/${id}`);
  assert.equal(e.name, 'imported from the browser');
  assert.equal(e.tick_count, seed.ticks);
  assert.equal(await page.$eval('#plot-u', (f) => Number(f.dataset.points)), e.tick_count);
  const [dl] = await Promise.all([page.waitForEvent('download'), page.click('#export-csv')]);
  const exported = readFileSync(await dl.path(), 'utf8');
  const rest = await admin.call('GET', `experiments/${id}/samples.csv`);
  assert.equal(exported, rest.text);
  assert.deepEqual(page.problems, []);
  await page.context().close();
});

test('experiments: the filters are the API query (kind, status, rpm range, dates), deep-linked, and the back button restores them', async () => {
  // Experiments at three speeds: the CSV's own 1500 rpm and copies at 900 and 2500.
  const csv = readFileSync(csvPath, 'utf8');
  assert.match(csv, /^# rpm: 1500$/m);
  const made = [];
  for (const rpm of [900, 2500]) made.push(await admin.post(`experiments?name=filter%20${rpm}`, csv.replace(/^# rpm: 1500$/m, `# rpm: ${rpm}`), 'text/csv'));
  assert.deepEqual(made.map((e) => e.operating_point.rpm), [900, 2500]);
  const day = made[0].created_at.slice(0, 10);
  const next = new Date(Date.parse(day) + 86400e3).toISOString().slice(0, 10);
  const page = await openPage();
  const asked = [];
  page.on('request', (r) => { const u = new URL(r.url()); if (u.pathname === '/api/v1/experiments' && r.method() === 'GET') asked.push(u.searchParams); });
  await signIn(page, 'viewer', '#/experiments');
  await settled(page, /^#\/experiments$/);
  const shownIds = () => page.$$eval('#experiments tbody tr[data-id]', (r) => r.map((x) => Number(x.dataset.id)));
  const restIds = async (query) => (await admin.get(`experiments?${query}${query ? '&' : ''}limit=1000`)).items.map((e) => e.id);
  const everything = await restIds('');
  assert.deepEqual(await shownIds(), everything);
  // Each deep link: the rows shown are the REST answer to the same query, which the page sent.
  const cases = [
    `kind=import&rpm_min=1000&rpm_max=2000`, 'rpm_min=2000', 'rpm_max=1000', 'rpm_min=900&rpm_max=900',
    'kind=prbs', 'status=failed', 'status=complete&rpm_min=2500',
    `created_after=${day}`, `created_before=${day}`, `created_after=${next}`, `created_before=${next}&rpm_max=1000`,
  ];
  const sizes = {};
  for (const query of cases) {
    asked.length = 0;
    await show(page, `#/experiments?${query}`);
    const want = await restIds(query);
    assert.deepEqual(await shownIds(), want, query);
    sizes[query] = want.length;
    const sent = asked.at(-1);
    for (const [k, v] of new URLSearchParams(query)) assert.equal(sent?.get(k), v, `${query}: ${k} went to the API`);
    assert.match(await page.textContent('#exp-count'), new RegExp(`^${want.length} experiments? match`));
  }
  // The queries do narrow, so the equality above can fail: each speed alone, and the date bounds.
  assert.ok(sizes['rpm_min=2000'] >= 1 && sizes['rpm_min=2000'] < everything.length);
  assert.ok(sizes['rpm_max=1000'] >= 1 && sizes['rpm_max=1000'] < everything.length);
  assert.ok(sizes['kind=import&rpm_min=1000&rpm_max=2000'] >= 1 && sizes['rpm_min=900&rpm_max=900'] >= 1, 'the seeded 1500 and 900 rpm imports');
  assert.equal(sizes[`created_after=${next}`], 0);
  assert.ok(sizes[`created_after=${day}`] >= 3);
  // The form: a change is a new history entry with the filter in the hash; back restores the
  // previous filter in the form and in the list.
  await show(page, '#/experiments');
  await page.selectOption('#exp-filters select[name=kind]', 'import');
  await settled(page, /^#\/experiments\?kind=import$/);
  assert.equal(await page.evaluate(() => document.activeElement?.name), 'kind', 'the changed filter keeps the focus');
  await page.fill('#exp-filters input[name=rpm_min]', '2000');
  await page.press('#exp-filters input[name=rpm_min]', 'Enter');
  await settled(page, /^#\/experiments\?kind=import&rpm_min=2000$/);
  assert.deepEqual(await shownIds(), await restIds('kind=import&rpm_min=2000'));
  await page.fill('#exp-filters input[name=created_before]', day);
  await page.press('#exp-filters input[name=created_before]', 'Enter');
  await settled(page, new RegExp(`^#/experiments\\?kind=import&rpm_min=2000&created_before=${day}$`));
  assert.deepEqual(await shownIds(), []);
  await page.goBack();
  await settled(page, /^#\/experiments\?kind=import&rpm_min=2000$/);
  assert.equal(await page.inputValue('#exp-filters input[name=rpm_min]'), '2000');
  assert.equal(await page.inputValue('#exp-filters input[name=created_before]'), '');
  assert.deepEqual(await shownIds(), await restIds('kind=import&rpm_min=2000'));
  await page.goBack();
  await settled(page, /^#\/experiments\?kind=import$/);
  assert.equal(await page.inputValue('#exp-filters select[name=kind]'), 'import');
  assert.equal(await page.inputValue('#exp-filters input[name=rpm_min]'), '');
  assert.deepEqual(await shownIds(), await restIds('kind=import'));
  await page.goBack();
  await settled(page, /^#\/experiments$/);
  assert.deepEqual(await shownIds(), await restIds(''));
  assert.deepEqual(page.problems, []);
  // A filter the server refuses (rpm_min above rpm_max, 422): its reason, beside the form.
  await show(page, '#/experiments?rpm_min=3000&rpm_max=1000');
  const refusal = await client(server.url, tokens.viewer).call('GET', 'experiments?rpm_min=3000&rpm_max=1000');
  assert.equal(refusal.status, 422);
  assert.equal(await page.textContent('#exp-refused'), `Filter refused: ${refusal.body.detail} (${refusal.body.field})`);
  assert.ok(await page.isVisible('#exp-filters input[name=rpm_max]'));
  await axeCheck(page, 'a refused filter');
  // The refusal is the answer asked for (Chromium logs every 4xx as a failed resource).
  assert.deepEqual(page.problems.filter((p) => !/(HTTP 422: GET|status of 422).*rpm_min=3000&rpm_max=1000/.test(p)), []);
  await page.context().close();
});

test('viewer: no write buttons anywhere, the deploy verdict on demand, and forged writes are refused with 403', async () => {
  const page = await openPage();
  await signIn(page, 'viewer');
  const writeText = /import|run|design|analy[sz]e|cancel|rerun|create|revoke|register|nominal|remove|delete|deploy|add/i;
  for (const [name, hash] of views()) {
    await show(page, hash);
    assert.equal(await page.$$eval('[data-write]', (e) => e.length), 0, `${name}: write controls`);
    const buttons = await page.$$eval('main button', (b) => b.map((x) => x.textContent));
    assert.deepEqual(buttons.filter((t) => writeText.test(t)), [], `${name}: buttons ${buttons}`);
  }
  assert.equal(await page.$$eval('nav#nav a', (a) => a.some((x) => x.textContent === 'Tokens')), false);
  // The deploy verdict is a dry run that viewers may ask for: it is the server's.
  await show(page, `#/controllers/${seed.occ}`);
  assert.equal(await page.$$eval('#deploy select', (e) => e.length), 0, 'no bench to deploy to');
  await page.click('#validate');
  await page.waitForSelector('#deploy-result #validation');
  const verdict = await admin.post(`controllers/${seed.occ}/validate`, {});
  assert.equal(await page.textContent('#deploy-result .msg'), verdict.passed ? 'Validation passed on every model of the family.' : `Validation failed: ${verdict.failure}`);
  assert.deepEqual(await page.$$eval('#validation tr[data-model]', (r) => r.map((x) => Number(x.dataset.model))), verdict.models.map((m) => m.id));
  assert.equal(await page.$$eval('[data-write]', (e) => e.length), 0);
  assert.deepEqual(page.problems, []);
  // The same views show write controls to an operator, so the check above can fail.
  const op = await openPage();
  await signIn(op, 'operator');
  await show(op, '#/experiments');
  assert.ok(await op.$$eval('[data-write]', (e) => e.length) > 0);
  await show(op, `#/controllers/${seed.occ}`);
  assert.ok(await op.$$eval('main button', (b) => b.some((x) => /^deploy$/i.test(x.textContent))), 'an operator sees Deploy');
  await op.context().close();
  // Forged writes with the viewer's token from the page's own session storage.
  const statuses = await page.evaluate(async ({ model, controller, experiment, family }) => {
    const t = sessionStorage.getItem('vvt.token');
    const H = { Authorization: `Bearer ${t}`, 'Content-Type': 'application/json' };
    const out = [];
    for (const [method, path, body] of [
      ['POST', '/api/v1/jobs', { kind: 'design', model_id: model, params: { variant: 'pi' } }],
      ['POST', '/api/v1/controllers', { model_id: model, transfer_function: { num: [0.2], den: [1] } }],
      ['PUT', `/api/v1/families/${family}/nominal`, { model_id: model }],
      ['DELETE', `/api/v1/experiments/${experiment}`, undefined],
      ['DELETE', `/api/v1/controllers/${controller}`, undefined],
    ]) out.push((await fetch(path, { method, headers: H, body: body && JSON.stringify(body) })).status);
    return out;
  }, { model: seed.model, controller: seed.pi, experiment: seed.experiment, family: seed.family });
  assert.deepEqual(statuses, [403, 403, 403, 403, 403]);
  assert.equal((await admin.get(`controllers/${seed.pi}`)).id, seed.pi, 'nothing was deleted');
  await page.context().close();
});

test('deploy: the validation verdict (the server dry run) is shown before anything is sent; only a passing one can be sent', async () => {
  // Which seeded controller passes is the server's answer: the test needs one of each.
  const verdicts = {};
  for (const id of [seed.pi, seed.occ]) verdicts[id] = await admin.post(`controllers/${id}/validate`, {});
  const pass = [seed.pi, seed.occ].find((id) => verdicts[id].passed);
  const fail = [seed.pi, seed.occ].find((id) => !verdicts[id].passed);
  assert.ok(pass && fail, `one passing and one failing controller: ${JSON.stringify(verdicts)}`);
  const page = await openPage();
  const deploys = [];
  page.on('request', (r) => { if (r.method() === 'POST' && /\/deploy$/.test(r.url())) deploys.push(r.url()); });
  // The verdict table shown against the REST report, exactly (data-value holds the number).
  const assertVerdict = async (v) => {
    const rows = await page.$$eval('#deploy-result #validation tbody tr[data-model]', (trs) => trs.map((tr) => ({
      id: Number(tr.dataset.model), passed: tr.dataset.passed === 'true',
      ...Object.fromEntries([...tr.querySelectorAll('[data-metric]')].map((td) => [td.dataset.metric, Number(td.querySelector('.num').dataset.value)])),
    })));
    assert.deepEqual(rows, v.models.map((m) => ({ id: m.id, passed: m.passed, spectral_radius: m.spectral_radius, gain_margin_db: m.gain_margin_db, phase_margin_deg: m.phase_margin_deg })));
  };
  await signIn(page, 'operator', `#/controllers/${fail}`);
  await settled(page, new RegExp(`^#/controllers/${fail}$`));
  await page.selectOption('#deploy select[name=bench_id]', String(seed.bench));
  await page.click('#deploy button[data-write=deploy]');
  await page.waitForSelector('#deploy-result #validation');
  assert.equal(await page.textContent('#deploy-result .msg'), `Refused by validation, nothing was sent: ${verdicts[fail].failure}`);
  await assertVerdict(verdicts[fail]);
  assert.equal(await page.$('#deploy-send'), null, 'a failing verdict cannot be sent');
  await show(page, `#/controllers/${pass}`);
  await page.selectOption('#deploy select[name=bench_id]', String(seed.bench));
  await page.click('#deploy button[data-write=deploy]');
  await page.waitForSelector('#deploy-send');
  await assertVerdict(verdicts[pass]);
  assert.equal(await page.evaluate(() => document.activeElement?.id), 'deploy-send', 'the confirmation has the focus');
  assert.deepEqual(deploys, [], 'nothing was sent before the confirmation');
  await axeCheck(page, 'a passing verdict and its confirmation');
  // Sent: this bench has no agent, so the server refuses with 409, and the page says why.
  const forged = await admin.call('POST', `controllers/${pass}/deploy`, { bench_id: seed.bench });
  assert.equal(forged.status, 409);
  await page.click('#deploy-send');
  await page.waitForFunction(() => /Deploy failed/.test(document.querySelector('#deploy-result')?.textContent || ''));
  assert.equal(deploys.length, 1);
  assert.equal(await page.textContent('#deploy-result .msg'), `Deploy failed: ${forged.body.detail}`);
  assert.deepEqual(page.problems.filter((p) => !/409.*\/deploy/.test(p)), []);
  await page.context().close();
});

test('deep links and the back button', async () => {
  const page = await openPage();
  // A deep link before sign-in lands on its view after it.
  await signIn(page, 'viewer', `#/experiments/${seed.experiment}`);
  await page.waitForSelector('.view[data-ready="1"]');
  assert.match(await page.textContent('h1'), new RegExp(`^Experiment ${seed.experiment}:`));
  await page.click('nav#nav a[href="#/families"]');
  await page.waitForSelector('.view[data-view="families"][data-ready="1"]');
  await page.click(`main a[href="#/families/${seed.family}"] >> nth=0`);
  await page.waitForSelector('.view[data-ready="1"] #members');
  assert.match(await page.textContent('h1'), /^Family /);
  await page.goBack();
  await settled(page, /^#\/families$/);
  assert.equal(await page.textContent('h1'), 'Model families');
  await page.goBack();
  await settled(page, new RegExp(`^#/experiments/${seed.experiment}$`));
  assert.match(await page.textContent('h1'), new RegExp(`^Experiment ${seed.experiment}:`));
  await page.goForward();
  await settled(page, /^#\/families$/);
  assert.equal(await page.$eval('nav#nav a[aria-current=page]', (a) => a.textContent), 'Families');
  // A deep link opened directly in a new tab of the same session.
  await page.goto(`${server.url}/#/models/${seed.model}`);
  await page.waitForSelector('.view[data-ready="1"] #model-summary');
  assert.deepEqual(page.problems, []);
  await page.context().close();
});

test('keyboard: skip link first, visible focus, nav links work with Enter', async () => {
  const page = await openPage();
  await signIn(page, 'viewer', '#/benches');
  await page.waitForSelector('.view[data-ready="1"]');
  await page.reload();
  await settled(page, /^#\/benches$/);
  await page.keyboard.press('Tab');
  assert.equal(await page.evaluate(() => document.activeElement?.id), 'skip');
  const focusStyle = async () => page.evaluate(() => {
    const s = getComputedStyle(document.activeElement);
    return { style: s.outlineStyle, width: parseFloat(s.outlineWidth) };
  });
  let f = await focusStyle();
  assert.ok(f.style !== 'none' && f.width >= 2, `skip link focus ${JSON.stringify(f)}`);
  await page.keyboard.press('Tab');  // brand
  await page.keyboard.press('Tab');  // first nav link
  await page.keyboard.press('Tab');  // second: Experiments
  assert.equal(await page.evaluate(() => document.activeElement?.textContent), 'Experiments');
  f = await focusStyle();
  assert.ok(f.style !== 'none' && f.width >= 2, `nav link focus ${JSON.stringify(f)}`);
  await page.keyboard.press('Enter');
  await page.waitForSelector('.view[data-view="experiments"][data-ready="1"]');
  // Focus moved to the main region, so the next Tab goes into the view.
  assert.equal(await page.evaluate(() => document.activeElement?.id), 'main');
  await page.keyboard.press('Tab');
  assert.ok(await page.evaluate(() => document.getElementById('main').contains(document.activeElement)));
  assert.deepEqual(page.problems, []);
  await page.context().close();
});

test('jobs, benches and tokens (admin): cancel and rerun a job, register a bench, create and revoke a token', async () => {
  const page = await openPage();
  await signIn(page, 'admin', '#/jobs');
  await settled(page, /^#\/jobs/);
  // A slow design (the paper's fixed update with a tiny step: ~40,000 LQG solves) to cancel while
  // it runs; the weight iteration asks before every solve, so the cancel acts at once.
  const slow = await admin.post('jobs', { kind: 'design', model_id: seed.model, params: { variant: 'dual_input', domain: 'continuous',
    wp: 1, v: 0.01, r: [1, 20], ybar: 200, update: 'fixed', alpha: 0.0001, max_iterations: 40000 } });
  await show(page, '#/jobs');
  await page.click(`#jobs tr[data-id="${slow.id}"] button[data-write=cancel]`);
  await page.waitForFunction((id) => /cancelled/.test(document.querySelector(`#jobs tr[data-id="${id}"]`)?.textContent || ''), slow.id, { timeout: 30000 });
  assert.equal((await admin.get(`jobs/${slow.id}`)).status, 'cancelled');
  await show(page, '#/jobs?kind=design');
  const before_ = (await admin.get('jobs?limit=1000')).total;
  const designs = (await admin.get('jobs?kind=design&limit=1000')).total;
  assert.equal(await page.$$eval('#jobs tbody tr[data-id]', (r) => r.length), designs, 'the kind filter went to the API');
  const first = (await admin.get('jobs?kind=design&limit=1000')).items.find((j) => j.result?.controller_id === seed.pi).id;
  await page.click(`#jobs tr[data-id="${first}"] button[data-write=rerun]`);
  await page.waitForFunction((n) => document.querySelectorAll('#jobs tbody tr[data-id]').length === n, designs + 1);
  const all = (await admin.get('jobs?limit=1000')).items;
  assert.equal(all.length, before_ + 1);
  assert.equal(all.at(-1).rerun_of, first);
  // A filter changed in the form is a history entry: back restores the previous one.
  await page.selectOption('#jobs-filters select[name=status]', 'cancelled');
  await settled(page, /^#\/jobs\?status=cancelled&kind=design$/);
  const cancelled = (await admin.get('jobs?status=cancelled&kind=design&limit=1000')).items.map((j) => j.id);
  assert.ok(cancelled.includes(slow.id));
  assert.deepEqual((await page.$$eval('#jobs tbody tr[data-id]', (r) => r.map((x) => Number(x.dataset.id)))).sort((a, b) => a - b), cancelled.sort((a, b) => a - b));
  assert.equal(await page.evaluate(() => document.activeElement?.name), 'status', 'the changed filter keeps the focus');
  await page.goBack();
  await settled(page, /^#\/jobs\?kind=design$/);
  assert.equal(await page.inputValue('#jobs-filters select[name=status]'), '');
  assert.equal(await page.$$eval('#jobs tbody tr[data-id]', (r) => r.length), designs + 1);

  // Register a bench: its agent token is shown once and authenticates nothing else.
  await show(page, '#/benches');
  await page.fill('#bench-form input[name=name]', 'registered in the browser');
  await page.fill('#bench-form input[name=rpm]', '1000');
  await page.click('#bench-form button[type=submit]');
  await page.waitForSelector('#bench-form ~ [role=status] .secret');
  const agentToken = (await page.textContent('#bench-form ~ [role=status] .secret')).trim();
  const registered = (await admin.get('benches')).items.find((b) => b.name === 'registered in the browser');
  assert.equal(registered.operating_point.rpm, 1000);
  assert.ok(agentToken.length >= 16 && !('agent_token' in registered), 'the agent token is shown once, never listed');

  await show(page, '#/tokens');
  await page.fill('#token-form input[name=name]', 'made in the browser');
  await page.selectOption('#token-form select[name=role]', 'viewer');
  await page.click('#token-form button[type=submit]');
  const secret = (await page.textContent('#new-secret')).trim();
  assert.equal((await client(server.url, secret).call('GET', 'experiments')).status, 200);
  const listed = (await admin.get('tokens')).items.find((t) => t.name === 'made in the browser');
  assert.equal(listed.role, 'viewer');
  await show(page, '#/tokens');
  page.once('dialog', (d) => d.accept());
  await page.click(`#tokens tr[data-id="${listed.id}"] button[data-write=revoke]`);
  await page.waitForFunction((id) => document.querySelector(`#tokens tr[data-id="${id}"]`)?.textContent.includes('revoked'), listed.id);
  assert.equal((await client(server.url, secret).call('GET', 'experiments')).status, 401);
  assert.deepEqual(page.problems, []);
  await page.context().close();
});

test('live plots: 4 benches fed at display rate redraw at >= 30 fps and their last x advances', async () => {
  // The browser stream (/api/v1/stream) is not served yet: a synthetic feed stands in for it,
  // 200 ticks/s per bench (cam phase every 4th tick) pushed every animation frame into 30 s rings.
  const page = await openPage();
  await signIn(page, 'viewer');
  await settled(page, /^#\/benches$/);
  const r = await page.evaluate(async () => {
    const { LivePlot } = await import('/js/live.js');
    const main = document.querySelector('main');
    const plots = [];
    for (let b = 0; b < 4; b++) {
      const el = document.createElement('div');
      el.className = 'live-test';
      main.append(el);
      plots.push([el, new LivePlot(el, { title: `bench ${b + 1}`, width: 600, height: 200 })]);
    }
    const tick = 0.005;
    let n = 0;
    const batch = (k) => {
      const t = [], r = [], u = [], y = [];
      for (let i = 0; i < k; i++, n++) {
        const s = n * tick;
        t.push(s); r.push(14 + 12 * Math.sign(Math.sin(s * 3))); u.push(2.5 + Math.sin(s * 20));
        y.push(n % 4 === 0 ? 14 + 10 * Math.sin(s * 3) : null);
      }
      return { t, r, u, y };
    };
    const history = batch(6000);
    for (const [, p] of plots) p.push(history);
    await new Promise((res) => setTimeout(res, 300));
    const x0 = plots.map(([el]) => Number(el.dataset.lastX));
    for (const [, p] of plots) p.frames = 0;
    const t0 = performance.now();
    await new Promise((res) => {
      const feed = (now) => {
        const b = batch(Math.max(0, Math.round((now - t0) / 1000 / tick) - (n - 6000)));
        for (const [, p] of plots) p.push(b);
        if (now - t0 < 3000) requestAnimationFrame(feed); else res();
      };
      requestAnimationFrame(feed);
    });
    const seconds = (performance.now() - t0) / 1000;
    await new Promise((res) => requestAnimationFrame(() => requestAnimationFrame(res)));
    const out = { seconds, fps: plots.map(([, p]) => p.frames / seconds), x0, x1: plots.map(([el]) => Number(el.dataset.lastX)), points: plots[0][1].data[0].length };
    for (const [el, p] of plots) { p.destroy(); el.remove(); }
    return out;
  });
  // The 30 fps target holds on a machine that is not overloaded; past 3 runnable tasks per core
  // (other builds on a shared CI machine) the floor is 20 fps. VVT_WEB_MIN_FPS overrides both.
  const load = loadavg()[0] / cpus().length;
  const minFps = Number(process.env.VVT_WEB_MIN_FPS || (load > 3 ? 20 : 30));
  metrics.live_plots = { benches: 4, seconds: r.seconds, fps_per_plot: r.fps, points_per_series: r.points,
    feed: 'synthetic, every animation frame', load_per_core: load, asserted_min_fps: minFps };
  for (let i = 0; i < 4; i++) {
    assert.ok(r.x1[i] > r.x0[i] + 2, `plot ${i + 1}: last x ${r.x0[i]} -> ${r.x1[i]}`);
    assert.ok(r.fps[i] >= minFps, `plot ${i + 1}: ${r.fps[i].toFixed(1)} fps`);
  }
  assert.equal(r.points, 6000, 'the ring keeps 30 s of 5 ms ticks');
  assert.deepEqual(page.problems, []);
  await page.context().close();
});

// A real bench: registered over REST, its vvt-agent (sim driver) connected; ends with the test.
async function startAgent(t, name, speed) {
  const bench = await admin.post('benches', { name, driver: 'sim', operating_point: { rpm: 1500, oil_psi: 60 } });
  const agent = spawn(agentBin, ['--server', server.url.replace('http', 'ws'), '--token', bench.agent_token, '--bench', name,
    '--driver', 'sim', '--accelerated', String(speed)], { stdio: ['ignore', 'ignore', 'pipe'] });
  let stderr = '';
  agent.stderr.on('data', (d) => { stderr = (stderr + d).slice(-2000); });
  t.after(() => agent.kill('SIGTERM'));
  for (let i = 0; i < 100 && !(await admin.get(`benches/${bench.id}`)).live?.connected; i++) {
    assert.equal(agent.exitCode, null, `vvt-agent exited: ${stderr}`);
    await new Promise((r) => setTimeout(r, 100));
  }
  assert.ok((await admin.get(`benches/${bench.id}`)).live?.connected, `bench ${name} did not connect: ${stderr}`);
  return bench.id;
}

// Counts the page's WebSockets: how many were opened, and the most that were open at once.
function watchSockets(page) {
  const w = { opened: 0, open: 0, maxOpen: 0, urls: [] };
  page.on('websocket', (ws) => {
    w.opened++; w.open++; w.maxOpen = Math.max(w.maxOpen, w.open);
    w.urls.push(new URL(ws.url()).pathname);
    ws.on('close', () => { w.open--; });
  });
  return w;
}

const lastX = (page) => page.$eval('#live-plot .plot', (e) => Number(e.dataset.lastX ?? NaN));

test('live bench (a real vvt-agent, sim driver, accelerated 2): the plot follows the stream, PRBS from the form runs to completion, stop, operating point, deploy verdict', async (t) => {
  assert.ok(agentBin, `no vvt-agent binary at ${agentPath} (VVT_AGENT_BIN)`);
  const benchId = await startAgent(t, 'live sim', 2);
  const page = await openPage();
  const sockets = watchSockets(page);
  await signIn(page, 'operator', `#/benches/${benchId}`);
  await settled(page, /^#\/benches\/\d+$/);
  // Status from bench_status, the plot from telemetry: the last x (the bench clock) advances.
  await page.waitForFunction(() => document.querySelector('[data-live=connected]')?.textContent === 'yes');
  await page.waitForFunction(() => document.querySelector('#stream-state')?.dataset.state === 'open');
  await page.waitForFunction(() => Number(document.querySelector('#live-plot .plot')?.dataset.lastX) > 0, null, { timeout: 10000 });
  const x0 = await lastX(page);
  await page.waitForFunction((x) => Number(document.querySelector('#live-plot .plot').dataset.lastX) > x + 1, x0, { timeout: 10000 });
  const plotted = await page.$eval('#live-plot .plot', (e) => Number(e.dataset.points));
  assert.ok(plotted >= 200, `${plotted} ticks plotted (at least the second of bench clock waited for)`);
  assert.equal(sockets.opened, 1, 'one WebSocket');
  assert.deepEqual(sockets.urls, ['/api/v1/stream']);
  await page.screenshot({ path: join(artifacts, 'bench-live.png'), fullPage: true });

  // A dropped connection: a fresh ticket, re-subscribed, never two sockets at once.
  await page.evaluate(async () => { const { stream } = await import('/js/stream.js'); stream.socket.close(4000, 'test'); });
  await page.waitForFunction(() => document.querySelector('#stream-state')?.dataset.state !== 'open');
  await page.waitForFunction(() => document.querySelector('#stream-state')?.dataset.state === 'open', null, { timeout: 10000 });
  const x2 = await lastX(page);
  await page.waitForFunction((x) => Number(document.querySelector('#live-plot .plot').dataset.lastX) > x + 0.5, x2, { timeout: 10000 });
  assert.equal(sockets.opened, 2, 'reconnected once');
  assert.ok(await page.$eval('#live-plot .plot', (e) => Number(e.dataset.gaps)) >= 1, 'the ticks missed while reconnecting break the lines');
  assert.equal(sockets.maxOpen, 1, 'never more than one socket');

  // A PRBS experiment from the form: progress from bench_status, then complete once stored.
  await page.fill('#prbs-form input[name=prbs_order]', '8');
  await page.fill('#prbs-form input[name=settle_s]', '0.5');
  await page.click('#prbs-form button[type=submit]');
  await page.waitForFunction(() => /Experiment \d+ started/.test(document.querySelector('#bench-msg')?.textContent || ''));
  const expId = Number((await page.textContent('#bench-msg')).match(/Experiment (\d+)/)[1]);
  await page.waitForFunction(() => document.querySelector('#bench-experiment')?.dataset.status === 'complete', null, { timeout: 30000 });
  assert.equal(await page.$eval('#bench-progress', (p) => p.value), 1, 'the progress bar reached completion');
  assert.equal(await page.$eval('#bench-experiment', (e) => e.dataset.experiment), String(expId));
  const stored = await admin.get(`experiments/${expId}`);
  assert.equal(stored.status, 'complete');
  assert.equal(await page.textContent('#bench-experiment'), `Experiment ${expId} complete: ${stored.tick_count} ticks.`);
  assert.match(await page.textContent(`#bench-experiments tr[data-id="${expId}"]`), new RegExp(`complete${stored.tick_count}`));
  // The seeded experiment restarted the simulated phaser (its clock from 0): the plot started
  // again from there and goes on.
  assert.ok(await page.$eval('#live-plot .plot', (e) => Number(e.dataset.restarts)) >= 1, 'the plot followed the restart');
  const x3 = await lastX(page);
  await page.waitForFunction((x) => Number(document.querySelector('#live-plot .plot').dataset.lastX) > x + 0.5, x3, { timeout: 10000 });
  await page.screenshot({ path: join(artifacts, 'bench-live-prbs.png'), fullPage: true });

  // A longer experiment, stopped from the UI.
  await page.fill('#prbs-form input[name=prbs_order]', '11');
  await page.click('#prbs-form button[type=submit]');
  await page.waitForFunction((id) => /Experiment \d+ started/.test(document.querySelector('#bench-msg')?.textContent || '') &&
    !document.querySelector('#bench-msg').textContent.includes(`Experiment ${id} `), expId);
  const exp2 = Number((await page.textContent('#bench-msg')).match(/Experiment (\d+)/)[1]);
  await page.waitForFunction((id) => (document.querySelector('[data-live=running]')?.textContent || '').includes(`experiment ${id}`), exp2, { timeout: 15000 });
  await page.waitForFunction(() => { const v = document.querySelector('#bench-progress')?.value; return v > 0.02 && v < 1; }, null, { timeout: 15000 });
  await page.click('#bench-controls button[data-write=stop]');
  await page.waitForFunction(() => /^idle/.test(document.querySelector('[data-live=running]')?.textContent || ''), null, { timeout: 15000 });
  await page.waitForFunction(() => document.querySelector('#bench-experiment')?.dataset.status === 'stopped', null, { timeout: 15000 });
  assert.equal((await admin.get(`experiments/${exp2}`)).status, 'stopped');
  await page.fill('#op-form input[name=rpm]', '2000');
  await page.click('#op-form button[type=submit]');
  await page.waitForFunction(() => /^2000 rpm/.test(document.querySelector('[data-live=operating_point]')?.textContent || ''), null, { timeout: 15000 });
  assert.equal((await admin.get(`benches/${benchId}`)).live.status.operating_point.rpm, 2000);
  // Deploy: the verdict on every family model is shown, and it is the server's.
  await show(page, `#/controllers/${seed.occ}`);
  await page.selectOption('#deploy select[name=bench_id]', String(benchId));
  await page.click('#deploy button[data-write=deploy]');
  await page.waitForFunction(() => !/validating/.test(document.querySelector('#deploy-result')?.textContent || 'validating'), null, { timeout: 15000 });
  // A passing verdict waits for the confirmation before anything is sent.
  if (await page.$('#deploy-send')) {
    await page.click('#deploy-send');
    await page.waitForFunction(() => !/sending/.test(document.querySelector('#deploy-result')?.textContent || 'sending'), null, { timeout: 15000 });
  }
  assert.match(await page.textContent('#deploy-result'), /Validated and sent|Refused by validation/);
  assert.ok(await page.$('#deploy-result table'), 'the validation table is shown');
  page.problems = page.problems.filter((p) => !/422.*\/deploy/.test(p));  // a refusal is an answer
  assert.deepEqual(page.problems, []);
  assert.equal(sockets.maxOpen, 1);
  await page.context().close();
});

test('live plots fed by the real stream: 4 vvt-agents in real time, one socket, every tick arrives', async (t) => {
  assert.ok(agentBin, `no vvt-agent binary at ${agentPath} (VVT_AGENT_BIN)`);
  const ids = await Promise.all([1, 2, 3, 4].map((i) => startAgent(t, `stream ${i}`, 1)));
  const page = await openPage();
  const sockets = watchSockets(page);
  await signIn(page, 'viewer');
  await settled(page, /^#\/benches$/);
  const seconds = 3;
  const r = await page.evaluate(async ({ ids, seconds }) => {
    const { LivePlot } = await import('/js/live.js');
    const { stream } = await import('/js/stream.js');
    const main = document.querySelector('main');
    const plots = ids.map((id) => {
      const el = document.createElement('div');
      main.append(el);
      const p = new LivePlot(el, { title: `bench ${id}`, width: 600, height: 200 });
      const off = stream.subscribe(id, { onTelemetry: (m) => p.pushTelemetry(m) });
      return { el, p, off };
    });
    // Warm-up until every plot has data, then measure.
    while (!plots.every(({ el }) => el.dataset.lastX)) await new Promise((res) => setTimeout(res, 50));
    const before = plots.map(({ p, el }) => ({ frames: p.frames, ticks: p.ticks, drawMs: p.drawMs, x: Number(el.dataset.lastX) }));
    let raf = 0;
    const t0 = performance.now();
    await new Promise((res) => { const f = (now) => { raf++; if (now - t0 < seconds * 1000) requestAnimationFrame(f); else res(); }; requestAnimationFrame(f); });
    const s = (performance.now() - t0) / 1000;
    const out = {
      seconds: s, page_fps: raf / s,
      redraws_per_s: plots.map(({ p }, i) => (p.frames - before[i].frames) / s),
      ticks_per_s: plots.map(({ p }, i) => (p.ticks - before[i].ticks) / s),
      ms_per_redraw: plots.map(({ p }, i) => (p.drawMs - before[i].drawMs) / Math.max(1, p.frames - before[i].frames)),
      bench_s: plots.map(({ el }, i) => Number(el.dataset.lastX) - before[i].x),
      dropped: plots.map(({ p }) => p.dropped || 0),
      gaps: plots.map(({ p }) => p.gaps || 0),  // frames not starting one tick after the last
      sockets: stream.opened,
    };
    for (const { el, p, off } of plots) { off(); p.destroy(); el.remove(); }
    return out;
  }, { ids, seconds });
  const load = loadavg()[0] / cpus().length;
  const minFps = Number(process.env.VVT_WEB_MIN_FPS || (load > 3 ? 20 : 30));
  metrics.live_plots_stream = { benches: 4, agents: 'vvt-agent --driver sim --accelerated 1', ...r, load_1min: loadavg()[0], load_per_core: load, asserted_min_fps: minFps };
  for (let i = 0; i < 4; i++) {
    // 200 ticks/s per bench in real time; every one arrives (the rings would show a gap otherwise).
    assert.ok(r.ticks_per_s[i] > 150 && r.ticks_per_s[i] < 260, `bench ${i + 1}: ${r.ticks_per_s[i].toFixed(0)} ticks/s`);
    assert.equal(r.dropped[i], 0, `bench ${i + 1}: ticks dropped by the server for this page`);
    assert.equal(r.gaps[i], 0, `bench ${i + 1}: frames that do not follow on from the last tick`);
    assert.ok(r.bench_s[i] > seconds * 0.7, `bench ${i + 1}: the plot advanced ${r.bench_s[i]} s in ${r.seconds} s`);
    // A plot redraws when telemetry arrives (~10 frames/s per bench).
    assert.ok(r.redraws_per_s[i] >= 5, `bench ${i + 1}: ${r.redraws_per_s[i].toFixed(1)} redraws/s`);
  }
  assert.ok(r.page_fps >= minFps, `the page ran at ${r.page_fps.toFixed(1)} fps while 4 plots followed the stream`);
  assert.equal(sockets.opened, 1, 'one WebSocket for the 4 benches');
  assert.deepEqual(page.problems, []);
  await page.context().close();
});

// Polls a condition of the test process (frames seen by playwright arrive after the page's events).
async function until(fn, what, ms = 5000) {
  for (const t0 = Date.now(); !fn(); await new Promise((r) => setTimeout(r, 20))) {
    if (Date.now() - t0 > ms) throw new Error(`timed out waiting for ${what}`);
  }
}

test('bench list: live status from one status-only stream subscription (no telemetry frame, no REST polling while it is up), REST only while it is down; a telemetry subscriber of the same page beside it', async (t) => {
  assert.ok(agentBin, `no vvt-agent binary at ${agentPath} (VVT_AGENT_BIN)`);
  const benchId = await startAgent(t, 'list sim', 1);
  const page = await openPage();
  const sockets = watchSockets(page);
  // Every frame of the page's stream socket, by type, and every message the page sent on it.
  const frames = { received: {}, telemetryBenches: new Set(), sent: [] };
  page.on('websocket', (ws) => {
    ws.on('framereceived', (f) => {
      let m;
      try { m = JSON.parse(f.payload); } catch { return; }
      frames.received[m.type] = (frames.received[m.type] || 0) + 1;
      if (m.type === 'telemetry') frames.telemetryBenches.add(m.bench_id);
    });
    ws.on('framesent', (f) => { try { frames.sent.push(JSON.parse(f.payload)); } catch { /* not JSON */ } });
  });
  const rest = [];  // the page's GET /benches and /benches/{id}
  page.on('request', (r) => { if (r.method() === 'GET' && /^\/api\/v1\/benches(\/\d+)?$/.test(new URL(r.url()).pathname)) rest.push(r.url()); });
  const opShown = (rpm) => page.waitForFunction(([id, x]) => new RegExp(`^${x} rpm`).test(document.querySelector(`#benches tr[data-id="${id}"] [data-live=operating_point]`)?.textContent || ''),
    [benchId, rpm], { timeout: 10000 });
  const setOp = (rpm) => admin.post(`benches/${benchId}/operating-point`, { rpm, oil_psi: 60, oil_temp_c: 90 });
  const telemetry = () => frames.received.telemetry || 0;

  await signIn(page, 'viewer', '#/benches');
  await settled(page, /^#\/benches$/);
  await page.waitForSelector('#benches-stream[data-state=open]', { timeout: 10000 });
  const listed = await page.$$eval('#benches tbody tr[data-id]', (r) => r.map((x) => Number(x.dataset.id)));
  assert.ok(listed.includes(benchId));
  const restOpen = rest.length;
  // One subscription, for every listed bench, without telemetry.
  await until(() => frames.sent.length >= 1, 'the subscription');
  assert.deepEqual(frames.sent, [{ type: 'subscribe', benches: listed, telemetry: false }]);
  // Another client changes the bench's operating point: the row shows it, from bench_status.
  await setOp(2000);
  await opShown(2000);
  await new Promise((r) => setTimeout(r, 2500));  // more than a polling period
  assert.deepEqual(rest.slice(restOpen), [], 'no REST polling while the stream is up');
  assert.equal(telemetry(), 0, 'no telemetry frame for a status-only subscription');
  assert.ok(frames.received.bench_status >= 2 * listed.length, `${frames.received.bench_status} bench_status frames`);
  await page.screenshot({ path: join(artifacts, 'benches-live.png'), fullPage: true });

  // A subscriber that wants the bench's telemetry (as the bench view) on the same page: the bench
  // is subscribed with telemetry on the same socket, the list goes on; once it stops, telemetry stops.
  await page.evaluate(async (id) => {
    const { stream } = await import('/js/stream.js');
    window.ticks = 0;
    window.offTelemetry = stream.subscribe(id, { onTelemetry: (m) => { window.ticks += m.r.length; } });
  }, benchId);
  await page.waitForFunction(() => window.ticks > 100, null, { timeout: 10000 });
  await until(() => frames.sent.length >= 2, 'the telemetry subscription');
  assert.deepEqual(frames.sent.at(-1), { type: 'subscribe', benches: [benchId], telemetry: true });
  assert.deepEqual([...frames.telemetryBenches], [benchId], 'telemetry of that bench only');
  await setOp(2500);
  await opShown(2500);
  await page.evaluate(() => window.offTelemetry());
  await until(() => frames.sent.length >= 3, 'back to status only');
  assert.deepEqual(frames.sent.at(-1), { type: 'subscribe', benches: [benchId], telemetry: false }, 'back to status only');
  await new Promise((r) => setTimeout(r, 500));  // frames already on their way
  const after = telemetry();
  assert.ok(after > 0);
  await new Promise((r) => setTimeout(r, 1500));
  assert.equal(telemetry(), after, 'no telemetry once no subscriber wants it');
  assert.deepEqual(rest.slice(restOpen), [], 'still no REST polling');

  // The stream down (tickets refused, the socket closed): the list is read every 2 s over REST
  // and shows the change; once the stream is back, the polling stops and the subscription is again
  // status-only.
  await page.route('**/api/v1/stream/tickets', (route) => route.fulfill({ status: 503, contentType: 'application/problem+json',
    body: JSON.stringify({ title: 'Service Unavailable', status: 503, detail: 'test: stream down' }) }));
  const restDown = rest.length;
  await page.evaluate(async () => { const { stream } = await import('/js/stream.js'); stream.socket.close(4000, 'test'); });
  await page.waitForSelector('#benches-stream[data-state=waiting]');
  await setOp(1000);
  await opShown(1000);
  assert.ok(rest.length > restDown, 'the list was read over REST while the stream was down');
  await page.unroute('**/api/v1/stream/tickets');
  await page.waitForSelector('#benches-stream[data-state=open]', { timeout: 20000 });
  await until(() => frames.sent.length >= 4, 'the subscription after the reconnect');
  const restUp = rest.length;
  assert.deepEqual(frames.sent.at(-1), { type: 'subscribe', benches: listed, telemetry: false }, 're-subscribed, status only');
  await setOp(1800);
  await opShown(1800);
  await new Promise((r) => setTimeout(r, 2500));
  assert.deepEqual(rest.slice(restUp), [], 'no polling once the stream is back');
  assert.equal(telemetry(), after, 'no telemetry after the reconnect either');
  assert.equal(sockets.opened, 2, 'one socket, reconnected once');
  assert.equal(sockets.maxOpen, 1);
  metrics.bench_list_stream = { benches: listed.length, frames_received: frames.received, sent: frames.sent.map((m) => `${m.type} ${m.benches.length}${'telemetry' in m ? ` telemetry:${m.telemetry}` : ''}`),
    rest_reads_while_up: 0, rest_reads_while_down: restUp - restDown, load_1min: loadavg()[0] };
  assert.deepEqual(page.problems.filter((p) => !/503.*stream\/tickets|stream\/tickets.*503/.test(p)), []);
  await page.context().close();
});

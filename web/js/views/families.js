// Families: list, members with operating points, the nominal choice, the family's Bode (Fig. 13)
// with the engine-cycle frequency (rpm/120) of each member marked.
import { h, fmt, opPoint, table, field, select, date } from '../dom.js';
import { get, all, post, put, del, auth } from '../api.js';
import { chart } from '../plot.js';

export async function list(view, ctx) {
  const families = await all('families');
  if (!ctx.alive()) return;
  view.append(h('h1', {}, 'Model families'));
  if (auth.can('operator')) {
    const name = h('input', { name: 'name', required: true, size: 24 });
    const desc = h('input', { name: 'description', size: 30 });
    const msg = h('div', { role: 'status' });
    view.append(h('section', { class: 'card' }, h('h2', {}, 'New family'),
      h('form', { class: 'form', id: 'family-form', onsubmit: async (e) => {
        e.preventDefault();
        try {
          const f = await post('families', { name: name.value, description: desc.value });
          location.hash = `#/families/${f.id}`;
        } catch (err) { msg.replaceChildren(h('p', { class: 'msg error', role: 'alert' }, err.message)); }
      } }, field('Name', name), field('Description', desc), h('button', { type: 'submit', 'data-write': 'family' }, 'Create family')), msg));
  }
  view.append(table(['id', 'name', 'description', 'models', 'nominal model', 'created'],
    families.map((f) => h('tr', { 'data-id': f.id }, h('td', {}, h('a', { href: `#/families/${f.id}` }, String(f.id))),
      h('td', {}, h('a', { href: `#/families/${f.id}` }, f.name)), h('td', {}, f.description || ''),
      h('td', {}, String(f.models?.length ?? 0)),
      h('td', {}, f.nominal_model_id ? h('a', { href: `#/models/${f.nominal_model_id}` }, String(f.nominal_model_id)) : '—'),
      h('td', {}, date(f.created_at))))));
}

export async function one(view, ctx) {
  const id = ctx.params[0];
  const [fam, bode, models] = await Promise.all([
    get(`families/${id}`), get(`families/${id}/bode?f_lo_hz=0.1&f_hi_hz=50&points=200`), all('models')]);
  if (!ctx.alive()) return;
  const byId = Object.fromEntries(models.map((m) => [m.id, m]));
  const writer = auth.can('operator');
  const msg = h('div', { role: 'status' });
  const act = (fn) => async () => {
    try { await fn(); window.dispatchEvent(new HashChangeEvent('hashchange')); } catch (err) { msg.replaceChildren(h('p', { class: 'msg error', role: 'alert' }, err.message)); }
  };
  view.append(h('h1', {}, `Family ${fam.id}: ${fam.name}`), fam.description ? h('p', {}, fam.description) : '', msg,
    h('h2', {}, 'Members'),
    table(['model', 'operating point', 'states', 'engine-cycle mode', 'nominal', ...(writer ? ['actions'] : [])], fam.models.map((m) => {
      const nominal = m.id === fam.nominal_model_id;
      const full = byId[m.id] || {};
      const mode = full.removed_mode_hz ? `removed (${fmt(full.removed_mode_hz)} Hz)` :
        full.residual_resonance ? h('a', { href: `#/models/${m.id}` }, `${fmt(full.residual_resonance.frequency_hz)} Hz: remove…`) : '—';
      return h('tr', { 'data-id': m.id },
        h('td', {}, h('a', { href: `#/models/${m.id}` }, `${m.id}: ${m.name || ''}`)), h('td', {}, opPoint(m.operating_point)),
        h('td', {}, fmt(full.a?.length)), h('td', {}, mode),
        h('td', {}, nominal ? h('strong', { class: 'nominal' }, 'nominal') : ''),
        writer ? h('td', { class: 'actions' },
          nominal ? null : h('button', { type: 'button', class: 'small', 'data-write': 'nominal', onclick: act(() => put(`families/${id}/nominal`, { model_id: m.id })) }, 'Make nominal'),
          nominal ? null : h('button', { type: 'button', class: 'small secondary', 'data-write': 'remove-member', onclick: act(() => del(`families/${id}/models/${m.id}`)) }, 'Remove')) : null);
    }), { id: 'members' }));
  if (writer) {
    const inFam = new Set(fam.models.map((m) => m.id));
    const others = models.filter((m) => !inFam.has(m.id) && !m.family_id);
    if (others.length) {
      const sel = select('model_id', others.map((m) => [m.id, `${m.id}: ${m.name || ''} (${opPoint(m.operating_point)})`]), '');
      view.append(h('form', { class: 'form', onsubmit: (e) => { e.preventDefault(); act(() => post(`families/${id}/models`, { model_id: Number(sel.value) }))(); } },
        field('Add a model', sel), h('button', { type: 'submit', 'data-write': 'add-member' }, 'Add')));
    }
  }
  if (bode.models?.length) {
    view.append(h('h2', {}, 'Bode of every member (Fig. 13)'), h('div', { class: 'grid2' }, bodeCharts(ctx, bode, fam)));
  }
}

// The engine-cycle frequency (rpm/120) of each operating point, as chart markers.
export function engineCycleMarkers(operatingPoints) {
  const rpms = [...new Set(operatingPoints.map((op) => op?.rpm).filter(Boolean))];
  return rpms.map((r) => ({ x: r / 120, label: `${fmt(r / 120)} Hz (engine cycle, ${fmt(r)} rpm)` }));
}

// A magnitude and a phase chart on a log frequency axis: curves [{label, width, magnitude_db,
// phase_deg}] over frequencies_hz, the markers on both.
export function bodePair(ctx, { id, title = '', frequencies_hz, curves, markers }) {
  const series = curves.map((c) => ({ label: c.label, width: c.width }));
  const axis = (y) => ({ x: { label: 'f (Hz)', log: true }, y: { label: y }, series, markers });
  return [
    chart(ctx, { id: `${id}-mag`, title: `Magnitude${title}`, ...axis('dB'), data: [frequencies_hz, ...curves.map((c) => c.magnitude_db)] }),
    chart(ctx, { id: `${id}-phase`, title: `Phase${title}`, ...axis('deg'), data: [frequencies_hz, ...curves.map((c) => c.phase_deg)] }),
  ];
}

// Magnitude and phase charts of a family's Bode data; highlight one model id if given.
export function bodeCharts(ctx, bode, fam, highlight) {
  const byId = Object.fromEntries((fam.models || []).map((m) => [m.id, m]));
  const label = (mid) => {
    const m = byId[mid];
    const op = m?.operating_point?.rpm ? ` ${fmt(m.operating_point.rpm)} rpm` : '';
    return `model ${mid}${op}${mid === bode.nominal_model_id ? ' (nominal)' : ''}`;
  };
  const curves = bode.models.map((m) => ({ ...m, label: label(m.model_id),
    width: highlight === m.model_id || (!highlight && m.model_id === bode.nominal_model_id) ? 3 : 1.5 }));
  return bodePair(ctx, { id: 'plot-bode', frequencies_hz: bode.frequencies_hz, curves,
    markers: engineCycleMarkers((fam.models || []).map((m) => m.operating_point)) });
}

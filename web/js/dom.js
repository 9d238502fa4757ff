// DOM helpers: h() builds elements, fmt() formats numbers the same way everywhere.

export function h(tag, attrs, ...children) {
  const el = document.createElement(tag);
  for (const [k, v] of Object.entries(attrs || {})) {
    if (v === undefined || v === null || v === false) continue;
    if (k.startsWith('on') && typeof v === 'function') el.addEventListener(k.slice(2), v);
    else if (k === 'class') el.className = v;
    else if (k === 'dataset') Object.assign(el.dataset, v);
    else if (k === 'value' && 'value' in el) el.value = v;
    else if (v === true) el.setAttribute(k, '');
    else el.setAttribute(k, String(v));
  }
  append(el, children);
  return el;
}

export function append(el, children) {
  for (const c of children.flat(Infinity)) {
    if (c === null || c === undefined || c === false) continue;
    el.append(c instanceof Node ? c : document.createTextNode(String(c)));
  }
  return el;
}

// Four significant digits, no exponent for ordinary magnitudes; "—" for missing values.
export function fmt(x, digits = 4) {
  if (x === null || x === undefined || x === '') return '—';
  if (typeof x === 'boolean') return x ? 'yes' : 'no';
  if (typeof x !== 'number') return String(x);
  if (!Number.isFinite(x)) return String(x);
  if (x === 0) return '0';
  const a = Math.abs(x);
  if (a >= 1e6 || a < 1e-4) return x.toExponential(digits - 1);
  return String(Number(x.toPrecision(digits)));
}

// A number cell: the text is formatted, data-value keeps the exact value the API returned.
export function num(x, digits = 4) {
  return h('span', { class: 'num', 'data-value': x === null || x === undefined ? '' : String(x) }, fmt(x, digits));
}

export function date(s) {
  if (!s) return '—';
  return s.replace('T', ' ').replace(/\.\d+Z$/, 'Z');
}

export function opPoint(op) {
  if (!op) return '—';
  const parts = [];
  if (op.rpm != null) parts.push(`${fmt(op.rpm)} rpm`);
  if (op.oil_psi != null) parts.push(`${fmt(op.oil_psi)} psi`);
  if (op.oil_temp_c != null) parts.push(`${fmt(op.oil_temp_c)} °C`);
  return parts.length ? parts.join(', ') : '—';
}

// A polynomial in s or z from descending coefficients, for display.
export function poly(coeffs, v) {
  if (!coeffs || !coeffs.length) return '—';
  const n = coeffs.length - 1;
  const terms = [];
  coeffs.forEach((c, i) => {
    if (c === 0) return;
    const p = n - i;
    const mag = fmt(Math.abs(c));
    const pw = p === 0 ? '' : p === 1 ? v : `${v}^${p}`;
    const body = pw && mag === '1' ? pw : pw ? `${mag} ${pw}` : mag;
    terms.push((c < 0 ? '− ' : terms.length ? '+ ' : '') + body);
  });
  return terms.length ? terms.join(' ') : '0';
}

export function complex(p) {
  if (!Array.isArray(p)) return fmt(p);
  const [re, im] = p;
  if (!im) return fmt(re);
  return `${fmt(re)} ${im < 0 ? '−' : '+'} ${fmt(Math.abs(im))}j`;
}

export function dl(pairs) {
  return h('dl', { class: 'meta' }, pairs.filter(Boolean).map(([k, v]) => [h('dt', {}, k), h('dd', {}, v)]));
}

export function table(headers, rows, attrs = {}) {
  return h('div', { class: 'table-wrap' },
    h('table', attrs,
      h('thead', {}, h('tr', {}, headers.map((x) => h('th', { scope: 'col' }, x)))),
      h('tbody', {}, rows.length ? rows : h('tr', {}, h('td', { colspan: headers.length, class: 'empty' }, 'nothing yet')))));
}

export function field(label, input, hint) {
  const id = input.id || (input.id = 'f-' + Math.random().toString(36).slice(2, 9));
  return h('div', { class: 'field' }, h('label', { for: id }, label), input, hint ? h('small', {}, hint) : null);
}

export function select(name, options, value) {
  return h('select', { name }, options.map(([v, label]) =>
    h('option', { value: v, selected: String(v) === String(value ?? '') }, label)));
}

export function input(name, attrs = {}) {
  return h('input', { name, ...attrs });
}

export function status(s) {
  return h('span', { class: `status status-${s}` }, s);
}

export function download(name, blob) {
  // The anchor lives only for its click: left in the page it is an empty link (axe link-name)
  // until it is removed. The object URL is revoked later, once the download has started.
  const a = h('a', { href: URL.createObjectURL(blob), download: name, hidden: true }, name);
  document.body.append(a);
  a.click();
  a.remove();
  setTimeout(() => URL.revokeObjectURL(a.href), 1000);
}

export function csvCell(v) {
  const s = v === null || v === undefined ? '' : String(v);
  return /[",\n]/.test(s) ? `"${s.replaceAll('"', '""')}"` : s;
}

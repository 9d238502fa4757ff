// Tokens (admin): list, create (the secret is shown once), revoke.
import { h, date, table, field, select, status } from '../dom.js';
import { all, post, del, auth } from '../api.js';

export async function list(view, ctx) {
  view.append(h('h1', {}, 'API tokens'));
  if (!auth.can('admin')) { view.append(h('p', {}, 'Tokens are for admins.')); return; }
  const tokens = await all('tokens');
  if (!ctx.alive()) return;
  const name = h('input', { name: 'name', required: true, size: 20, maxlength: 100 });
  const role = select('role', [['viewer', 'viewer (read)'], ['operator', 'operator (write)'], ['admin', 'admin']], 'viewer');
  const msg = h('div', { role: 'status', id: 'token-msg' });
  const reload = () => window.dispatchEvent(new HashChangeEvent('hashchange'));
  view.append(h('section', { class: 'card' }, h('h2', {}, 'New token'),
    h('form', { class: 'form', id: 'token-form', onsubmit: async (e) => {
      e.preventDefault();
      try {
        const t = await post('tokens', { name: name.value, role: role.value });
        msg.replaceChildren(h('p', { class: 'msg ok' }, `Token ${t.id} (${t.role}) created. Copy the secret now, it is not shown again: `,
          h('span', { class: 'secret', id: 'new-secret' }, t.token)));
      } catch (err) { msg.replaceChildren(h('p', { class: 'msg error', role: 'alert' }, err.message)); }
    } }, field('Name', name), field('Role', role), h('button', { type: 'submit', 'data-write': 'token' }, 'Create token')), msg),
  table(['id', 'name', 'role', 'created', 'revoked', 'actions'], tokens.map((t) => h('tr', { 'data-id': t.id },
    h('td', {}, String(t.id)), h('td', {}, t.name), h('td', {}, t.role), h('td', {}, date(t.created_at)),
    h('td', {}, t.revoked_at ? status('revoked') : '—'),
    h('td', {}, t.revoked_at ? '' : h('button', { type: 'button', class: 'small danger', 'data-write': 'revoke', onclick: async () => {
      if (!confirm(`Revoke token ${t.id} (${t.name})?`)) return;
      try { await del(`tokens/${t.id}`); reload(); } catch (err) { msg.replaceChildren(h('p', { class: 'msg error', role: 'alert' }, err.message)); }
    } }, 'Revoke')))), { id: 'tokens' }));
}

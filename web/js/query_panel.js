// A result panel that asks the server again whenever its form is applied: the newest request wins
// over older ones still on their way, and a refusal (4xx) is the server's reason beside the form,
// which stays so that it can be fixed. `result` carries data-state (loading | refused | shown) and
// data-query for the tests.
import { h } from './dom.js';
import { get, ApiError, problemText } from './api.js';

export function latestRequest(ctx, { path, result, msg, what, alertId, clear, show }) {
  let asked = 0;
  return async function load(params) {
    const qs = params.toString();
    const mine = ++asked;
    result.dataset.state = 'loading';
    result.setAttribute('aria-busy', 'true');
    let answer = null, err = null;
    try { answer = await get(`${path}${qs ? '?' + qs : ''}`); } catch (e) { err = e; }
    if (!ctx.alive() || mine !== asked) return;
    result.removeAttribute('aria-busy');
    result.dataset.query = qs;
    clear();
    if (err) {
      result.replaceChildren();
      result.dataset.state = 'refused';
      const refused = err instanceof ApiError && err.status >= 400 && err.status < 500;
      msg.replaceChildren(h('p', { class: 'msg error', role: 'alert', id: alertId }, `${what} ${refused ? 'refused' : 'failed'}: ${problemText(err)}`));
      return;
    }
    msg.replaceChildren();
    show(answer);
    result.dataset.state = 'shown';
  };
}

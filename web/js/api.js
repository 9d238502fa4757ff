// REST client: the bearer token lives in sessionStorage; the role comes from GET /whoami, or, from a
// server without it, by probing: GET /tokens answers only admins, a malformed POST /families is
// refused with 403 for viewers before the body is read and with 400 for operators.

const KEY = 'vvt.token';
const ROLE = 'vvt.role';
export const BASE = '/api/v1';

export class ApiError extends Error {
  constructor(status, problem) {
    super(problem?.detail || problem?.title || `HTTP ${status}`);
    this.status = status;
    this.problem = problem;
  }
}

// An error as the user reads it: the server's reason and, for a problem, the field it names.
export function problemText(err) {
  return `${err.message}${err.problem?.field ? ` (${err.problem.field})` : ''}`;
}

export const auth = {
  get token() { return sessionStorage.getItem(KEY); },
  get role() { return sessionStorage.getItem(ROLE); },
  set(token, role) { sessionStorage.setItem(KEY, token); sessionStorage.setItem(ROLE, role); },
  clear() { sessionStorage.removeItem(KEY); sessionStorage.removeItem(ROLE); },
  can(need) {
    const rank = { viewer: 0, operator: 1, admin: 2 };
    return (rank[this.role] ?? -1) >= rank[need];
  },
};

export async function request(method, path, { body, type, token = auth.token, raw = false } = {}) {
  const headers = { Authorization: `Bearer ${token}` };
  let payload = body;
  if (body !== undefined && type === undefined) {
    headers['Content-Type'] = 'application/json';
    payload = JSON.stringify(body);
  } else if (type) headers['Content-Type'] = type;
  const res = await fetch(path.startsWith('/') ? path : `${BASE}/${path}`, { method, headers, body: payload });
  if (res.status === 401 && token === auth.token) {
    auth.clear();
    window.dispatchEvent(new Event('vvt-logout'));
  }
  if (!res.ok) {
    let problem = null;
    try { problem = await res.json(); } catch { /* not JSON */ }
    throw new ApiError(res.status, problem);
  }
  if (raw) return res;
  if (res.status === 204) return null;
  return res.json();
}

export const get = (p) => request('GET', p);
export const post = (p, body, opts = {}) => request('POST', p, { body, ...opts });
export const put = (p, body) => request('PUT', p, { body });
export const del = (p) => request('DELETE', p);

// Every item of a list, following "next" (bounded: 20 pages of 1000).
export async function all(path) {
  const sep = path.includes('?') ? '&' : '?';
  let page = await get(`${path}${sep}limit=1000`);
  const items = [...page.items];
  for (let i = 0; page.next && i < 20; i++) {
    page = await get(page.next);
    items.push(...page.items);
  }
  return items;
}

export async function probeRole(token) {
  try {
    const me = await request('GET', 'whoami', { token });
    if (['viewer', 'operator', 'admin'].includes(me?.role)) return me.role;
  } catch (e) {
    if (e.status !== 404) throw e;  // a server without GET /whoami: probe
  }
  try {
    await request('GET', 'tokens?limit=1', { token });
    return 'admin';
  } catch (e) {
    if (e.status === 401) throw e;
    if (e.status !== 403) throw e;
  }
  try {
    await request('POST', 'families', { token, body: {} });
  } catch (e) {
    if (e.status === 403) return 'viewer';
    if (e.status === 400 || e.status === 422) return 'operator';
    throw e;
  }
  return 'operator';
}

// Polls a job until it finishes; onProgress(job) after every poll. Resolves with the final job.
export async function waitJob(id, onProgress, alive = () => true) {
  for (;;) {
    const job = await get(`jobs/${id}`);
    if (onProgress) onProgress(job);
    if (['succeeded', 'failed', 'cancelled'].includes(job.status)) return job;
    if (!alive()) return job;
    await new Promise((r) => setTimeout(r, 250));
  }
}

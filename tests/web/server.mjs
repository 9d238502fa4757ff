// Starts a real vvt-server on a free loopback port (--port 0; the first stdout line names it)
// with a temporary SQLite file and an admin token, and a tiny REST client for seeding.
import { spawn } from 'node:child_process';
import { mkdtempSync, rmSync } from 'node:fs';
import { tmpdir } from 'node:os';
import { join } from 'node:path';
import { randomBytes } from 'node:crypto';
import { createInterface } from 'node:readline';

export async function startServer({ bin, webRoot }) {
  const dir = mkdtempSync(join(tmpdir(), 'vvt-web-'));
  const adminToken = 'web-admin-' + randomBytes(16).toString('hex');
  const child = spawn(bin, ['--bind', '127.0.0.1', '--port', '0', '--db', join(dir, 'web.db'), '--web-root', webRoot,
    '--workers', '2', '--io-threads', '1', '--admin-token', adminToken], { stdio: ['ignore', 'pipe', 'pipe'] });
  let stderr = '';
  child.stderr.on('data', (d) => { stderr += d; });
  const lines = createInterface({ input: child.stdout });
  const port = await new Promise((resolve, reject) => {
    const timer = setTimeout(() => reject(new Error(`vvt-server did not start in 30 s: ${stderr}`)), 30000);
    child.on('exit', (code) => reject(new Error(`vvt-server exited (${code}): ${stderr}`)));
    lines.once('line', (line) => {
      clearTimeout(timer);
      const m = line.match(/listening on 127\.0\.0\.1:(\d+)/);
      if (m) resolve(Number(m[1])); else reject(new Error(`unexpected first line: ${line}`));
    });
  });
  lines.on('line', () => {});  // keep draining stdout
  const url = `http://127.0.0.1:${port}`;
  return {
    url, adminToken, dir,
    stop: async () => {
      if (child.exitCode === null) {
        child.kill('SIGTERM');
        await new Promise((r) => { const t = setTimeout(() => { child.kill('SIGKILL'); r(); }, 5000); child.on('exit', () => { clearTimeout(t); r(); }); });
      }
      rmSync(dir, { recursive: true, force: true });
    },
  };
}

export function client(url, token) {
  async function call(method, path, body, type) {
    const headers = { Authorization: `Bearer ${token}` };
    let payload;
    if (body !== undefined) {
      headers['Content-Type'] = type || 'application/json';
      payload = type ? body : JSON.stringify(body);
    }
    const res = await fetch(`${url}/api/v1/${path}`, { method, headers, body: payload });
    const text = await res.text();
    let json = null;
    try { json = text ? JSON.parse(text) : null; } catch { json = text; }
    return { status: res.status, body: json, text };
  }
  const ok = async (method, path, body, type) => {
    const r = await call(method, path, body, type);
    if (r.status >= 300) throw new Error(`${method} ${path}: ${r.status} ${r.text}`);
    return r.body;
  };
  return {
    call, get: (p) => ok('GET', p), post: (p, b, t) => ok('POST', p, b, t), put: (p, b) => ok('PUT', p, b),
    async job(request) {
      const j = await ok('POST', 'jobs', request);
      for (let i = 0; i < 600; i++) {
        const s = await ok('GET', `jobs/${j.id}`);
        if (['succeeded', 'failed', 'cancelled'].includes(s.status)) {
          if (s.status !== 'succeeded') throw new Error(`job ${j.id} ${s.status}: ${s.error}`);
          return s;
        }
        await new Promise((r) => setTimeout(r, 50));
      }
      throw new Error(`job ${j.id} did not finish`);
    },
  };
}

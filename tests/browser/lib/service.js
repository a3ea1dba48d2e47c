// Real shearjam processes for the browser tests: a shearjam-server on a free loopback port with a
// temporary data dir, shearjam-worker processes polling it, and small JSON helpers for its API.
import { spawn } from 'node:child_process';
import fs from 'node:fs';
import os from 'node:os';
import path from 'node:path';

export const sourceDir = path.resolve(path.dirname(new URL(import.meta.url).pathname), '..', '..', '..');
export const binaryDir = process.env.SJ_BINARY_DIR || path.join(sourceDir, 'build');

export const sleep = (ms) => new Promise((r) => setTimeout(r, ms));

// Polls `probe` until it returns a truthy value; fails naming `what` after `timeoutMs`.
export async function waitFor(what, probe, timeoutMs, intervalMs = 250) {
  const deadline = Date.now() + timeoutMs;
  let last;
  while (Date.now() < deadline) {
    try {
      last = await probe();
      if (last) return last;
    } catch (e) {
      last = e;
    }
    await sleep(intervalMs);
  }
  throw new Error(`timed out after ${timeoutMs} ms waiting for ${what}; last: ${last instanceof Error ? last.message : JSON.stringify(last)}`);
}

function exe(name) {
  const p = path.join(binaryDir, name);
  if (!fs.existsSync(p)) throw new Error(`${p} not found: build it first (SJ_BINARY_DIR=${binaryDir})`);
  return p;
}

// Child processes log into the artifact dir so a failing run can be read afterwards.
function launch(cmd, args, logFile) {
  const out = fs.openSync(logFile, 'a');
  const child = spawn(cmd, args, { stdio: ['ignore', out, out] });
  fs.closeSync(out);
  child.exitInfo = new Promise((resolve) => child.on('exit', (code, signal) => resolve({ code, signal })));
  return child;
}

async function stopChild(child) {
  if (child.exitCode !== null || child.signalCode !== null) return;
  child.kill('SIGTERM');
  const done = await Promise.race([child.exitInfo, sleep(5000).then(() => null)]);
  if (!done) {
    child.kill('SIGKILL');
    await child.exitInfo;
  }
}

export class Service {
  constructor(artifactDir, name) {
    this.artifactDir = artifactDir;
    this.name = name;
    this.workers = [];
  }

  // extraArgs: more server flags (e.g. --token-file F).
  async start(extraArgs = []) {
    this.dataDir = fs.mkdtempSync(path.join(os.tmpdir(), `sj-browser-${this.name}-`));
    const portFile = path.join(this.dataDir, 'port');
    // Port 0 + --port-file: the server picks a free port itself, so no race with other tests.
    // A short lease makes workers heartbeat (and so report progress) about every second.
    this.server = launch(exe('server/shearjam-server'), ['--host', '127.0.0.1', '--port', '0',
      '--port-file', portFile, '--data', path.join(this.dataDir, 'data'), '--web-root', path.join(sourceDir, 'web-ui'),
      '--lease-seconds', '4', '--fit-debounce', '0.2', ...extraArgs],
    path.join(this.artifactDir, `${this.name}-server.log`));
    let exited = null;
    this.server.exitInfo.then((x) => { exited = x; });
    await waitFor('the server to write its port file', () => {
      if (exited) throw new Error(`shearjam-server exited early (${JSON.stringify(exited)}); see ${this.name}-server.log`);
      const t = fs.existsSync(portFile) ? fs.readFileSync(portFile, 'utf8').trim() : '';
      return /^\d+$/.test(t) ? t : null;
    }, 20000);
    this.port = Number(fs.readFileSync(portFile, 'utf8').trim());
    this.url = `http://127.0.0.1:${this.port}`;
    await waitFor('the server health check', async () => (await this.get('/api/health')).ok, 20000);
  }

  startWorkers(n) {
    for (let i = 0; i < n; i++) {
      this.workers.push(launch(exe('worker/shearjam-worker'), ['--server', this.url, '--threads', '1',
        '--name', `${this.name}-w${i}`, '--heartbeat', '1', '--idle-poll', '0.5'],
        path.join(this.artifactDir, `${this.name}-worker-${i}.log`)));
    }
  }

  async stop() {
    await Promise.all(this.workers.map(stopChild));
    if (this.server) await stopChild(this.server);
    if (this.dataDir) fs.rmSync(this.dataDir, { recursive: true, force: true });
  }

  async request(method, p, body, headers = {}) {
    const res = await fetch(this.url + p, {
      method, headers: body !== undefined ? { 'Content-Type': 'application/json', ...headers } : headers,
      body: body !== undefined ? JSON.stringify(body) : undefined,
    });
    const text = await res.text();
    let data;
    try { data = text ? JSON.parse(text) : null; } catch { data = text; }
    if (!res.ok) {
      const err = new Error(`${method} ${p} -> HTTP ${res.status}: ${text.slice(0, 300)}`);
      err.status = res.status;
      err.data = data;
      throw err;
    }
    return data;
  }

  get(p) { return this.request('GET', p); }
  post(p, body, headers) { return this.request('POST', p, body, headers); }

  async submit(specs) {
    const r = await this.post('/api/jobs', { jobs: specs });
    return r.jobs.map((j) => j.id);
  }

  async jobs(query = '') {
    return (await this.get(`/api/jobs?limit=1000${query}`)).jobs;
  }

  // Waits until every listed job is final; returns them. Throws naming the stragglers.
  async waitFinal(ids, timeoutMs) {
    const want = new Set(ids);
    return waitFor(`jobs ${ids.join(',')} to finish`, async () => {
      const all = await this.jobs();
      const mine = all.filter((j) => want.has(j.id));
      const open = mine.filter((j) => !['done', 'failed', 'cancelled'].includes(j.status));
      return open.length === 0 && mine.length === want.size ? mine : null;
    }, timeoutMs, 500);
  }
}

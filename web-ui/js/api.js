// Fetch wrappers for the REST API of spec/interfaces.md, one function per endpoint, and the
// normalisers that give the views one shape whatever optional fields the server adds.
import { authHeaders, noteUnauthorized } from './auth.js';

export class ApiError extends Error {
  constructor(status, message, field) {
    super(message);
    this.status = status;
    this.field = field;
  }
}

async function request(method, path, body) {
  const init = { method, headers: { ...authHeaders() } };
  if (body !== undefined) {
    init.headers['Content-Type'] = 'application/json';
    init.body = JSON.stringify(body);
  }
  let res;
  try {
    res = await fetch(path, init);
  } catch (e) {
    throw new ApiError(0, `server unreachable (${method} ${path}): ${e.message}`);
  }
  if (res.status === 401) noteUnauthorized();
  const text = await res.text();
  let data = null;
  try {
    data = text ? JSON.parse(text) : null;
  } catch {
    throw new ApiError(res.status, `${method} ${path}: reply is not JSON (HTTP ${res.status})`);
  }
  if (!res.ok) {
    const msg = data && data.error ? data.error : `HTTP ${res.status}`;
    const field = data && data.field ? data.field : undefined;
    throw new ApiError(res.status, `${method} ${path}: ${msg}${field ? ` (field ${field})` : ''}`, field);
  }
  return data;
}

function query(params) {
  const q = new URLSearchParams();
  for (const [k, v] of Object.entries(params)) {
    if (v !== undefined && v !== null && v !== '') q.set(k, String(v));
  }
  const s = q.toString();
  return s ? `?${s}` : '';
}

// The spec may come nested ({spec: {...}}) or flattened into the job; accept both.
export function normalizeJob(j) {
  const spec = j.spec && typeof j.spec === 'object' ? j.spec : j;
  return {
    id: j.id,
    status: j.status || 'unknown',
    progress: typeof j.progress === 'number' ? j.progress : (j.status === 'done' ? 1 : 0),
    attempts: j.attempts ?? 0,
    error: j.error || '',
    // A job can belong to several campaigns (the same physics resubmitted under another label).
    campaigns: Array.isArray(j.campaigns) ? j.campaigns : [j.campaign ?? spec.campaign].filter(Boolean),
    spec,
    running: j.running || j.latest || j.averages || null,
    result: j.result || null,
    raw: j,
  };
}

export async function health() {
  return request('GET', '/api/health');
}

export async function listJobs({ status, campaign, limit = 1000, offset = 0 } = {}) {
  const data = await request('GET', `/api/jobs${query({ status, campaign, limit, offset })}`);
  const jobs = (data && Array.isArray(data.jobs) ? data.jobs : []).map(normalizeJob);
  return { jobs, total: data && typeof data.total === 'number' ? data.total : jobs.length };
}

export async function getJob(id) {
  const data = await request('GET', `/api/jobs/${encodeURIComponent(id)}`);
  return normalizeJob(data.job && typeof data.job === 'object' ? data.job : data);
}

// Rows of /series; the reply is either an array of rows or {series: [...]}, or columns {strain: [...], S: [...]}.
export async function getSeries(id) {
  const data = await request('GET', `/api/jobs/${encodeURIComponent(id)}/series`);
  const rows = Array.isArray(data) ? data : (data && (data.series || data.rows)) || data;
  if (Array.isArray(rows)) return rows;
  if (rows && Array.isArray(rows.strain)) {
    return rows.strain.map((_, i) => Object.fromEntries(
      Object.entries(rows).filter(([, v]) => Array.isArray(v)).map(([k, v]) => [k, v[i]])));
  }
  return [];
}

export async function cancelJob(id) {
  return request('POST', `/api/jobs/${encodeURIComponent(id)}/cancel`);
}

// Aggregated points; `protocol` keeps one protocol (each row carries `protocol` and `protocol_fields`).
export async function getPoints({ campaign, method, mu, protocol } = {}) {
  const data = await request('GET', `/api/points${query({ campaign, method, mu, protocol })}`);
  return Array.isArray(data) ? data : (data && data.points) || [];
}

function fitList(list) {
  let fits = list;
  if (fits && !Array.isArray(fits)) fits = Object.values(fits);
  return (fits || []).filter((f) => f && typeof f === 'object').map(normalizeFit);
}

// The campaign's fits: `latest` of each kind (any origin), `auto` (the automatic refit's latest
// of each kind) and `user` (fits asked for by hand, newest first).
export async function getFitSets(campaign) {
  const data = await request('GET', `/api/fits${query({ campaign })}`);
  if (Array.isArray(data)) return { latest: fitList(data), auto: [], user: [] };
  return { latest: fitList(data && data.fits), auto: fitList(data && data.auto), user: fitList(data && data.user) };
}

// Latest fit of each kind. Accepts {fits: [...]}, {fits: {key: fit}} or a bare list.
export async function getFits(campaign) {
  return (await getFitSets(campaign)).latest;
}

// The server's fit models (the C++ registry): [{name, summary, params, cases, filter: {method, mu}}].
export async function getFitModels() {
  const data = await request('GET', '/api/fit-models');
  return (data && Array.isArray(data.models) ? data.models : []).filter((m) => m && m.name);
}

const sleep = (ms) => new Promise((resolve) => setTimeout(resolve, ms));

// A fit with a bootstrap is a task (202 + poll URL): wait for it here, so callers get the record.
export async function postFit(body, { pollMs = 500, timeoutMs = 600000 } = {}) {
  const data = await request('POST', '/api/fits', body);
  if (data && data.task !== undefined && data.poll) {
    const end = Date.now() + timeoutMs;
    for (;;) {
      const t = await request('GET', data.poll);
      if (t.status === 'done') return normalizeFit(t.fit);
      if (t.status === 'failed') {
        const e = t.error || {};
        throw new ApiError(400, `fit task ${t.id}: ${e.message || 'failed'}${e.field ? ` (field ${e.field})` : ''}`, e.field);
      }
      if (Date.now() > end) throw new ApiError(0, `fit task ${data.task} still ${t.status} after ${timeoutMs / 1000} s`);
      await sleep(pollMs);
    }
  }
  return normalizeFit(data && data.fit ? data.fit : data);
}

// A stored fit may wrap the result ({result: {...}, computed_at}) or be the result itself.
export function normalizeFit(f) {
  const r = f.result && (f.result.params || f.result.model) ? f.result : f;
  const kind = String(f.kind || '');
  const computed = f.computed_at ?? f.computed ?? f.created_at ?? r.computed_at ?? '';
  const failed = f.failed === true || f.status === 'failed' || r.converged === false;
  return {
    id: f.id,
    kind,
    model: r.model || f.model || kind.split('/')[0],
    fitCase: r.case || f.case || kind.split('/')[1] || '',
    origin: f.origin || (f.request && f.request.auto ? 'auto' : 'user'),
    status: f.status || (failed ? 'failed' : 'ok'),
    failed,
    stale: f.stale === true ? true : f.stale === false ? false : null,
    protocol: f.protocol || r.protocol || '',
    protocolFields: f.protocol_fields || r.protocol_fields || null,
    request: f.request || {},
    jobs: Array.isArray(f.jobs) ? f.jobs : [],
    params: r.params || {},
    chi2_dof: r.chi2_dof,
    chi2: r.chi2,
    dof: r.dof,
    p_value: r.p_value,
    errors: r.errors || '',
    sp_correlation: r.sp_correlation,
    corrections: r.corrections,
    stability: r.stability && Array.isArray(r.stability.scan) ? r.stability : null,
    unstable: !!(r.stability && r.stability.unstable),
    profile: r.profile && Array.isArray(r.profile.phi_J) ? r.profile : null,
    n_points: r.n_points,
    window: r.window || {},
    converged: r.converged,
    message: r.message || '',
    // Unix seconds from the store; shown as ISO time so it reads the same in every locale.
    computed_at: typeof computed === 'number' ? new Date(computed * 1000).toISOString().replace('.000', '') : String(computed),
  };
}

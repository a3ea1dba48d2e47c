// Fetch wrappers for the REST API of docs/service.md, one function per endpoint. Every reply is
// checked against the shape the server sends (server/handlers/*.cpp): a reply of any other shape
// throws a ShapeError naming the endpoint and the field, so a server/dashboard mismatch shows as
// an error instead of as empty tables. Fields the server adds beyond these are passed through.
// Pinned by tests/clients/api_contract.test.mjs against a real server's replies.
import { authHeaders, noteUnauthorized } from './auth.js';

export class ApiError extends Error {
  constructor(status, message, field) {
    super(message);
    this.status = status;
    this.field = field;
  }
}

// A 2xx reply whose shape is not the server's.
export class ShapeError extends ApiError {
  constructor(status, what, field, expected, got) {
    super(status, `${what}: unexpected reply: ${field || 'the reply'} should be ${expected}, got ${describe(got)}`, field);
    this.name = 'ShapeError';
  }
}

function describe(v) {
  if (v === undefined) return 'nothing';
  const s = JSON.stringify(v);
  return s.length > 80 ? `${s.slice(0, 77)}...` : s;
}

// ---- shapes ------------------------------------------------------------------------------------
// A shape is a predicate (a type) or an object of field -> shape. `nullable`, `oneOf`, `listOf`.

const type = (name, test) => Object.assign((v) => test(v), { label: name });
const int = type('an integer', Number.isInteger);
const num = type('a number', (v) => typeof v === 'number' && Number.isFinite(v));
const str = type('a string', (v) => typeof v === 'string');
const bool = type('a boolean', (v) => typeof v === 'boolean');
const obj = type('an object', (v) => v !== null && typeof v === 'object' && !Array.isArray(v));
const nullable = (t) => type(`${t.label} or null`, (v) => v === null || t(v));
const oneOf = (...vals) => type(`one of ${vals.join(', ')}`, (v) => vals.includes(v));
const listOf = (shape) => ({ list: shape });

const JOB_STATUS = oneOf('queued', 'running', 'done', 'failed', 'cancelled');
const SHAPES = {
  health: { ok: oneOf(true), engine_version: str, fit_rounds: nullable(int) },
  job: {
    id: int, key: str, spec: obj, campaigns: listOf(str), status: JOB_STATUS, attempts: int, progress: num,
    running: nullable(obj), result: nullable(obj), created: num, updated: num, error: nullable(str),
    worker: nullable(str), finished: nullable(num), engine_version: str,
  },
  series: { id: int, status: JOB_STATUS, series: listOf(obj) },
  cancel: { id: int, status: oneOf('cancelled') },
  point: {
    phi: num, gamma_dot: num, mu: num, N: int, method: oneOf('sllod', 'qs'), protocol: str, protocol_fields: obj,
    S: nullable(num), S_err: nullable(num), P: nullable(num), P_err: nullable(num),
    jammed_fraction: nullable(num), samples: num, samples_effective: nullable(num), S_P_cov: nullable(num),
    seeds: int, seed_values: listOf(int), jobs: listOf(int),
  },
  fit: {
    id: int, campaign: str, kind: str, origin: oneOf('auto', 'user'), status: oneOf('ok', 'failed'), failed: bool,
    computed: num, request: obj, result: obj, points: listOf(obj), jobs: listOf(int), fingerprint: str,
    protocol: str, protocol_fields: nullable(obj), stale: nullable(bool),
  },
  task: { task: int, status: oneOf('queued'), poll: str },
  taskState: { id: int, status: oneOf('queued', 'running', 'done', 'failed'), request: obj },
  model: { name: str, summary: str, params: listOf(str), cases: listOf(str), filter: obj },
};
SHAPES.jobs = { jobs: listOf(SHAPES.job), total: int, now: num };
SHAPES.jobDetail = { ...SHAPES.job, checkpoint: bool };
SHAPES.points = { points: listOf(SHAPES.point) };
SHAPES.fits = { campaign: str, fits: listOf(SHAPES.fit), auto: listOf(SHAPES.fit), user: listOf(SHAPES.fit) };
SHAPES.models = { models: listOf(SHAPES.model) };
export { SHAPES };

// Throws a ShapeError at the first field of `value` that does not match `shape`.
export function check(what, value, shape, status = 200, path = '') {
  if (typeof shape === 'function') {
    if (!shape(value)) throw new ShapeError(status, what, path, shape.label, value);
  } else if (shape.list) {
    if (!Array.isArray(value)) throw new ShapeError(status, what, path, 'a list', value);
    value.forEach((v, i) => check(what, v, shape.list, status, `${path}[${i}]`));
  } else {
    if (!obj(value)) throw new ShapeError(status, what, path, 'an object', value);
    for (const [k, s] of Object.entries(shape)) check(what, value[k], s, status, path ? `${path}.${k}` : k);
  }
  return value;
}

// ---- transport ---------------------------------------------------------------------------------

async function request(method, path, body, shape) {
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
    // Errors are {"error": message, "field"?: name}; anything else is reported as it came.
    const known = obj(data) && str(data.error);
    const msg = known ? data.error : `HTTP ${res.status}${text ? `: ${text.slice(0, 200)}` : ''}`;
    const field = known && str(data.field) ? data.field : undefined;
    throw new ApiError(res.status, `${method} ${path}: ${msg}${field ? ` (field ${field})` : ''}`, field);
  }
  const what = `${method} ${path.split('?')[0]}`;
  return typeof shape === 'function' ? shape(what, data, res.status) : check(what, data, shape, res.status);
}

function query(params) {
  const q = new URLSearchParams();
  for (const [k, v] of Object.entries(params)) {
    if (v !== undefined && v !== null && v !== '') q.set(k, String(v));
  }
  const s = q.toString();
  return s ? `?${s}` : '';
}

// ---- endpoints ---------------------------------------------------------------------------------

// The view's job: the server's record, its spec nested as the server sends it.
export function normalizeJob(j) {
  return {
    id: j.id,
    status: j.status,
    progress: j.progress,
    attempts: j.attempts,
    error: j.error || '',
    // A job can belong to several campaigns (the same physics resubmitted under another label).
    campaigns: j.campaigns,
    spec: j.spec,
    running: j.running,
    result: j.result,
    raw: j,
  };
}

export async function health() {
  return request('GET', '/api/health', undefined, SHAPES.health);
}

export async function listJobs({ status, campaign, limit = 1000, offset = 0 } = {}) {
  const data = await request('GET', `/api/jobs${query({ status, campaign, limit, offset })}`, undefined, SHAPES.jobs);
  return { jobs: data.jobs.map(normalizeJob), total: data.total };
}

export async function getJob(id) {
  return normalizeJob(await request('GET', `/api/jobs/${encodeURIComponent(id)}`, undefined, SHAPES.jobDetail));
}

// Rows of /series ({"id", "status", "series": [rows]}).
export async function getSeries(id) {
  return (await request('GET', `/api/jobs/${encodeURIComponent(id)}/series`, undefined, SHAPES.series)).series;
}

export async function cancelJob(id) {
  return request('POST', `/api/jobs/${encodeURIComponent(id)}/cancel`, undefined, SHAPES.cancel);
}

// Aggregated points; `protocol` keeps one protocol (each row carries `protocol` and `protocol_fields`).
export async function getPoints({ campaign, method, mu, protocol } = {}) {
  return (await request('GET', `/api/points${query({ campaign, method, mu, protocol })}`, undefined, SHAPES.points)).points;
}

// The campaign's fits: `latest` of each kind (any origin), `auto` (the automatic refit's latest
// of each kind) and `user` (fits asked for by hand, newest first).
export async function getFitSets(campaign) {
  const data = await request('GET', `/api/fits${query({ campaign })}`, undefined, SHAPES.fits);
  return { latest: data.fits.map(normalizeFit), auto: data.auto.map(normalizeFit), user: data.user.map(normalizeFit) };
}

// Latest fit of each kind.
export async function getFits(campaign) {
  return (await getFitSets(campaign)).latest;
}

// The server's fit models (the C++ registry): [{name, summary, params, cases, filter: {method, mu}}].
export async function getFitModels() {
  return (await request('GET', '/api/fit-models', undefined, SHAPES.models)).models;
}

const sleep = (ms) => new Promise((resolve) => setTimeout(resolve, ms));

// 200: the stored record; 202: a bootstrap task to poll.
function fitOrTask(what, data, status) {
  return check(what, data, status === 202 ? SHAPES.task : SHAPES.fit, status);
}

// A task's state; done carries the record, failed the error of what would have been a 400.
function taskState(what, data, status) {
  check(what, data, SHAPES.taskState, status);
  if (data.status === 'done') check(what, data.fit, SHAPES.fit, status, 'fit');
  if (data.status === 'failed') check(what, data.error, { field: str, message: str }, status, 'error');
  return data;
}

// A fit with a bootstrap is a task (202 + poll URL): wait for it here, so callers get the record.
export async function postFit(body, { pollMs = 500, timeoutMs = 600000 } = {}) {
  const data = await request('POST', '/api/fits', body, fitOrTask);
  if (data.task === undefined) return normalizeFit(data);
  const end = Date.now() + timeoutMs;
  for (;;) {
    const t = await request('GET', data.poll, undefined, taskState);
    if (t.status === 'done') return normalizeFit(t.fit);
    if (t.status === 'failed') {
      const e = t.error;
      throw new ApiError(400, `fit task ${t.id}: ${e.message}${e.field ? ` (field ${e.field})` : ''}`, e.field || undefined);
    }
    if (Date.now() > end) throw new ApiError(0, `fit task ${data.task} still ${t.status} after ${timeoutMs / 1000} s`);
    await sleep(pollMs);
  }
}

// The view's fit: the stored record (docs/service.md, "Fit records") with its result unpacked.
export function normalizeFit(f) {
  const r = f.result;
  const failed = f.failed || r.converged === false;
  return {
    id: f.id,
    kind: f.kind,
    model: r.model || f.kind.split('/')[0],
    fitCase: r.case || f.kind.split('/')[1] || '',
    origin: f.origin,
    status: f.status,
    failed,
    stale: f.stale,
    protocol: f.protocol,
    protocolFields: f.protocol_fields,
    request: f.request,
    jobs: f.jobs,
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
    computed_at: new Date(f.computed * 1000).toISOString().replace('.000', ''),
  };
}

// Fetch wrappers for the REST API of spec/interfaces.md, one function per endpoint, and the
// normalisers that give the views one shape whatever optional fields the server adds.

export class ApiError extends Error {
  constructor(status, message, field) {
    super(message);
    this.status = status;
    this.field = field;
  }
}

async function request(method, path, body) {
  const init = { method, headers: {} };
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

export async function getPoints({ campaign, method, mu } = {}) {
  const data = await request('GET', `/api/points${query({ campaign, method, mu })}`);
  return Array.isArray(data) ? data : (data && data.points) || [];
}

// Latest fit of each kind. Accepts {fits: [...]}, {fits: {key: fit}} or a bare list.
export async function getFits(campaign) {
  const data = await request('GET', `/api/fits${query({ campaign })}`);
  let fits = Array.isArray(data) ? data : data && data.fits;
  if (fits && !Array.isArray(fits)) fits = Object.values(fits);
  return (fits || []).filter((f) => f && typeof f === 'object').map(normalizeFit);
}

export async function postFit(body) {
  const data = await request('POST', '/api/fits', body);
  return normalizeFit(data && data.fit ? data.fit : data);
}

// A stored fit may wrap the result ({result: {...}, computed_at}) or be the result itself.
export function normalizeFit(f) {
  const r = f.result && f.result.params ? f.result : f;
  const kind = String(f.kind || '');
  const computed = f.computed_at ?? f.computed ?? f.created_at ?? r.computed_at ?? '';
  return {
    model: r.model || f.model || kind.split('/')[0],
    fitCase: r.case || f.case || kind.split('/')[1] || '',
    params: r.params || {},
    chi2_dof: r.chi2_dof,
    n_points: r.n_points,
    window: r.window || {},
    converged: r.converged,
    message: r.message || '',
    // Unix seconds from the store; shown as ISO time so it reads the same in every locale.
    computed_at: typeof computed === 'number' ? new Date(computed * 1000).toISOString().replace('.000', '') : String(computed),
  };
}

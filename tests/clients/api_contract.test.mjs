// The dashboard's web-ui/js/api.js against a real shearjam-server: every endpoint it wraps is
// called through it on a live server (real workers ran the jobs), and each real reply, captured
// on the way, is then replayed with one field broken or in a shape the server does not send:
// api.js must refuse it with a ShapeError naming the field. Run: node --test (SJ_BINARY_DIR).
import { after, before, test } from 'node:test';
import assert from 'node:assert/strict';
import fs from 'node:fs';
import os from 'node:os';
import path from 'node:path';
import { pathToFileURL } from 'node:url';
import { Service, sourceDir } from '../browser/lib/service.js';

const artifacts = fs.mkdtempSync(path.join(os.tmpdir(), 'sj-api-contract-'));
const svc = new Service(artifacts, 'api-contract');
const campaign = 'api-contract';
const base = { N: 32, mu: 0, strain_transient: 0.25, strain_measure: 0.5, series_blocks: 8, campaign };
const specs = [
  ...[0.80, 0.83, 0.86, 0.89].map((phi) => ({ ...base, method: 'sllod', phi, gamma_dot: 1e-2 })),
  ...[32, 64].flatMap((N) => [0.80, 0.83, 0.84, 0.85, 0.88].map((phi) => ({
    ...base, N, method: 'qs', phi, strain_transient: 0.02, strain_measure: 0.08, qs: { dgamma: 1e-3, relax: 'fire' } }))),
];

// api.js loaded as the browser loads it, its relative URLs sent to the live server; every reply
// is recorded (endpoint -> {status, body}) for the replays below.
const realFetch = globalThis.fetch;
const captured = new Map();
let replay = null; // when set: (url) => {status, body} answers instead of the server
globalThis.fetch = async (p, init) => {
  if (replay) {
    const r = replay(p);
    return new Response(JSON.stringify(r.body), { status: r.status, headers: { 'Content-Type': 'application/json' } });
  }
  const res = await realFetch(new URL(p, svc.url), init);
  const text = await res.text();
  const key = `${init?.method || 'GET'} ${p.split('?')[0].replace(/\/\d+(?=\/|$)/g, '/ID')}`;
  // The first successful reply of each endpoint is the one replayed (an error only until then).
  const seen = captured.get(key);
  if (!seen || (seen.status >= 300 && res.status < 300)) captured.set(key, { status: res.status, body: text ? JSON.parse(text) : null });
  return new Response(text, { status: res.status, headers: res.headers });
};
// A copy named .mjs: the same bytes, loaded as an ES module without a package.json type.
const apiCopy = path.join(artifacts, 'api.mjs');
fs.copyFileSync(path.join(sourceDir, 'web-ui', 'js', 'api.js'), apiCopy);
// api.js imports the dashboard's token module; with a package.json of type module beside them,
// node loads that copy as the same ES module the browser does.
fs.copyFileSync(path.join(sourceDir, 'web-ui', 'js', 'auth.js'), path.join(artifacts, 'auth.js'));
fs.writeFileSync(path.join(artifacts, 'package.json'), '{"type": "module"}\n');
const api = await import(pathToFileURL(apiCopy).href);

let doomedId;
let liveId;
let ids;

before(async () => {
  await svc.start();
  // The oldest queued job is failed the way a worker reports a crash, before any worker runs.
  [doomedId] = await svc.submit([{ ...base, method: 'sllod', phi: 0.85, gamma_dot: 1e-2, seed: 99 }]);
  const lease = await svc.post('/api/worker/claim', { worker: 'api-contract' });
  assert.equal(lease.id, doomedId);
  await svc.post(`/api/worker/jobs/${doomedId}/fail`, { error: 'non-finite position of disk 3 at step 120', retry: false },
    { 'X-Lease': lease.lease });
  ids = await svc.submit(specs);
  svc.startWorkers(2);
  await svc.waitFinal(ids, 120000);
  [liveId] = await svc.submit([{ ...base, N: 1024, method: 'sllod', phi: 0.86, gamma_dot: 1e-4, strain_measure: 10,
    series_blocks: 2000, campaign: `${campaign}-live` }]);
});

after(async () => {
  globalThis.fetch = realFetch;
  await svc.stop();
  fs.rmSync(artifacts, { recursive: true, force: true });
});

test('every wrapped endpoint reads the live server', async () => {
  const h = await api.health();
  assert.equal(h.ok, true);
  const { jobs, total } = await api.listJobs({ campaign });
  assert.equal(total, specs.length + 1);
  assert.deepEqual(jobs.map((j) => j.id).sort((a, b) => a - b), [doomedId, ...ids]);
  const done = jobs.find((j) => j.id === ids[0]);
  assert.equal(done.status, 'done');
  assert.equal(done.progress, 1);
  assert.equal(done.spec.phi, 0.80);
  assert.deepEqual(done.campaigns, [campaign]);
  assert.equal(typeof done.result.S, 'number');
  const failed = await api.getJob(doomedId);
  assert.equal(failed.status, 'failed');
  assert.match(failed.error, /non-finite position of disk 3/);
  assert.equal((await api.listJobs({ campaign, status: 'failed' })).total, 1);
  const rows = await api.getSeries(ids[0]);
  assert.ok(rows.length >= 8, `${rows.length} series rows`);
  assert.equal(typeof rows[0].S, 'number');
  const cancelled = await api.cancelJob(liveId);
  assert.deepEqual(cancelled, { id: liveId, status: 'cancelled' });
  const points = await api.getPoints({ campaign });
  assert.equal(points.length, 4 + 10);
  assert.ok(points.filter((p) => p.method === 'qs').every((p) => p.jammed_fraction >= 0 && p.jammed_fraction <= 1));
  const models = await api.getFitModels();
  assert.ok(['jammed_fraction', 'scaling', 'frictional'].every((m) => models.some((x) => x.name === m)));
  const fit = await api.postFit({ model: 'jammed_fraction', campaign });
  assert.equal(fit.kind, 'jammed_fraction');
  assert.equal(fit.origin, 'user');
  assert.match(fit.computed_at, /^\d{4}-\d\d-\d\dT\d\d:\d\d:\d\d(\.\d+)?Z$/);
  const boot = await api.postFit({ model: 'jammed_fraction', campaign, bootstrap: 4 }, { pollMs: 100 });
  assert.equal(boot.request.bootstrap, 4);
  const sets = await api.getFitSets(campaign);
  assert.ok(sets.user.some((f) => f.id === fit.id) && sets.user.some((f) => f.id === boot.id));
  assert.ok(sets.latest.some((f) => f.kind === 'jammed_fraction'));
});

test('error replies keep their status and field', async () => {
  await assert.rejects(api.getJob(999999), (e) => e instanceof api.ApiError && e.status === 404 && e.field === 'id');
  await assert.rejects(api.postFit({ model: 'no_such_model', campaign }),
    (e) => e.status === 400 && e.field === 'model' && !(e instanceof api.ShapeError));
  await assert.rejects(api.cancelJob(ids[0]), (e) => e.status === 409);
  await assert.rejects(api.postFit({ model: 'jammed_fraction', campaign, bootstrap: 2, phi_range: [0.99, 1.0] }, { pollMs: 100 }),
    (e) => e.status === 400 && /fit task/.test(e.message));
});

// Replays one captured reply, changed by `mutate`, to `call`; api.js must throw a ShapeError on `field`.
async function refuses(key, call, mutate, field) {
  const real = captured.get(key);
  assert.ok(real, `no reply of ${key} was captured (have: ${[...captured.keys()].join(', ')})`);
  const body = mutate(structuredClone(real.body));
  replay = () => ({ status: real.status, body });
  try {
    await assert.rejects(call(), (e) => {
      assert.ok(e instanceof api.ShapeError, `${key}: expected a ShapeError, got ${e}`);
      assert.equal(e.field, field, e.message);
      return true;
    });
  } finally {
    replay = null;
  }
}

test('the captured replies themselves pass when replayed unchanged', async () => {
  for (const [key, call] of [['GET /api/health', () => api.health()], ['GET /api/jobs', () => api.listJobs()],
    ['GET /api/points', () => api.getPoints()], ['GET /api/fits', () => api.getFitSets(campaign)],
    ['GET /api/fit-models', () => api.getFitModels()]]) {
    const real = captured.get(key);
    replay = () => real;
    try { await call(); } finally { replay = null; }
  }
});

test('a reply of another shape fails loudly, naming the field', async () => {
  const jobs = 'GET /api/jobs';
  await refuses('GET /api/health', () => api.health(), (b) => ({ ...b, ok: 'yes' }), 'ok');
  await refuses(jobs, () => api.listJobs(), (b) => b.jobs, '');                       // a bare list
  await refuses(jobs, () => api.listJobs(), (b) => { delete b.total; return b; }, 'total');
  await refuses(jobs, () => api.listJobs(), (b) => { b.jobs[0].status = 'finished'; return b; }, 'jobs[0].status');
  await refuses(jobs, () => api.listJobs(), (b) => { b.jobs[1].spec = JSON.stringify(b.jobs[1].spec); return b; }, 'jobs[1].spec');
  await refuses(jobs, () => api.listJobs(), (b) => { b.jobs[0].campaigns = b.jobs[0].campaigns[0]; return b; }, 'jobs[0].campaigns');
  await refuses('GET /api/jobs/ID', () => api.getJob(1), (b) => ({ job: b }), 'id');     // a wrapped record
  await refuses('GET /api/jobs/ID', () => api.getJob(1), (b) => { delete b.checkpoint; return b; }, 'checkpoint');
  await refuses('GET /api/jobs/ID/series', () => api.getSeries(1), (b) => b.series, '');
  await refuses('GET /api/jobs/ID/series', () => api.getSeries(1),
    (b) => ({ ...b, series: { strain: b.series.map((r) => r.strain) } }), 'series');   // columns
  await refuses('POST /api/jobs/ID/cancel', () => api.cancelJob(1), (b) => ({ ...b, status: 'stopping' }), 'status');
  await refuses('GET /api/points', () => api.getPoints(), (b) => b.points, '');
  await refuses('GET /api/points', () => api.getPoints(), (b) => { b.points[0].N = '32'; return b; }, 'points[0].N');
  await refuses('GET /api/points', () => api.getPoints(), (b) => { delete b.points[2].protocol; return b; }, 'points[2].protocol');
  await refuses('GET /api/fits', () => api.getFitSets(campaign), (b) => b.fits, '');
  await refuses('GET /api/fits', () => api.getFitSets(campaign),
    (b) => ({ ...b, fits: Object.fromEntries(b.fits.map((f) => [f.kind, f])) }), 'fits');  // a map by kind
  await refuses('GET /api/fits', () => api.getFitSets(campaign), (b) => { b.user[0].result = null; return b; }, 'user[0].result');
  await refuses('GET /api/fits', () => api.getFitSets(campaign), (b) => { b.user[0].computed = '2026-12-17'; return b; }, 'user[0].computed');
  await refuses('GET /api/fit-models', () => api.getFitModels(), (b) => b.models, '');
  await refuses('GET /api/fit-models', () => api.getFitModels(), (b) => { delete b.models[0].name; return b; }, 'models[0].name');
  await refuses('POST /api/fits', () => api.postFit({}), (b) => b.result, 'id');        // the bare result
});

// Browser tests of the dashboard against a real shearjam-server and real workers that run a tiny
// campaign to the end: jobs table, a job's trace, collapse plots with fitted curves, a failed
// job's error, export buttons, and a live job's progress advancing without a reload.
import { after, before, describe, test } from 'node:test';
import assert from 'node:assert/strict';
import fs from 'node:fs';
import { Service, sourceDir, binaryDir, waitFor } from './lib/service.js';
import { launchBrowser, screenshot, artifactDir } from './lib/browser.js';
import { campaign, campaignSpecs, doomedSpec, doomedError, liveSpec, fitRequests } from './lib/campaign.js';

const artifacts = artifactDir(binaryDir);
const svc = new Service(artifacts, 'dashboard');
let browser;
let page;
let campaignIds = [];
let doomedId;
const fitErrors = {};

// Fails the oldest queued job (the doomed one, submitted first) the way a worker reports a crash.
async function failDoomedJob() {
  [doomedId] = await svc.submit([doomedSpec]);
  const lease = await svc.post('/api/worker/claim', { worker: 'browser-test' });
  assert.equal(lease.id, doomedId, 'the doomed job is the oldest queued one');
  await svc.post(`/api/worker/jobs/${doomedId}/fail`, { error: doomedError, retry: false }, { 'X-Lease': lease.lease });
}

before(async () => {
  await svc.start();
  await failDoomedJob();
  campaignIds = await svc.submit(campaignSpecs());
  svc.startWorkers(2);
  const jobs = await svc.waitFinal(campaignIds, 90000);
  const notDone = jobs.filter((j) => j.status !== 'done');
  assert.deepEqual(notDone.map((j) => `${j.id}: ${j.status} ${j.error}`), [], 'every campaign job finishes');
  // Case A gets phi_J from the jammed-fraction fit just made, passed explicitly (as --phi-j would).
  let phiJ;
  for (const r of fitRequests) {
    try {
      const body = { ...r, campaign };
      if (r.case === 'A' && phiJ !== undefined) body.phi_J = phiJ;
      const rec = await svc.post('/api/fits', body);
      if (r.model === 'jammed_fraction') phiJ = rec.result.params.phi_J.value;
    } catch (e) {
      fitErrors[`${r.model}${r.case || ''}`] = e.message;
    }
  }
  browser = await launchBrowser();
  page = browser.page;
});

after(async () => {
  if (browser) await browser.close();
  await svc.stop();
});

async function plotState(id) {
  return page.$eval(`[data-plot="${id}"]`, (d) => ({
    points: Number(d.dataset.points || 0),
    fits: Number(d.dataset.fitCurves || 0),
    // What Plotly actually drew: marker paths and line paths in the SVG.
    markers: d.querySelectorAll('.scatterlayer .points path').length,
    lines: d.querySelectorAll('.scatterlayer .js-line').length,
  }));
}

describe('dashboard on a finished tiny campaign', () => {
  test('the jobs table lists every job of the campaign with its status', async () => {
    await page.goto(`${svc.url}/#/jobs?campaign=${campaign}`);
    await page.waitForSelector('#jobs-table tbody tr');
    await waitFor('all campaign rows', async () => (await page.$$('#jobs-table tbody tr')).length === campaignIds.length, 10000);
    const ids = await page.$$eval('#jobs-table tbody tr', (rows) => rows.map((r) => Number(r.dataset.jobId)));
    assert.deepEqual([...ids].sort((a, b) => a - b), [...campaignIds].sort((a, b) => a - b));
    const statuses = await page.$$eval('#jobs-table tbody tr', (rows) => rows.map((r) => r.dataset.status));
    assert.ok(statuses.every((s) => s === 'done'), `statuses: ${statuses}`);
    const progress = await page.$$eval('#jobs-table [data-progress]', (bars) => bars.map((b) => Number(b.dataset.progress)));
    assert.ok(progress.every((p) => p === 1), `done jobs show full progress: ${progress}`);
    // The method filter runs client-side: only SLLOD rows remain.
    await page.selectOption('select[data-filter="method"]', 'sllod');
    const slRows = await page.$$eval('#jobs-table tbody tr', (rows) => rows.map((r) => r.children[3].textContent));
    assert.deepEqual(slRows, campaignSpecs().filter((s) => s.method === 'sllod').map(() => 'sllod'));
    await page.selectOption('select[data-filter="method"]', '');
    await screenshot(page, artifacts, 'jobs', sourceDir);
  });

  test('a job page shows its spec and its S and P trace against strain', async () => {
    const jobs = await svc.jobs(`&campaign=${campaign}`);
    const sl = jobs.find((j) => j.spec.method === 'sllod' && j.spec.mu === 0 && Math.abs(j.spec.phi - 0.86) < 1e-9);
    assert.ok(sl, 'an SLLOD job at phi 0.86 exists');
    const series = (await svc.get(`/api/jobs/${sl.id}/series`)).series;
    await page.goto(`${svc.url}/#/job/${sl.id}`);
    await waitFor('the trace plot', async () => (await page.$('[data-plot="trace"]')) && (await plotState('trace')).points > 0, 10000);
    const st = await plotState('trace');
    assert.equal(st.points, 2 * series.length, 'S and P: one point per series row each');
    assert.ok(st.markers > 0, 'Plotly drew the markers');
    const specText = await page.textContent('#job-spec');
    assert.match(specText, /phi\s*0\.86/);
    assert.match(await page.textContent('#job-S'), /±/, 'the mean comes with its error');
    await screenshot(page, artifacts, 'job', sourceDir);
  });

  test('the collapse plots render points and the fitted curves', async () => {
    assert.equal(fitErrors.jammed_fraction, undefined, 'jammed_fraction fit');
    assert.equal(fitErrors.scalingA, undefined, 'scaling A fit');
    await page.goto(`${svc.url}/#/analysis?campaign=${campaign}`);
    await waitFor('the FSS collapse', async () => (await page.$('[data-plot="fss"]')) && (await plotState('fss')).points > 0, 15000);
    const points = (await svc.get(`/api/points?campaign=${campaign}`)).points;
    const fss = await plotState('fss');
    assert.equal(fss.points, points.filter((p) => p.method === 'qs').length, 'one collapse point per QS state point');
    assert.equal(fss.fits, 1, 'the fitted F(x) is drawn');
    assert.ok(fss.lines >= 1 && fss.markers > 0, `Plotly drew them: ${JSON.stringify(fss)}`);
    for (const id of ['scaling-S', 'scaling-P']) {
      const sc = await plotState(id);
      assert.ok(sc.points > 0 && sc.fits >= 1 && sc.markers > 0, `${id}: ${JSON.stringify(sc)}`);
    }
    const sl0 = points.filter((p) => p.method === 'sllod' && p.mu === 0).length;
    assert.equal((await plotState('raw-S')).points, sl0, 'raw S: every frictionless SLLOD point');
    // The fit table shows the paper's value beside ours.
    assert.match(await page.textContent('[data-fit="jammed_fraction"] tr[data-param="phi_J"]'), /0\.8425/);
    await screenshot(page, artifacts, 'collapse', sourceDir);
    await page.click('input[data-switch="case-B"]');
    await page.waitForFunction(() => [...document.querySelectorAll('h2')].some((h) => /case B/.test(h.textContent)));
    await page.click('input[data-switch="x-log"]');
    await page.locator('[data-plot="scaling-S"]').scrollIntoViewIfNeeded();
    await screenshot(page, artifacts, 'collapse-scaling', sourceDir);
  });

  test('protocols are selectable and the fit panels show origin, flags, chi2/dof, p-value and stability', async () => {
    const points = (await svc.get(`/api/points?campaign=${campaign}`)).points;
    const fits = await svc.get(`/api/fits?campaign=${campaign}`);
    await waitFor('the automatic fits', async () => (await svc.get(`/api/fits?campaign=${campaign}`)).auto.length >= 3, 30000);
    const sets = await svc.get(`/api/fits?campaign=${campaign}`);
    await page.goto(`${svc.url}/#/analysis?campaign=${campaign}&case=B`);
    await waitFor('the FSS collapse', async () => (await page.$('[data-plot="fss"]')) && (await plotState('fss')).points > 0, 15000);
    // One selector per group of points a model takes (QS, frictionless SL, frictional SL: the
    // last two differ in their default dt), listing exactly the protocols of the points.
    const groupOf = (p) => p.method + (p.method === 'sllod' && p.mu > 0 ? '-fric' : '');
    for (const group of ['qs', 'sllod', 'sllod-fric']) {
      const options = await page.$$eval(`select[data-filter="protocol-${group}"] option`, (os) => os.map((o) => o.value));
      const expected = [...new Set(points.filter((p) => groupOf(p) === group).map((p) => p.protocol))];
      assert.ok(expected.length > 0, `the campaign has ${group} points`);
      assert.deepEqual([...options].sort(), expected.sort(), `${group} protocols`);
    }
    // The automatic fits: one card per kind with its origin, chi2/dof and p-value.
    const autoCards = await page.$$eval('#auto-fits [data-fit]', (cs) => cs.map((c) => ({
      kind: c.dataset.fit, id: Number(c.dataset.fitId), origin: c.dataset.origin, failed: c.dataset.failed,
      chi2: c.querySelector('[data-value="chi2_dof"]').textContent, p: c.querySelector('[data-value="p_value"]').textContent,
      protocol: c.querySelector('[data-value="protocol"]').textContent })));
    assert.equal(autoCards.length, sets.auto.length);
    for (const card of autoCards) {
      const rec = sets.auto.find((f) => f.id === card.id);
      assert.ok(rec, `card ${card.id} is an automatic fit`);
      assert.equal(card.origin, 'auto');
      assert.equal(card.failed, String(rec.status === 'failed'));
      assert.equal(card.protocol, rec.protocol || '–');
      if (typeof rec.result.chi2_dof === 'number') assert.match(card.chi2, /^[0-9.e+-]+/);
      if (typeof rec.result.p_value === 'number') assert.notEqual(card.p, '–');
    }
    // The user's fits (posted in before()) are listed apart, newest first.
    const userIds = await page.$$eval('#user-fits tbody tr', (rows) => rows.map((r) => Number(r.dataset.fitId)));
    assert.deepEqual(userIds, sets.user.map((f) => f.id));
    assert.ok(userIds.length >= 1 && fits.user.length >= 1);
    // Window scans: drawn for every shown scaling / FSS fit that carries one, with one marker per
    // scan entry and parameter; otherwise the panel says there is none.
    const scanned = sets.auto.filter((f) => ['scaling', 'jammed_fraction'].includes(f.result.model));
    for (const f of scanned) {
      const id = `stability-${f.kind.replace(/[^a-z0-9]+/gi, '-').toLowerCase()}`;
      const scan = f.result.stability && f.result.stability.scan;
      if (scan && scan.length) {
        await waitFor(`the ${id} panel`, async () => (await page.$(`[data-plot="${id}"]`)) && (await plotState(id)).points > 0, 10000);
        const st = await plotState(id);
        assert.ok(st.markers > 0, `${id} drew markers: ${JSON.stringify(st)}`);
      } else {
        assert.match(await page.textContent('#stability'), /no window scan/i, `${f.kind}: says there is no scan`);
      }
    }
    const caseB = sets.auto.find((f) => f.kind === 'scaling/B');
    if (caseB && caseB.result.profile && caseB.result.profile.phi_J.length) {
      const st = await plotState('profile');
      assert.equal(st.points, caseB.result.profile.phi_J.length, 'one profile point per phi_J');
    } else {
      assert.match(await page.textContent('#stability'), /No χ² profile/);
    }
    await page.evaluate(() => document.querySelector('#stability').scrollIntoView());
    await screenshot(page, artifacts, 'stability', sourceDir);
    await page.evaluate(() => document.querySelector('#auto-fits').scrollIntoView());
    await screenshot(page, artifacts, 'fits', sourceDir);
    // Corrections to scaling are a per-request switch: a refit with it on saves a user scaling fit
    // that asked for them.
    const before = (await svc.get(`/api/fits?campaign=${campaign}`)).user.length;
    await page.click('input[data-switch="corrections"]');
    await page.click('#refit');
    await page.waitForSelector('#analysis-status[data-refit="done"]', { timeout: 60000 });
    const after = (await svc.get(`/api/fits?campaign=${campaign}`)).user;
    assert.ok(after.length > before, 'the refit saved user fits');
    const withCorr = after.filter((f) => f.request.corrections === true);
    assert.ok(withCorr.length >= 1 && withCorr.every((f) => f.kind.startsWith('scaling')),
      `corrections asked for scaling fits only: ${JSON.stringify(after.map((f) => [f.kind, f.request]))}`);
  });

  test('plots export as CSV and PNG', async () => {
    await page.goto(`${svc.url}/#/analysis?campaign=${campaign}`);
    await page.waitForSelector('[data-plot="raw-S"]');
    const [csv] = await Promise.all([page.waitForEvent('download'), page.click('button[data-csv="raw-S"]')]);
    const text = fs.readFileSync(await csv.path(), 'utf8');
    const lines = text.trim().split('\n');
    assert.match(lines[0], /^phi,gamma_dot,N,S,S_err/);
    assert.equal(lines.length - 1, campaignSpecs().filter((s) => s.method === 'sllod' && s.mu === 0).length);
    const [png] = await Promise.all([page.waitForEvent('download'), page.click('button[data-export="raw-S-png"]')]);
    const bytes = fs.readFileSync(await png.path());
    assert.deepEqual([...bytes.subarray(1, 4)], [0x50, 0x4e, 0x47], 'a PNG file');
    const [svg] = await Promise.all([page.waitForEvent('download'), page.click('button[data-export="raw-S-svg"]')]);
    assert.match(fs.readFileSync(await svg.path(), 'utf8'), /^<svg/);
  });

  test('a failed job shows its error in the table and on its page', async () => {
    await page.goto(`${svc.url}/#/jobs?status=failed`);
    const row = page.locator(`#jobs-table tr[data-job-id="${doomedId}"]`);
    await row.waitFor();
    assert.match(await row.locator('.job-error').textContent(), /non-finite position of disk 3/);
    await page.goto(`${svc.url}/#/job/${doomedId}`);
    await page.waitForSelector('#job-error');
    assert.match(await page.textContent('#job-error'), /non-finite position of disk 3/);
    await screenshot(page, artifacts, 'job-failed', sourceDir);
  });

  test('a live job\'s progress advances without a reload, and cancel stops it', async () => {
    const [liveId] = await svc.submit([liveSpec]);
    await page.goto(`${svc.url}/#/jobs?campaign=${liveSpec.campaign}`);
    await page.evaluate(() => { window.__sjNoReload = true; });
    const bar = page.locator(`#jobs-table tr[data-job-id="${liveId}"] [data-progress]`);
    const progress = async () => Number(await bar.getAttribute('data-progress'));
    const first = await waitFor('the live job to report progress', async () => {
      const p = await progress().catch(() => 0);
      return p > 0 ? p : null;
    }, 30000);
    const later = await waitFor('the progress bar to advance', async () => {
      const p = await progress();
      return p > first ? p : null;
    }, 30000);
    assert.ok(later > first);
    assert.equal(await page.evaluate(() => window.__sjNoReload), true, 'no reload happened');
    await screenshot(page, artifacts, 'jobs-live', sourceDir);
    await page.goto(`${svc.url}/#/job/${liveId}`);
    await waitFor('the live trace', async () => (await page.$('[data-plot="trace"]')) && (await plotState('trace')).points > 0, 20000);
    await screenshot(page, artifacts, 'job-live', sourceDir);
    await page.click('#job-head button.danger');
    await waitFor('the job to be cancelled', async () => (await svc.get(`/api/jobs/${liveId}`)).status === 'cancelled', 10000);
    await page.waitForSelector('#job-head [data-status="cancelled"]', { timeout: 10000 });
  });

  test('the page ran without script errors', () => {
    assert.deepEqual(browser.errors, []);
  });
});

// The dashboard under --token-file in real chromium: without a token its cancel and refit calls
// answer 401 and the token entry opens; the token entered once (kept in sessionStorage for the
// tab) goes out as Authorization: Bearer, so cancel and refit work, also after a reload.
import { after, before, describe, test } from 'node:test';
import assert from 'node:assert/strict';
import fs from 'node:fs';
import path from 'node:path';
import { Service, binaryDir, waitFor } from './lib/service.js';
import { launchBrowser, artifactDir } from './lib/browser.js';

const artifacts = artifactDir(binaryDir);
const svc = new Service(artifacts, 'token');
const token = 'browser-token-5d1c';
const auth = { Authorization: `Bearer ${token}` };
const campaign = 'token-camp';
let browser;
let page;
let ids = [];
const fitReplies = [];  // [status, had Authorization] of every POST /api/fits the page made

before(async () => {
  fs.mkdirSync(artifacts, { recursive: true });
  const tokenFile = path.join(artifacts, 'token.secret');
  fs.writeFileSync(tokenFile, `${token}\n`, { mode: 0o600 });
  await svc.start(['--token-file', tokenFile]);
  // Queued jobs only (no workers): cancel has something to act on, and the campaign exists.
  const specs = [0, 1].map((seed) => ({ phi: 0.84, gamma_dot: 1e-3, N: 16, seed, campaign }));
  ids = (await svc.post('/api/jobs', { jobs: specs }, auth)).jobs.map((j) => j.id);
  browser = await launchBrowser();
  page = browser.page;
  page.on('response', (r) => {
    if (r.request().method() === 'POST' && new URL(r.url()).pathname === '/api/fits')
      fitReplies.push([r.status(), Boolean(r.request().headers().authorization)]);
  });
});

after(async () => {
  if (browser) await browser.close();
  await svc.stop();
});

describe('dashboard with a token', () => {
  test('cancel without a token is refused and opens the token entry', async () => {
    await page.goto(`${svc.url}/#/jobs?campaign=${campaign}`);
    await page.waitForSelector(`[data-cancel="${ids[0]}"]`);
    assert.equal(await page.getAttribute('#token-button', 'data-token'), 'none');
    await page.click(`[data-cancel="${ids[0]}"]`);
    await page.waitForSelector('#token-form:not([hidden])');
    const banner = await page.textContent('#banner');
    assert.match(banner, /Authorization/);
    assert.equal((await svc.get(`/api/jobs/${ids[0]}`)).status, 'queued');
  });

  test('with the token entered, cancel works and the token outlives a reload', async () => {
    await page.fill('#token-input', token);
    await page.click('#token-save');
    assert.equal(await page.getAttribute('#token-button', 'data-token'), 'set');
    assert.equal(await page.evaluate(() => localStorage.length), 0, 'nothing in localStorage');
    await page.reload();
    await page.waitForSelector(`[data-cancel="${ids[0]}"]:not([disabled])`);
    await page.click(`[data-cancel="${ids[0]}"]`);
    await waitFor('the job to be cancelled', async () => (await svc.get(`/api/jobs/${ids[0]}`)).status === 'cancelled', 10000);
    assert.equal(await page.getAttribute('#token-button', 'data-token'), 'set');
  });

  test('refit sends the token: no fit request is refused for authorization', async () => {
    await page.goto(`${svc.url}/#/analysis?campaign=${campaign}`);
    await page.waitForSelector('#refit');
    fitReplies.length = 0;
    await page.click('#refit');
    await page.waitForSelector('#analysis-status[data-refit="done"]', { timeout: 60000 });
    assert.ok(fitReplies.length > 0, 'the refit posted fits');
    // Queued jobs give no points, so the fits answer 400 naming the campaign: not 401.
    assert.deepEqual(fitReplies.filter(([status, sent]) => status === 401 || !sent), []);
  });

  test('forget drops the token: the next cancel is refused again', async () => {
    await page.goto(`${svc.url}/#/jobs?campaign=${campaign}`);
    await page.click('#token-button');
    await page.click('#token-forget');
    assert.equal(await page.getAttribute('#token-button', 'data-token'), 'none');
    await page.waitForSelector(`[data-cancel="${ids[1]}"]`);
    await page.click(`[data-cancel="${ids[1]}"]`);
    await page.waitForSelector('#token-form:not([hidden])');
    assert.equal((await svc.get(`/api/jobs/${ids[1]}`)).status, 'queued');
  });
});

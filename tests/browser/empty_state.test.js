// The dashboard on a server with an empty database: every view says clearly that there is
// nothing yet instead of failing or drawing empty axes.
import { after, before, test } from 'node:test';
import assert from 'node:assert/strict';
import { Service, sourceDir, binaryDir } from './lib/service.js';
import { launchBrowser, screenshot, artifactDir } from './lib/browser.js';

const artifacts = artifactDir(binaryDir);
const svc = new Service(artifacts, 'empty');
let browser;

before(async () => {
  await svc.start();
  browser = await launchBrowser();
});

after(async () => {
  if (browser) await browser.close();
  await svc.stop();
});

test('an empty database gives clear empty states and no errors', async () => {
  const { page } = browser;
  await page.goto(`${svc.url}/#/jobs`);
  await page.waitForSelector('#jobs-body .empty');
  assert.match(await page.textContent('#jobs-body'), /No jobs yet/);
  await screenshot(page, artifacts, 'empty-jobs', sourceDir);
  await page.goto(`${svc.url}/#/analysis`);
  await page.waitForSelector('#analysis-body .empty');
  assert.match(await page.textContent('#analysis-body'), /No campaigns yet/);
  await page.goto(`${svc.url}/#/job/12345`);
  await page.waitForSelector('#banner:not([hidden])');
  assert.match(await page.textContent('#banner'), /404|no job/i);
  assert.deepEqual(browser.errors.filter((e) => !/404/.test(e)), []);
});

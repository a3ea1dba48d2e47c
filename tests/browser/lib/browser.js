// Debian's chromium driven headless by playwright-core (never a downloaded browser), with a fresh
// profile per launch; collects page errors so a test can assert the page ran cleanly.
import fs from 'node:fs';
import os from 'node:os';
import path from 'node:path';
import { chromium } from 'playwright-core';

export const chromiumPath = process.env.SJ_CHROMIUM || '/usr/bin/chromium';

export async function launchBrowser() {
  const profile = fs.mkdtempSync(path.join(os.tmpdir(), 'sj-chromium-'));
  const context = await chromium.launchPersistentContext(profile, {
    executablePath: chromiumPath,
    headless: true,
    viewport: { width: 1280, height: 800 },
    acceptDownloads: true,
    args: ['--headless', '--no-sandbox', '--disable-gpu', '--disable-quic', '--no-first-run',
      '--disable-background-networking', '--disable-component-update', '--disable-sync'],
  });
  const page = context.pages()[0] || await context.newPage();
  const errors = [];
  page.on('pageerror', (e) => errors.push(`pageerror: ${e.message}`));
  page.on('console', (m) => { if (m.type() === 'error') errors.push(`console: ${m.text()}`); });
  // Say which request failed: a console line alone does not name it.
  page.on('response', async (r) => {
    if (r.status() < 400) return;
    let body = '';
    try { body = (await r.text()).slice(0, 300); } catch (e) { body = ''; }
    errors.push(`response ${r.status()}: ${r.request().method()} ${r.url()} ${r.request().postData() || ''} -> ${body}`);
  });
  return {
    context, page, errors,
    async close() {
      await context.close();
      fs.rmSync(profile, { recursive: true, force: true });
    },
  };
}

// Screenshots go to the artifact dir; with SJ_UPDATE_DOC_SCREENSHOTS=1 also to docs/screenshots.
export async function screenshot(page, artifactDir, name, sourceDir) {
  const file = path.join(artifactDir, `${name}.png`);
  await page.screenshot({ path: file, fullPage: false });
  if (process.env.SJ_UPDATE_DOC_SCREENSHOTS === '1') {
    const docs = path.join(sourceDir, 'docs', 'screenshots');
    fs.mkdirSync(docs, { recursive: true });
    fs.copyFileSync(file, path.join(docs, `${name}.png`));
  }
  return file;
}

export function artifactDir(binaryDir) {
  const dir = process.env.SJ_ARTIFACT_DIR || path.join(binaryDir, 'browser-artifacts');
  fs.mkdirSync(dir, { recursive: true });
  return dir;
}

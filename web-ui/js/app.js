// Entry module: hash router (#/jobs, #/job/ID, #/analysis?campaign=...), error banner, health badge.
// Each view's mount() returns a cleanup that stops its live polling when the user leaves it.
import * as api from './api.js';
import { mountJobs } from './jobs_view.js';
import { mountJob } from './job_view.js';
import { mountAnalysis } from './analysis_view.js';
import { mountTokenEntry } from './auth.js';

const view = document.getElementById('view');
const banner = document.getElementById('banner');
let cleanup = null;

export function showError(err) {
  banner.textContent = err instanceof Error ? err.message : String(err);
  banner.hidden = false;
}

export function clearError() {
  banner.hidden = true;
  banner.textContent = '';
}

function parseHash() {
  const h = location.hash.replace(/^#\/?/, '');
  const [path, q] = h.split('?');
  const parts = path.split('/').filter(Boolean).map(decodeURIComponent);
  return { parts, params: new URLSearchParams(q || '') };
}

function route() {
  if (cleanup) cleanup();
  cleanup = null;
  clearError();
  view.replaceChildren();
  const { parts, params } = parseHash();
  const name = parts[0] || 'jobs';
  for (const a of document.querySelectorAll('[data-nav]')) {
    a.classList.toggle('active', a.dataset.nav === (name === 'job' ? 'jobs' : name));
  }
  const ctx = { showError, clearError };
  if (name === 'job' && parts[1]) cleanup = mountJob(view, parts[1], ctx);
  else if (name === 'analysis') cleanup = mountAnalysis(view, params, ctx);
  else cleanup = mountJobs(view, params, ctx);
}

async function pollHealth() {
  const badge = document.getElementById('health');
  try {
    const h = await api.health();
    badge.textContent = h && h.ok ? 'server ok' : 'server not ok';
  } catch (e) {
    badge.textContent = 'server unreachable';
  }
}

if (!window.Plotly) {
  showError('Plotting library missing: run scripts/setup-web.sh (npm ci in web-ui/) and reload.');
}
mountTokenEntry(document.querySelector('.topbar'));
window.addEventListener('hashchange', route);
route();
pollHealth();
setInterval(pollHealth, 10000);

// Jobs view: filterable table (campaign, status, method, mu, N) with progress bars, attempts,
// errors and cancel; refreshed by polling so running jobs advance without a reload.
import * as api from './api.js';
import { el, setChildren, num, pm, emptyState } from './dom.js';
import { startPolling } from './poll.js';

const kStatuses = ['queued', 'running', 'done', 'failed', 'cancelled'];
const kPollMs = 1000;

export function progressBar(fraction, status) {
  const f = Math.max(0, Math.min(1, Number(fraction) || 0));
  const pct = (100 * f).toFixed(1);
  return el('span', { class: 'progress-wrap' },
    el('span', { class: 'progress', role: 'progressbar', 'aria-valuemin': '0', 'aria-valuemax': '1',
      'aria-valuenow': String(f), 'data-progress': String(f), title: `${pct}% (${status})` },
    el('span', { style: `width:${pct}%` })),
    el('span', { class: 'progress-label', text: `${pct}%` }));
}

export function statusBadge(status) {
  return el('span', { class: `status status-${status}`, 'data-status': status, text: status });
}

function methodOf(job) {
  return job.spec.method || 'sllod';
}

// The stress to show: the final result when done, else the latest running average.
function stressCell(job, key) {
  const src = job.result || job.running;
  if (!src || src.measuring === false) return '–';
  const v = src[key];
  const e = src[`${key}_err`];
  if (v && typeof v === 'object') return pm(v.mean ?? v.value, v.err ?? v.stderr, 3);
  return pm(v, e, 3);
}

function uniqueSorted(values, numeric) {
  const u = [...new Set(values.filter((v) => v !== undefined && v !== null && v !== ''))];
  return numeric ? u.sort((a, b) => a - b) : u.sort();
}

function select(name, label, options, value, onchange) {
  const s = el('select', { name, 'data-filter': name, onchange });
  s.append(el('option', { value: '', text: 'all' }));
  for (const o of options) {
    const opt = el('option', { value: String(o), text: String(o) });
    if (String(o) === value) opt.selected = true;
    s.append(opt);
  }
  if (value && !options.map(String).includes(value)) s.append(el('option', { value, text: value, selected: true }));
  return el('label', {}, label, s);
}

export function mountJobs(root, params, ctx) {
  const filters = {
    campaign: params.get('campaign') || '', status: params.get('status') || '',
    method: params.get('method') || '', mu: params.get('mu') || '', N: params.get('N') || '',
  };
  const campaigns = new Set();
  let jobs = [];
  let total = 0;
  let loaded = false;

  const filterBar = el('div', { class: 'filters' });
  const summary = el('div', { class: 'muted', id: 'jobs-summary' });
  const body = el('div', { id: 'jobs-body' });
  root.append(el('h1', { text: 'Jobs' }), el('div', { class: 'card' }, filterBar, summary, body));

  function setFilter(name, value) {
    filters[name] = value;
    const q = new URLSearchParams(Object.entries(filters).filter(([, v]) => v));
    history.replaceState(null, '', `#/jobs${q.toString() ? `?${q}` : ''}`);
    render();
    if (name === 'campaign' || name === 'status') refresh();
  }

  // Rebuilt only when the choices change, so a polling refresh never closes an open dropdown.
  let filterKey = '';
  function renderFilters() {
    const opts = {
      campaign: [...campaigns].sort(), method: uniqueSorted(jobs.map(methodOf)),
      mu: uniqueSorted(jobs.map((j) => j.spec.mu ?? 0), true), N: uniqueSorted(jobs.map((j) => j.spec.N), true),
    };
    const key = JSON.stringify([opts, filters]);
    if (key === filterKey) return;
    filterKey = key;
    setChildren(filterBar,
      select('campaign', 'campaign', opts.campaign, filters.campaign, (e) => setFilter('campaign', e.target.value)),
      select('status', 'status', kStatuses, filters.status, (e) => setFilter('status', e.target.value)),
      select('method', 'method', opts.method, filters.method, (e) => setFilter('method', e.target.value)),
      select('mu', 'mu', opts.mu, filters.mu, (e) => setFilter('mu', e.target.value)),
      select('N', 'N', opts.N, filters.N, (e) => setFilter('N', e.target.value)),
      filters.campaign ? el('a', { href: `#/analysis?campaign=${encodeURIComponent(filters.campaign)}` }, 'collapse plots of this campaign →') : null);
  }

  function visible() {
    return jobs.filter((j) => (!filters.method || methodOf(j) === filters.method)
      && (!filters.mu || Number(j.spec.mu ?? 0) === Number(filters.mu))
      && (!filters.N || Number(j.spec.N) === Number(filters.N)));
  }

  async function cancel(job, button) {
    button.disabled = true;
    try {
      await api.cancelJob(job.id);
      ctx.clearError();
      await refresh();
    } catch (e) {
      ctx.showError(e);
      button.disabled = false;
    }
  }

  function row(j) {
    const s = j.spec;
    const canCancel = j.status === 'queued' || j.status === 'running';
    return el('tr', { 'data-job-id': String(j.id), 'data-status': j.status },
      el('td', {}, el('a', { href: `#/job/${encodeURIComponent(j.id)}`, text: String(j.id) })),
      el('td', { text: j.campaigns.join(', ') || '–' }),
      el('td', {}, statusBadge(j.status)),
      el('td', { text: methodOf(j) }),
      el('td', { class: 'num', text: num(s.phi) }),
      el('td', { class: 'num', text: methodOf(j) === 'qs' ? '–' : num(s.gamma_dot, 3) }),
      el('td', { class: 'num', text: num(s.mu ?? 0, 3) }),
      el('td', { class: 'num', text: String(s.N ?? '–') }),
      el('td', { class: 'num', text: String(s.seed ?? 0) }),
      el('td', {}, progressBar(j.progress, j.status)),
      el('td', { class: 'num', text: stressCell(j, 'S') }),
      el('td', { class: 'num', text: stressCell(j, 'P') }),
      el('td', { class: 'num', text: String(j.attempts) }),
      el('td', {}, j.error ? el('div', { class: 'error-text job-error', title: j.error, text: j.error.length > 160 ? `${j.error.slice(0, 160)}…` : j.error }) : ''),
      el('td', {}, canCancel ? el('button', { type: 'button', class: 'danger', 'data-cancel': String(j.id),
        onclick: (e) => cancel(j, e.target) }, 'cancel') : ''));
  }

  function render() {
    renderFilters();
    if (!loaded) {
      setChildren(body, el('div', { class: 'muted', text: 'loading…' }));
      return;
    }
    const rows = visible();
    summary.textContent = `${rows.length} shown of ${total} job${total === 1 ? '' : 's'}`
      + (jobs.length < total ? ` (first ${jobs.length} fetched)` : '');
    if (total === 0 && !filters.campaign && !filters.status) {
      setChildren(body, emptyState('No jobs yet.', ['Submit a job spec with ', el('code', { text: 'POST /api/jobs' }),
        ' (see README) and start a worker with ', el('code', { text: 'shearjam-worker serve --server URL' }), '.']));
      return;
    }
    if (rows.length === 0) {
      setChildren(body, emptyState('No job matches these filters.'));
      return;
    }
    const head = ['id', 'campaign', 'status', 'method', 'phi', 'gamma_dot', 'mu', 'N', 'seed', 'progress', 'S', 'P', 'attempts', 'error', ''];
    setChildren(body, el('table', { id: 'jobs-table' },
      el('thead', {}, el('tr', {}, head.map((h) => el('th', { text: h })))),
      el('tbody', {}, rows.map(row))));
  }

  async function refresh() {
    try {
      const r = await api.listJobs({ status: filters.status, campaign: filters.campaign });
      jobs = r.jobs;
      total = r.total;
      for (const j of jobs) for (const c of j.campaigns) campaigns.add(c);
      if (filters.campaign) campaigns.add(filters.campaign);
      loaded = true;
      ctx.clearError();
    } catch (e) {
      ctx.showError(e);
    }
    render();
  }

  render();
  return startPolling(refresh, kPollMs);
}

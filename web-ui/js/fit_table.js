// The fit tables: each automatic fit's parameters with standard errors (plain, scaled by
// sqrt(chi2/dof), bootstrap), chi2/dof with its p-value, whether it is stale, failed or unstable,
// its protocol, and the paper's values beside ours (reference_values.js); then the user's saved fits.
import { el, num, pm, emptyState } from './dom.js';
import { paperValue, paperSource } from './reference_values.js';

export function fitKind(fit) {
  return fit.model === 'scaling' ? `scaling:${fit.fitCase || 'A'}` : fit.model;
}

function windowText(w) {
  return Object.entries(w || {}).map(([k, v]) => `${k} ∈ [${(Array.isArray(v) ? v : [v]).map((x) => num(x)).join(', ')}]`).join('; ') || '–';
}

// Badges a reader must not miss: failed, stale (its points changed since), unstable (window scan).
function flags(fit) {
  const out = [];
  if (fit.failed) out.push(el('span', { class: 'flag flag-bad', 'data-flag': 'failed', text: 'failed' }));
  if (fit.stale) out.push(el('span', { class: 'flag flag-warn', 'data-flag': 'stale', text: 'stale', title: 'new points since this fit' }));
  if (fit.unstable) out.push(el('span', { class: 'flag flag-warn', 'data-flag': 'unstable', text: 'unstable', title: 'parameters move by more than their errors across the window scan' }));
  return out;
}

function phiJSource(fit) {
  const from = fit.request && fit.request.phi_J_from;
  if (from && from.fit !== undefined) return `from ${from.origin || ''} jammed_fraction fit #${from.fit}`;
  if (fit.request && fit.request.phi_J !== undefined) return 'given in the request';
  return null;
}

export function protocolText(fields) {
  if (!fields || typeof fields !== 'object') return '';
  const flat = [];
  const walk = (prefix, o) => {
    for (const [k, v] of Object.entries(o)) {
      if (v && typeof v === 'object' && !Array.isArray(v)) walk(`${prefix}${k}.`, v);
      else flat.push(`${prefix}${k}=${typeof v === 'number' ? num(v) : v}`);
    }
  };
  walk('', fields);
  return flat.join(', ');
}

function oneFit(fit) {
  const kind = fitKind(fit);
  const scaled = Object.values(fit.params).some((p) => p.stderr_scaled !== undefined);
  const boot = Object.values(fit.params).some((p) => p.bootstrap_stderr !== undefined);
  const rows = Object.entries(fit.params).map(([name, p]) => {
    const ref = paperValue(kind, name);
    return el('tr', { 'data-param': name },
      el('td', {}, name, p.fixed ? el('span', { class: 'fixed-tag', text: 'fixed' }) : null),
      el('td', { class: 'num', text: p.fixed && !Number(p.stderr) ? num(p.value, 5) : pm(p.value, p.stderr, 5) }),
      scaled ? el('td', { class: 'num', text: p.stderr_scaled === undefined || p.stderr_scaled === null ? '–' : num(p.stderr_scaled, 2) }) : null,
      boot ? el('td', { class: 'num', text: p.bootstrap_stderr === undefined || p.bootstrap_stderr === null ? '–' : num(p.bootstrap_stderr, 2) }) : null,
      el('td', { class: 'num', text: ref ? pm(ref.value, ref.err, 5) + (ref.note ? ` (${ref.note})` : '') : '–' }));
  });
  const source = phiJSource(fit);
  return el('div', { class: 'card fit-card', 'data-fit': kind, 'data-fit-id': fit.id, 'data-origin': fit.origin,
    'data-failed': String(fit.failed), 'data-stale': String(fit.stale === true), 'data-unstable': String(fit.unstable) },
    el('h2', {}, fit.model === 'scaling' ? `scaling, case ${fit.fitCase}` : fit.model, ' ', ...flags(fit)),
    el('dl', { class: 'kv' },
      el('dt', { text: 'origin' }), el('dd', { text: `${fit.origin}${fit.id !== undefined ? ` (#${fit.id})` : ''}` }),
      el('dt', { text: 'χ²/dof' }), el('dd', { 'data-value': 'chi2_dof', text: `${num(fit.chi2_dof)}${fit.dof !== undefined ? ` (dof ${fit.dof})` : ''}` }),
      el('dt', { text: 'p-value' }), el('dd', { 'data-value': 'p_value', text: num(fit.p_value) }),
      fit.errors ? el('dt', { text: 'errors' }) : null, fit.errors ? el('dd', { text: String(fit.errors) }) : null,
      fit.corrections !== undefined ? el('dt', { text: 'corrections' }) : null,
      fit.corrections !== undefined ? el('dd', { text: fit.corrections ? 'fitted' : 'none' }) : null,
      el('dt', { text: 'points used' }), el('dd', { text: `${fit.n_points ?? '–'}${fit.jobs.length ? ` (${fit.jobs.length} jobs)` : ''}` }),
      el('dt', { text: 'protocol' }), el('dd', { 'data-value': 'protocol', title: protocolText(fit.protocolFields), text: fit.protocol || '–' }),
      source ? el('dt', { text: 'φ_J' }) : null, source ? el('dd', { text: source }) : null,
      el('dt', { text: 'window' }), el('dd', { text: windowText(fit.window) }),
      el('dt', { text: 'computed' }), el('dd', { text: fit.computed_at || '–' }),
      el('dt', { text: 'converged' }), el('dd', { class: fit.converged ? '' : 'nonconv', text: fit.converged ? 'yes' : `no — ${fit.message}` })),
    el('table', { class: 'fit-table' },
      el('thead', {}, el('tr', {}, el('th', { text: 'parameter' }), el('th', { class: 'num', text: 'this campaign' }),
        scaled ? el('th', { class: 'num', text: 'err × √(χ²/dof)' }) : null,
        boot ? el('th', { class: 'num', text: 'bootstrap err' }) : null,
        el('th', { class: 'num', text: 'paper' }))),
      el('tbody', {}, rows)));
}

const kindOrder = ['jammed_fraction', 'scaling:A', 'scaling:B', 'frictional'];
const byKind = (a, b) => kindOrder.indexOf(fitKind(a)) - kindOrder.indexOf(fitKind(b));

export function fitTables(fits) {
  if (fits.length === 0) {
    return [emptyState('No automatic fits for this campaign yet.', ['They are computed when enough points have arrived.'])];
  }
  return [...[...fits].sort(byKind).map(oneFit), el('div', { class: 'muted', text: `Paper: ${paperSource} (N = 4000; see spec/model.md).` })];
}

// The fits asked for by hand (refit button, POST /api/fits), newest first: kept, never replaced.
export function userFitsTable(fits) {
  if (fits.length === 0) return emptyState('No saved fits of your own yet.', ['"refit now" saves one per model.']);
  const head = ['#', 'kind', 'protocol', 'window', 'χ²/dof', 'p', 'points', 'flags', 'computed'];
  return el('table', { class: 'fit-table', id: 'user-fits' },
    el('thead', {}, el('tr', {}, head.map((h) => el('th', { text: h })))),
    el('tbody', {}, fits.map((f) => el('tr', { 'data-fit-id': f.id, 'data-stale': String(f.stale === true), 'data-failed': String(f.failed) },
      el('td', { text: String(f.id) }), el('td', { text: fitKind(f) }),
      el('td', { title: protocolText(f.protocolFields), text: f.protocol || '–' }),
      el('td', { text: windowText(f.window) }), el('td', { class: 'num', text: num(f.chi2_dof) }),
      el('td', { class: 'num', text: num(f.p_value) }), el('td', { class: 'num', text: String(f.n_points ?? '–') }),
      el('td', {}, ...flags(f)), el('td', { text: f.computed_at })))));
}

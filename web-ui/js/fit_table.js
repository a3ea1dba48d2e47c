// The fit table: each fit's parameters with standard errors, chi2/dof, points used, window and
// time computed, with the paper's values (reference_values.js) in the next column.
import { el, num, pm, emptyState } from './dom.js';
import { paperValue, paperSource } from './reference_values.js';

export function fitKind(fit) {
  return fit.model === 'scaling' ? `scaling:${fit.fitCase || 'A'}` : fit.model;
}

function windowText(w) {
  return Object.entries(w || {}).map(([k, v]) => `${k} ∈ [${(Array.isArray(v) ? v : [v]).map((x) => num(x)).join(', ')}]`).join('; ') || '–';
}

function oneFit(fit) {
  const kind = fitKind(fit);
  const rows = Object.entries(fit.params).map(([name, p]) => {
    const ref = paperValue(kind, name);
    return el('tr', { 'data-param': name },
      el('td', {}, name, p.fixed ? el('span', { class: 'fixed-tag', text: 'fixed' }) : null),
      el('td', { class: 'num', text: p.fixed && !Number(p.stderr) ? num(p.value, 5) : pm(p.value, p.stderr, 5) }),
      el('td', { class: 'num', text: ref ? pm(ref.value, ref.err, 5) + (ref.note ? ` (${ref.note})` : '') : '–' }));
  });
  return el('div', { class: 'card fit-card', 'data-fit': kind },
    el('h2', { text: fit.model === 'scaling' ? `scaling, case ${fit.fitCase}` : fit.model }),
    el('dl', { class: 'kv' },
      el('dt', { text: 'χ²/dof' }), el('dd', { text: num(fit.chi2_dof) }),
      el('dt', { text: 'points used' }), el('dd', { text: String(fit.n_points ?? '–') }),
      el('dt', { text: 'window' }), el('dd', { text: windowText(fit.window) }),
      el('dt', { text: 'computed' }), el('dd', { text: fit.computed_at || '–' }),
      el('dt', { text: 'converged' }), el('dd', { class: fit.converged ? '' : 'nonconv', text: fit.converged ? 'yes' : `no — ${fit.message}` })),
    el('table', { class: 'fit-table' },
      el('thead', {}, el('tr', {}, el('th', { text: 'parameter' }), el('th', { class: 'num', text: 'this campaign' }),
        el('th', { class: 'num', text: 'paper' }))),
      el('tbody', {}, rows)));
}

export function fitTables(fits) {
  if (fits.length === 0) {
    return [emptyState('No fits for this campaign yet.', ['They are computed when enough points have arrived.'])];
  }
  const order = ['jammed_fraction', 'scaling:A', 'scaling:B', 'frictional'];
  const sorted = [...fits].sort((a, b) => order.indexOf(fitKind(a)) - order.indexOf(fitKind(b)));
  return [...sorted.map(oneFit), el('div', { class: 'muted', text: `Paper: ${paperSource} (N = 4000; see spec/model.md).` })];
}

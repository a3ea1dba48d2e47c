// Campaign analysis view: pick a campaign, see the collapse plots (the dashboard's reason to
// exist) and the fit table; scaling case A/B and the x-axis scale are switches, refit is a button.
import * as api from './api.js';
import { el, setChildren, emptyState } from './dom.js';
import { jammedFractionCards, scalingCards, frictionalCards, rawCards } from './collapse_plots.js';
import { fitTables, fitKind } from './fit_table.js';

function radio(name, options, value, onchange) {
  return el('span', { class: 'radio' }, options.map(([v, label]) => el('label', { style: 'margin-right:8px' },
    el('input', { type: 'radio', name, value: v, checked: v === value, 'data-switch': `${name}-${v}`, onchange: () => onchange(v) }), ` ${label}`)));
}

export function mountAnalysis(root, params, ctx) {
  const state = { campaign: params.get('campaign') || '', fitCase: params.get('case') || 'A', xMode: params.get('x') || 'linear' };
  let points = [];
  let fits = [];
  let alive = true;
  const controls = el('div', { class: 'filters' });
  const status = el('div', { class: 'muted', id: 'analysis-status' });
  const body = el('div', { id: 'analysis-body' });
  root.append(el('h1', { text: 'Collapse plots and fits' }), el('div', { class: 'card' }, controls, status), body);

  function setHash() {
    const q = new URLSearchParams({ campaign: state.campaign, case: state.fitCase, x: state.xMode });
    history.replaceState(null, '', `#/analysis?${q}`);
  }

  function renderControls(campaigns) {
    const sel = el('select', { 'data-filter': 'campaign', onchange: (e) => { state.campaign = e.target.value; setHash(); load(); } },
      campaigns.map((c) => el('option', { value: c, text: c, selected: c === state.campaign })));
    setChildren(controls,
      el('label', {}, 'campaign', sel),
      el('label', {}, 'scaling fit', radio('case', [['A', 'case A (φ_J fixed)'], ['B', 'case B (φ_J free)']], state.fitCase,
        (v) => { state.fitCase = v; setHash(); render(); })),
      el('label', {}, 'scaling x axis', radio('x', [['linear', 'linear'], ['log', 'log |x|']], state.xMode,
        (v) => { state.xMode = v; setHash(); render(); })),
      el('button', { type: 'button', id: 'refit', onclick: refit }, 'refit now'),
      el('a', { href: `#/jobs?campaign=${encodeURIComponent(state.campaign)}` }, 'jobs of this campaign →'));
  }

  function fitFor(model, fitCase) {
    return fits.find((f) => f.model === model && (!fitCase || (f.fitCase || 'A') === fitCase));
  }

  function section(title, cards, grid = true) {
    return el('section', {}, el('h2', { text: title }), el('div', { class: grid ? 'grid2' : '' }, cards));
  }

  function render() {
    if (!state.campaign) return;
    if (points.length === 0) {
      setChildren(body, emptyState(`No finished jobs in campaign "${state.campaign}" yet.`,
        ['Points appear here as its jobs finish.']));
      return;
    }
    setChildren(body,
      section('Jamming point: finite-size scaling (QS, μ = 0)', jammedFractionCards(points, fitFor('jammed_fraction'))),
      section(`Critical scaling of S and P (SLLOD, μ = 0), case ${state.fitCase}`, scalingCards(points, fitFor('scaling', state.fitCase), state.fitCase, state.xMode)),
      section('Frictional scaling', frictionalCards(points, fitFor('frictional'))),
      section('Raw S(φ) and P(φ)', rawCards(points)),
      section('Fits', fitTables(fits), false));
  }

  async function load() {
    if (!state.campaign) return;
    status.textContent = 'loading…';
    try {
      const [p, f] = await Promise.all([api.getPoints({ campaign: state.campaign }), api.getFits(state.campaign)]);
      if (!alive) return;
      points = p;
      fits = f;
      status.textContent = `${points.length} aggregated points, ${fits.length} fits (${fits.map(fitKind).join(', ') || 'none'})`;
      ctx.clearError();
    } catch (e) {
      status.textContent = '';
      ctx.showError(e);
    }
    render();
  }

  async function refit() {
    const requests = [{ model: 'jammed_fraction' }, { model: 'scaling', case: 'A' }, { model: 'scaling', case: 'B' }, { model: 'frictional' }];
    const failures = [];
    for (const r of requests) {
      try {
        await api.postFit({ ...r, campaign: state.campaign });
      } catch (e) {
        failures.push(`${r.model}${r.case ? ` ${r.case}` : ''}: ${e.message}`);
      }
    }
    await load();
    if (failures.length) status.textContent += ` — not fitted: ${failures.join('; ')}`;
  }

  (async () => {
    try {
      const { jobs } = await api.listJobs({ limit: 10000 });
      const campaigns = [...new Set(jobs.flatMap((j) => j.campaigns))].sort();
      if (!alive) return;
      if (campaigns.length === 0) {
        setChildren(body, emptyState('No campaigns yet.', ['Give jobs a ', el('code', { text: '"campaign"' }), ' label when submitting them.']));
        return;
      }
      if (!campaigns.includes(state.campaign)) state.campaign = campaigns[0];
      setHash();
      renderControls(campaigns);
      await load();
    } catch (e) {
      ctx.showError(e);
    }
  })();
  return () => { alive = false; };
}

// Campaign analysis view: pick a campaign and, per method, one protocol (points of different
// protocols are never drawn or fitted together), see the collapse plots (the dashboard's reason to
// exist), the automatic fits with their window scans and case B's chi2 profile, and the user's
// saved fits; scaling case A/B and the x-axis scale are switches, refit is a button that runs
// every model the server's registry lists (GET /api/fit-models).
import * as api from './api.js';
import { el, setChildren, emptyState } from './dom.js';
import { jammedFractionCards, scalingCards, frictionalCards, rawCards } from './collapse_plots.js';
import { fitTables, userFitsTable, fitKind, protocolText } from './fit_table.js';
import { stabilityCards, profileCard } from './fit_stability.js';

function radio(name, options, value, onchange) {
  return el('span', { class: 'radio' }, options.map(([v, label]) => el('label', { style: 'margin-right:8px' },
    el('input', { type: 'radio', name, value: v, checked: v === value, 'data-switch': `${name}-${v}`, onchange: () => onchange(v) }), ` ${label}`)));
}

const methodOf = (p) => p.method || (Number(p.gamma_dot) > 0 ? 'sllod' : 'qs');

// Protocols are chosen per group of points a model can take: QS, frictionless SL and frictional
// SL. Frictional and frictionless SL jobs differ in their default dt, so one SL protocol cannot
// serve both the scaling and the frictional fits.
const kGroups = [['qs', 'QS protocol'], ['sllod', 'SLLOD protocol'], ['sllod-fric', 'frictional SLLOD protocol']];
const groupOf = (p) => methodOf(p) + (methodOf(p) === 'sllod' && Number(p.mu) > 0 ? '-fric' : '');
const modelGroup = (m) => (m && m.filter ? m.filter.method + (m.filter.mu === 'positive' ? '-fric' : '') : '');
const noProtocols = () => Object.fromEntries(kGroups.map(([g]) => [g, '']));

// Protocols of one group with their point counts, most points first (the server's default too).
function protocolsOf(points, group) {
  const m = new Map();
  for (const p of points) {
    if (groupOf(p) !== group || !p.protocol) continue;
    if (!m.has(p.protocol)) m.set(p.protocol, { id: p.protocol, fields: p.protocol_fields, n: 0 });
    m.get(p.protocol).n += 1;
  }
  return [...m.values()].sort((a, b) => b.n - a.n || a.id.localeCompare(b.id));
}

// What tells a method's protocols apart (the fields whose values differ), for the selector labels.
function differingFields(protocols) {
  if (protocols.length < 2) return null;
  const texts = protocols.map((p) => new Set(protocolText(p.fields).split(', ')));
  const common = [...texts[0]].filter((t) => texts.every((s) => s.has(t)));
  return protocols.map((p, i) => [...texts[i]].filter((t) => !common.includes(t)).join(', '));
}

export function mountAnalysis(root, params, ctx) {
  const state = { campaign: params.get('campaign') || '', fitCase: params.get('case') || 'A', xMode: params.get('x') || 'linear',
    protocol: { qs: params.get('pq') || '', sllod: params.get('ps') || '', 'sllod-fric': params.get('pf') || '' },
    corrections: params.get('corr') === '1' };
  let allPoints = [];
  let fitSets = { latest: [], auto: [], user: [] };
  let models = [];
  let campaigns = [];
  let alive = true;
  const controls = el('div', { class: 'filters' });
  const status = el('div', { class: 'muted', id: 'analysis-status' });
  const body = el('div', { id: 'analysis-body' });
  root.append(el('h1', { text: 'Collapse plots and fits' }), el('div', { class: 'card' }, controls, status), body);

  function setHash() {
    const q = new URLSearchParams({ campaign: state.campaign, case: state.fitCase, x: state.xMode });
    if (state.protocol.qs) q.set('pq', state.protocol.qs);
    if (state.protocol.sllod) q.set('ps', state.protocol.sllod);
    if (state.protocol['sllod-fric']) q.set('pf', state.protocol['sllod-fric']);
    if (state.corrections) q.set('corr', '1');
    history.replaceState(null, '', `#/analysis?${q}`);
  }

  function protocolSelect(group, label) {
    const list = protocolsOf(allPoints, group);
    if (list.length === 0) return null;
    const diff = differingFields(list);
    return el('label', { title: protocolText((list.find((p) => p.id === state.protocol[group]) || list[0]).fields) }, label,
      el('select', { 'data-filter': `protocol-${group}`, onchange: (e) => { state.protocol[group] = e.target.value; setHash(); renderControls(); render(); } },
        list.map((p, i) => el('option', { value: p.id, selected: p.id === state.protocol[group],
          text: `${p.id} (${p.n} points${diff ? `; ${diff[i] || 'same fields'}` : ''})` }))));
  }

  function renderControls() {
    const sel = el('select', { 'data-filter': 'campaign', onchange: (e) => { state.campaign = e.target.value; state.protocol = noProtocols(); setHash(); load(); } },
      campaigns.map((c) => el('option', { value: c, text: c, selected: c === state.campaign })));
    setChildren(controls,
      el('label', {}, 'campaign', sel),
      kGroups.map(([g, label]) => protocolSelect(g, label)),
      el('label', {}, 'scaling fit', radio('case', [['A', 'case A (φ_J fixed)'], ['B', 'case B (φ_J free)']], state.fitCase,
        (v) => { state.fitCase = v; setHash(); render(); })),
      el('label', {}, 'scaling x axis', radio('x', [['linear', 'linear'], ['log', 'log |x|']], state.xMode,
        (v) => { state.xMode = v; setHash(); render(); })),
      models.some((m) => m.corrections) ? el('label', { title: 'refit with corrections to scaling, S and P times 1 + c (γ̇/γ̇_max)^ω' },
        el('input', { type: 'checkbox', 'data-switch': 'corrections', checked: state.corrections,
          onchange: (e) => { state.corrections = e.target.checked; setHash(); } }), ' corrections to scaling') : null,
      el('button', { type: 'button', id: 'refit', onclick: refit }, 'refit now'),
      el('a', { href: `#/jobs?campaign=${encodeURIComponent(state.campaign)}` }, 'jobs of this campaign →'));
  }

  // Default protocol per group: the automatic fit's, else the one with most points.
  function chooseProtocols() {
    for (const [group] of kGroups) {
      const list = protocolsOf(allPoints, group);
      if (list.some((p) => p.id === state.protocol[group])) continue;
      const model = models.find((m) => modelGroup(m) === group);
      const auto = fitSets.auto.find((f) => model && f.model === model.name && list.some((p) => p.id === f.protocol));
      state.protocol[group] = auto ? auto.protocol : (list[0] ? list[0].id : '');
    }
  }

  const shownPoints = () => allPoints.filter((p) => !p.protocol || p.protocol === state.protocol[groupOf(p)]);

  // The fit drawn over the points: of the shown protocol, automatic first, else the newest saved one.
  function fitFor(model, fitCase) {
    const match = (f) => f.model === model && (!fitCase || (f.fitCase || 'A') === fitCase);
    const wanted = models.find((m) => m.name === model);
    const proto = wanted && wanted.filter ? state.protocol[modelGroup(wanted)] : '';
    const ofProto = (f) => !proto || !f.protocol || f.protocol === proto;
    return fitSets.auto.find((f) => match(f) && ofProto(f)) || fitSets.user.find((f) => match(f) && ofProto(f))
      || fitSets.latest.find((f) => match(f) && ofProto(f));
  }

  function section(title, cards, grid = true, id = undefined) {
    return el('section', { id }, el('h2', { text: title }), el('div', { class: grid ? 'grid2' : '' }, cards));
  }

  function render() {
    if (!state.campaign) return;
    const points = shownPoints();
    if (points.length === 0) {
      setChildren(body, emptyState(`No finished jobs in campaign "${state.campaign}" yet.`,
        ['Points appear here as its jobs finish.']));
      return;
    }
    const caseB = fitFor('scaling', 'B');
    const shownFits = ['jammed_fraction', 'scaling:A', 'scaling:B', 'frictional']
      .map((k) => (k.startsWith('scaling') ? fitFor('scaling', k.split(':')[1]) : fitFor(k)))
      .filter(Boolean);
    setChildren(body,
      section('Jamming point: finite-size scaling (QS, μ = 0)', jammedFractionCards(points, fitFor('jammed_fraction'))),
      section(`Critical scaling of S and P (SLLOD, μ = 0), case ${state.fitCase}`, scalingCards(points, fitFor('scaling', state.fitCase), state.fitCase, state.xMode)),
      section('Frictional scaling', frictionalCards(points, fitFor('frictional'))),
      section('Raw S(φ) and P(φ)', rawCards(points)),
      section('Stability of the fits', [...stabilityCards(shownFits), profileCard(caseB)], true, 'stability'),
      section('Automatic fits (latest of each kind)', fitTables(fitSets.auto.length ? fitSets.auto : fitSets.latest), false, 'auto-fits'),
      section('Your saved fits', [userFitsTable(fitSets.user)], false, 'user-fits-section'));
  }

  async function load() {
    if (!state.campaign) return;
    status.textContent = 'loading…';
    try {
      const [p, f] = await Promise.all([api.getPoints({ campaign: state.campaign }), api.getFitSets(state.campaign)]);
      if (!alive) return;
      allPoints = p;
      fitSets = f;
      chooseProtocols();
      setHash();
      renderControls();
      const all = [...fitSets.auto, ...fitSets.user];
      status.textContent = `${shownPoints().length} of ${allPoints.length} aggregated points shown, ${fitSets.auto.length} automatic fits (${fitSets.auto.map(fitKind).join(', ') || 'none'}), ${fitSets.user.length} saved`
        + (all.some((x) => x.stale) ? '; some fits are stale' : '');
      ctx.clearError();
    } catch (e) {
      status.textContent = '';
      ctx.showError(e);
    }
    render();
  }

  // One request per model (and case) of the registry, each on the shown protocol of its group.
  async function refit() {
    status.dataset.refit = 'running';  // lets a reader (and the browser test) tell when it is over
    const failures = [];
    for (const m of models) {
      for (const c of (m.cases && m.cases.length ? m.cases : [undefined])) {
        const body = { model: m.name, campaign: state.campaign };
        if (c) body.case = c;
        const proto = m.filter ? state.protocol[modelGroup(m)] : '';
        if (proto) body.protocol = proto;
        if (state.corrections && m.corrections) body.corrections = true;
        try {
          await api.postFit(body);
        } catch (e) {
          failures.push(`${m.name}${c ? ` ${c}` : ''}: ${e.message}`);
        }
      }
    }
    await load();
    if (failures.length) status.textContent += ` — not fitted: ${failures.join('; ')}`;
    status.dataset.refit = 'done';
  }

  (async () => {
    try {
      const [{ jobs }, ms] = await Promise.all([api.listJobs({ limit: 10000 }), api.getFitModels()]);
      models = ms;
      campaigns = [...new Set(jobs.flatMap((j) => j.campaigns))].sort();
      if (!alive) return;
      if (campaigns.length === 0) {
        setChildren(body, emptyState('No campaigns yet.', ['Give jobs a ', el('code', { text: '"campaign"' }), ' label when submitting them.']));
        return;
      }
      if (!campaigns.includes(state.campaign)) state.campaign = campaigns[0];
      setHash();
      renderControls();
      await load();
    } catch (e) {
      ctx.showError(e);
    }
  })();
  return () => { alive = false; };
}

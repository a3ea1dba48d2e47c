// The campaign plots of spec/model.md: jammed fraction and its finite-size-scaling collapse,
// the S and P scaling collapse (case A or B), frictional power laws, and raw S(phi), P(phi).
// Each builder takes aggregated points and the matching fit and returns plot cards.
import { el, num } from './dom.js';
import { plotCard, emptyCard, pointsTrace, fitTrace, palette } from './plots.js';
import * as m from './models.js';

const isQs = (p) => (p.method ? p.method === 'qs' : !(Number(p.gamma_dot) > 0));
const mu0 = (p) => Math.abs(Number(p.mu) || 0) === 0;
const isNum = (v) => v !== null && v !== undefined && v !== '' && Number.isFinite(Number(v));
const finitePos = (v) => isNum(v) && Number(v) > 0;

function groupBy(points, key) {
  const groups = new Map();
  for (const p of points) {
    const k = Number(p[key]);
    if (!groups.has(k)) groups.set(k, []);
    groups.get(k).push(p);
  }
  return [...groups.entries()].sort((a, b) => a[0] - b[0]);
}

function range(values) {
  const v = values.filter(Number.isFinite);
  return v.length ? [Math.min(...v), Math.max(...v)] : [0, 1];
}

const noFitHint = ['Fits run automatically when points arrive; ', el('code', { text: 'POST /api/fits' }), ' computes one now.'];

// Binomial error of a fraction over `samples` configurations; only a guide for the eye.
function fractionErr(p) {
  const n = Number(p.samples);
  const f = Number(p.jammed_fraction);
  return n > 0 ? Math.sqrt(Math.max(f * (1 - f), 0.25 / n) / n) : 0;
}

export function jammedFractionCards(points, fit) {
  const qs = points.filter((p) => isQs(p) && mu0(p) && isNum(p.jammed_fraction));
  if (qs.length === 0) {
    return [emptyCard('Jammed fraction f vs φ', 'No quasi-static frictionless points in this campaign.',
      ['f(φ, N) comes from QS jobs (method "qs", mu 0).'])];
  }
  const byN = groupBy(qs, 'N');
  const raw = byN.map(([N, ps], i) => {
    ps.sort((a, b) => a.phi - b.phi);
    return pointsTrace(`N = ${N}`, ps.map((p) => Number(p.phi)), ps.map((p) => Number(p.jammed_fraction)),
      ps.map(fractionErr), palette[i % palette.length], { mode: 'lines+markers' });
  });
  const cards = [plotCard({ id: 'fraction', title: 'Jammed fraction f vs φ', traces: raw,
    layout: { xaxis: { title: { text: 'φ' } }, yaxis: { title: { text: 'f' }, range: [-0.05, 1.05] } },
    csvRows: qs.map((p) => ({ phi: p.phi, N: p.N, jammed_fraction: p.jammed_fraction, samples: p.samples })),
    note: 'Error bars: binomial estimate over the sampled configurations.' })];
  if (!m.hasParams(fit, ['phi_J', 'alpha', 'b', 'dx'])) {
    cards.push(emptyCard('Finite-size-scaling collapse', 'No jammed_fraction fit yet.', noFitHint));
    return cards;
  }
  const phiJ = m.param(fit, 'phi_J'), alpha = m.param(fit, 'alpha');
  const xOf = (p) => (Number(p.phi) - phiJ) * Math.pow(m.boxSide(Number(p.phi), Number(p.N)), alpha);
  const traces = byN.map(([N, ps], i) => pointsTrace(`N = ${N}`, ps.map(xOf), ps.map((p) => Number(p.jammed_fraction)),
    ps.map(fractionErr), palette[i % palette.length]));
  const [lo, hi] = range(qs.map(xOf));
  const pad = 0.1 * (hi - lo || 1);
  const xs = m.grid(lo - pad, hi + pad, 200);
  traces.push(fitTrace('fitted F(x)', xs, xs.map((x) => m.jammedFraction(x, m.param(fit, 'b'), m.param(fit, 'dx')))));
  cards.push(plotCard({ id: 'fss', title: 'Finite-size-scaling collapse', traces,
    layout: { xaxis: { title: { text: '(φ − φ_J) L^α' } }, yaxis: { title: { text: 'f' }, range: [-0.05, 1.05] } },
    csvRows: qs.map((p) => ({ phi: p.phi, N: p.N, L: m.boxSide(p.phi, p.N), x: xOf(p), jammed_fraction: p.jammed_fraction })),
    note: `φ_J = ${num(phiJ, 5)}, α = ${num(alpha)}; F(x) = [1 + tanh((x + b)/dx)]/2.` }));
  return cards;
}

// xMode "linear": x signed; "log": |x| on a log axis, points below φ_J drawn open.
export function scalingCards(points, fit, fitCase, xMode) {
  const sl = points.filter((p) => !isQs(p) && mu0(p) && finitePos(p.gamma_dot));
  const title = (k) => `${k} collapse (case ${fitCase})`;
  if (sl.length === 0) {
    return [emptyCard(title('S'), 'No frictionless SLLOD points in this campaign.')];
  }
  const names = ['phi_J', 'beta', 'y_phi', 'y_phi_p', 'S0', 'P0', 'A_s', 'A_p', 'B_s', 'B_p'];
  if (!m.hasParams(fit, names)) {
    return [emptyCard(title('S and P'), `No scaling fit (case ${fitCase}) yet.`, noFitHint)];
  }
  const log = xMode === 'log';
  return ['S', 'P'].map((key) => {
    const yExp = key === 'S' ? 'β y_φ' : "β y_φ'";
    const use = sl.filter((p) => finitePos(p[key]));
    const traces = [];
    const csv = [];
    groupBy(use, 'gamma_dot').forEach(([g, ps], i) => {
      const c = ps.map((p) => m.scalingCoords(p, fit, key));
      c.forEach((ci, j) => csv.push({ phi: ps[j].phi, gamma_dot: g, N: ps[j].N, [key]: ps[j][key], x: ci.x, y: ci.y, y_err: ci.yErr }));
      const color = palette[i % palette.length];
      traces.push(pointsTrace(`γ̇ = ${num(g, 2)}`, c.map((ci) => (log ? Math.abs(ci.x) : ci.x)), c.map((ci) => ci.y),
        c.map((ci) => ci.yErr), color, log ? { marker: { color, size: 7, symbol: c.map((ci) => (ci.x < 0 ? 'circle-open' : 'circle')) } } : {}));
    });
    const xs = use.map((p) => m.scalingCoords(p, fit, key).x);
    const [lo, hi] = range(xs);
    if (log) {
      const ax = xs.map(Math.abs).filter((v) => v > 0);
      const [alo, ahi] = range(ax);
      const g = m.grid(alo / 2, ahi * 2, 150, true);
      if (hi > 0) traces.push(fitTrace(`fitted ${key}f, φ > φ_J`, g, g.map((x) => m.scalingFunction(x, fit, key))));
      if (lo < 0) traces.push(fitTrace(`fitted ${key}f, φ < φ_J`, g, g.map((x) => m.scalingFunction(-x, fit, key)), '#111', { line: { color: '#111', width: 2, dash: 'dash' } }));
    } else {
      const pad = 0.05 * (hi - lo || 1);
      const g = m.grid(lo - pad, hi + pad, 300);
      traces.push(fitTrace(`fitted ${key}f(x)`, g, g.map((x) => m.scalingFunction(x, fit, key))));
    }
    return plotCard({ id: `scaling-${key}`, title: title(key), traces, csvRows: csv,
      layout: { xaxis: { title: { text: log ? '|φ − φ_J| / γ̇^β' : '(φ − φ_J) / γ̇^β' }, type: log ? 'log' : 'linear' },
        yaxis: { title: { text: `${key} / γ̇^(${yExp})` }, type: 'log' } },
      note: `φ_J = ${num(m.param(fit, 'phi_J'), 5)}, β = ${num(m.param(fit, 'beta'))}`
        + (log ? '; open markers: φ < φ_J (dashed curve).' : '.') });
  });
}

export function frictionalCards(points, fit) {
  const fr = points.filter((p) => !isQs(p) && Number(p.mu) > 0);
  if (fr.length === 0) {
    return [emptyCard('Frictional S and P vs φ − φ_S(μ)', 'No frictional (mu > 0) SLLOD points in this campaign.')];
  }
  if (!fit || !fit.params || m.param(fit, 'y_phi') === undefined) {
    return [emptyCard('Frictional S and P vs φ − φ_S(μ)', 'No frictional fit yet.', noFitHint)];
  }
  return ['S', 'P'].map((key) => {
    const traces = [];
    const csv = [];
    const expo = m.param(fit, key === 'S' ? 'y_phi' : 'y_phi_p');
    groupBy(fr, 'mu').forEach(([mu, ps], i) => {
      const fp = m.frictionalParams(fit, mu);
      if (!Number.isFinite(fp.phi_S)) return;
      const use = ps.filter((p) => Number(p.phi) > fp.phi_S && finitePos(p[key]));
      const xs = use.map((p) => Number(p.phi) - fp.phi_S);
      const color = palette[i % palette.length];
      use.forEach((p, j) => csv.push({ mu, phi: p.phi, gamma_dot: p.gamma_dot, N: p.N, x: xs[j], [key]: p[key], [`${key}_err`]: p[`${key}_err`] }));
      traces.push(pointsTrace(`μ = ${mu}`, xs, use.map((p) => Number(p[key])), use.map((p) => Number(p[`${key}_err`]) || 0), color));
      const amp = key === 'S' ? fp.A : m.param(fit, 'B');
      if (xs.length && Number.isFinite(amp)) {
        const [lo, hi] = range(xs);
        const g = m.grid(lo / 1.5, hi * 1.5, 60, true);
        traces.push(fitTrace(`fit μ = ${mu}`, g, g.map((x) => amp * Math.pow(x, expo)), color, { line: { color, width: 2, dash: 'dash' } }));
      }
    });
    return plotCard({ id: `frictional-${key}`, title: `Frictional ${key} vs φ − φ_S(μ)`, traces, csvRows: csv,
      layout: { xaxis: { title: { text: 'φ − φ_S(μ)' }, type: 'log' }, yaxis: { title: { text: key }, type: 'log' } },
      note: key === 'S' ? `S = A(μ) (φ − φ_S)^y_φ, y_φ = ${num(expo)}` : `P = B (φ − φ_S)^y_φ', B = ${num(m.param(fit, 'B'))}, y_φ' = ${num(expo)}` });
  });
}

export function rawCards(points) {
  const sl = points.filter((p) => !isQs(p) && mu0(p) && finitePos(p.gamma_dot));
  if (sl.length === 0) return [emptyCard('Raw S(φ) and P(φ)', 'No frictionless SLLOD points in this campaign.')];
  return ['S', 'P'].map((key) => {
    const traces = groupBy(sl, 'gamma_dot').map(([g, ps], i) => {
      ps.sort((a, b) => a.phi - b.phi);
      return pointsTrace(`γ̇ = ${num(g, 2)}`, ps.map((p) => Number(p.phi)), ps.map((p) => Number(p[key])),
        ps.map((p) => Number(p[`${key}_err`]) || 0), palette[i % palette.length], { mode: 'lines+markers' });
    });
    return plotCard({ id: `raw-${key}`, title: `Raw ${key}(φ) per γ̇`, traces,
      csvRows: sl.map((p) => ({ phi: p.phi, gamma_dot: p.gamma_dot, N: p.N, [key]: p[key], [`${key}_err`]: p[`${key}_err`], samples: p.samples })),
      layout: { xaxis: { title: { text: 'φ' } }, yaxis: { title: { text: key }, type: 'log' } } });
  });
}

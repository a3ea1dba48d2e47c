// How far a fit can be trusted: the window scan (each parameter refitted on narrowed windows,
// drawn as its shift from the full fit in units of the full fit's error, so |shift| > 1 is what
// marks a fit unstable) and, for scaling case B, the profile chi2(phi_J) with the Δχ² = 1 line.
import { el, num } from './dom.js';
import { plotCard, emptyCard, pointsTrace, fitTrace, palette } from './plots.js';
import { fitKind } from './fit_table.js';

const isNum = (v) => v !== null && v !== undefined && v !== '' && Number.isFinite(Number(v));

function slug(kind) {
  return kind.replace(/[^a-z0-9]+/gi, '-').toLowerCase();
}

// Parameters the scan refits: those of the full fit that are neither fixed nor derived and have an error.
function scannedParams(fit) {
  return Object.entries(fit.params)
    .filter(([, p]) => !p.fixed && !p.derived && isNum(p.value) && isNum(p.stderr) && Number(p.stderr) > 0)
    .map(([name]) => name);
}

export function stabilityCard(fit) {
  const kind = fitKind(fit);
  const title = `Window scan: ${kind.replace(':', ', case ')}`;
  if (!fit.stability || fit.stability.scan.length === 0) {
    return emptyCard(title, 'This fit carries no window scan.',
      [fit.failed ? 'The fit did not converge.' : 'The server\'s fit library did not report one for this model.']);
  }
  const scan = fit.stability.scan;
  const labels = scan.map((s, i) => s.label || `window ${i + 1}`);
  const names = scannedParams(fit);
  const rows = [];
  const traces = names.map((name, k) => {
    const full = fit.params[name];
    const x = [], y = [], e = [], text = [];
    scan.forEach((s, i) => {
      const q = s.params && s.params[name];
      if (!q || !isNum(q.value)) return;
      const shift = (Number(q.value) - Number(full.value)) / Number(full.stderr);
      x.push(i);
      y.push(shift);
      e.push(isNum(q.stderr) ? Number(q.stderr) / Number(full.stderr) : 0);
      text.push(`${labels[i]}<br>${name} = ${num(q.value, 5)} ± ${num(q.stderr, 2)} (${s.n_points} points${s.converged === false ? ', not converged' : ''})`);
      rows.push({ window: labels[i], parameter: name, value: q.value, stderr: q.stderr, full_value: full.value,
        full_stderr: full.stderr, shift, n_points: s.n_points, converged: s.converged });
    });
    return pointsTrace(name, x, y, e, palette[k % palette.length], { mode: 'lines+markers', text, hoverinfo: 'text+name' });
  });
  // Scan labels are sentences ("phi: 75% of the half-width around phi_J = 0.84"): short ticks, the
  // whole label in the hover text and the CSV.
  const short = labels.map((l) => (l.length > 22 ? `${l.slice(0, 20)}…` : l));
  const band = [-1, 1].map((v) => fitTrace(v > 0 ? '±1 error of the full fit' : '', [0, labels.length - 1], [v, v],
    '#999', { line: { color: '#999', width: 1, dash: 'dot' }, showlegend: v > 0 }));
  const moved = fit.stability.moved && fit.stability.moved.length ? ` Moved: ${fit.stability.moved.join(', ')}.` : '';
  const missing = scan.filter((s) => s.converged === false || !s.params || Object.keys(s.params).length === 0).map((s, i) => s.label || `window ${i + 1}`);
  const gaps = missing.length ? ` No converged refit on: ${missing.join('; ')}.` : '';
  const thin = scan.filter((s) => s.judged === false).map((s) => s.label);
  const unjudged = thin.length ? ` Not judged (too few points to pin the model): ${thin.join('; ')}.` : '';
  return plotCard({ id: `stability-${slug(kind)}`, title, traces: [...traces, ...band],
    layout: { margin: { l: 64, r: 16, t: 10, b: 70 },
      xaxis: { tickvals: labels.map((_, i) => i), ticktext: short, tickangle: -20, automargin: true, range: [-0.3, labels.length - 0.7] },
      yaxis: { title: { text: 'shift / full-fit error' }, zeroline: true } },
    csvRows: rows,
    note: `${fit.unstable ? 'Flagged unstable' : 'Not flagged unstable'} by the fit library's rule (docs/fitting.md).${moved}${gaps}${unjudged}` });
}

export function profileCard(fit) {
  const title = 'Profile χ²(φ_J), scaling case B';
  if (!fit || !fit.profile) {
    return emptyCard(title, 'No χ² profile in this fit.', [fit && fit.failed ? 'The fit did not converge.' : 'Case B fits report it when the fit library computes one.']);
  }
  const xs = fit.profile.phi_J.map(Number);
  const chi2 = fit.profile.chi2.map((v) => (isNum(v) ? Number(v) : NaN));
  const min = Math.min(...chi2.filter(Number.isFinite));
  const d = chi2.map((v) => v - min);
  const traces = [pointsTrace('Δχ²', xs, d, null, palette[0], { mode: 'lines+markers' }),
    fitTrace('Δχ² = 1', [Math.min(...xs), Math.max(...xs)], [1, 1], '#999', { line: { color: '#999', width: 1, dash: 'dot' } })];
  const best = fit.params.phi_J;
  return plotCard({ id: 'profile', title, traces,
    layout: { xaxis: { title: { text: 'φ_J (held fixed)' } }, yaxis: { title: { text: 'χ² − min χ²' } } },
    csvRows: xs.map((x, i) => ({ phi_J: x, chi2: fit.profile.chi2[i], delta_chi2: d[i] })),
    note: best ? `Best fit φ_J = ${num(best.value, 5)} ± ${num(best.stderr, 2)}; the Δχ² = 1 crossings give the profile interval.` : '' });
}

export function stabilityCards(fits) {
  const shown = fits.filter((f) => f.model === 'scaling' || f.model === 'jammed_fraction');
  if (shown.length === 0) return [el('div', { class: 'muted', text: 'No scaling or finite-size-scaling fit yet.' })];
  return shown.map(stabilityCard);
}

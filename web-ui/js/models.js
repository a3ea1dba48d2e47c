// The fitted model functions of spec/model.md evaluated for drawing the fitted curves over the data,
// and the collapse coordinates. Must agree with common/fit/ (the C++ fits) term by term.

// Mean disk area of the four-species mix (diameters 0.7, 0.8, 0.9, 1.0, N/4 each).
const kMeanDiskArea = (Math.PI / 4) * (0.49 + 0.64 + 0.81 + 1.0) / 4;

// Box side from phi = N <area> / L^2 (model.md "System").
export function boxSide(phi, N) {
  return Math.sqrt((N * kMeanDiskArea) / phi);
}

export function param(fit, name) {
  const p = fit && fit.params ? fit.params[name] : undefined;
  return p && Number.isFinite(Number(p.value)) ? Number(p.value) : undefined;
}

// F(x) = {1 + tanh((x + b)/dx)}/2 (model.md "Jamming point by finite-size scaling").
export function jammedFraction(x, b, dx) {
  return 0.5 * (1 + Math.tanh((x + b) / dx));
}

// Scaling collapse (model.md "Critical scaling"): x = (phi - phi_J)/gdot^beta,
// y = S/gdot^(beta y_phi) (or P with y_phi').
export function scalingCoords(point, fit, which) {
  const phiJ = param(fit, 'phi_J');
  const beta = param(fit, 'beta');
  const y = param(fit, which === 'S' ? 'y_phi' : 'y_phi_p');
  const value = Number(point[which]);
  const err = Number(point[`${which}_err`]);
  const g = Number(point.gamma_dot);
  const scale = Math.pow(g, beta * y);
  return { x: (Number(point.phi) - phiJ) / Math.pow(g, beta), y: value / scale, yErr: err / scale };
}

// Sf(x) = S0 (1 + A x^y) above phi_J; S0 / (1 + B |x|^(2/beta - y)) below (Bagnold regime).
export function scalingFunction(x, fit, which) {
  const beta = param(fit, 'beta');
  const y = param(fit, which === 'S' ? 'y_phi' : 'y_phi_p');
  const c0 = param(fit, which === 'S' ? 'S0' : 'P0');
  const A = param(fit, which === 'S' ? 'A_s' : 'A_p');
  const B = param(fit, which === 'S' ? 'B_s' : 'B_p');
  if (x >= 0) return c0 * (1 + A * Math.pow(x, y));
  return c0 / (1 + B * Math.pow(-x, 2 / beta - y));
}

export function hasParams(fit, names) {
  return !!fit && names.every((n) => param(fit, n) !== undefined);
}

// The fitted phi_S(mu) and A(mu) for a friction value, matched numerically ("phi_S@0.2" vs mu 0.2).
export function frictionalParams(fit, mu) {
  const out = {};
  for (const [name, p] of Object.entries((fit && fit.params) || {})) {
    const at = name.indexOf('@');
    if (at < 0 || Math.abs(Number(name.slice(at + 1)) - mu) > 1e-12) continue;
    out[name.slice(0, at)] = Number(p.value);
  }
  return out;
}

// n points spread evenly (lin) or by ratio (log) over [lo, hi].
export function grid(lo, hi, n, log = false) {
  const out = [];
  for (let i = 0; i < n; i++) {
    const t = i / (n - 1);
    out.push(log ? lo * Math.pow(hi / lo, t) : lo + (hi - lo) * t);
  }
  return out;
}

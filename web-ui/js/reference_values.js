// The paper's reported values (Otsuki & Hayakawa; restated in spec/model.md), shown beside our fits.
// Reference data for comparison only: nothing here is plotted as if it were a job's result.

export const paperSource = 'Otsuki & Hayakawa, "Rheology of sheared granular particles near jamming transition"';

// Keyed by fit kind: "jammed_fraction", "scaling:A", "scaling:B", "frictional".
// Each entry: NAME -> {value, err?, note?}.
export const paperValues = {
  jammed_fraction: {
    phi_J: { value: 0.8425, err: 0.00004 },
    alpha: { value: 1.0 },
    b: { value: 0.0079 },
    dx: { value: 0.042 },
  },
  'scaling:A': {
    phi_J: { value: 0.8425, err: 0.00004, note: 'fixed (FSS)' },
    beta: { value: 0.43, err: 0.01 },
    y_phi: { value: 1.09, err: 0.04 },
    y_phi_p: { value: 1.06, err: 0.04 },
    S0: { value: 0.96 },
    P0: { value: 8.0 },
    A_s: { value: 21 },
    A_p: { value: 24 },
    B_s: { value: 11157 },
    B_p: { value: 16803 },
    y_gamma: { value: 0.47 },
    y_gamma_p: { value: 0.46 },
  },
  'scaling:B': {
    phi_J: { value: 0.8426, err: 0.0004 },
    beta: { value: 0.40, err: 0.01 },
    y_phi: { value: 1.0, err: 0.1 },
    y_phi_p: { value: 1.0, err: 0.1 },
  },
  frictional: {
    y_phi: { value: 0.97, err: 0.01 },
    y_phi_p: { value: 0.98, err: 0.01 },
    B: { value: 0.44 },
    'phi_S@0.2': { value: 0.82 },
    'phi_S@0.4': { value: 0.81 },
    'phi_S@0.8': { value: 0.79 },
    'phi_S@2': { value: 0.78 },
    'A@0.2': { value: 0.10 },
    'A@0.4': { value: 0.11 },
    'A@0.8': { value: 0.12 },
    'A@2': { value: 0.12 },
  },
};

// Per-mu names are written as in the data ("phi_S@2.0" or "phi_S@2"): match on the number.
export function paperValue(kind, name) {
  const table = paperValues[kind] || {};
  if (table[name]) return table[name];
  const at = name.indexOf('@');
  if (at < 0) return undefined;
  const mu = Number(name.slice(at + 1));
  const prefix = name.slice(0, at + 1);
  for (const [k, v] of Object.entries(table)) {
    if (k.startsWith(prefix) && Number(k.slice(at + 1)) === mu) return v;
  }
  return undefined;
}

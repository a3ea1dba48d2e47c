// The tiny campaign the browser tests run for real: small N and short strains, phi on both sides of
// phi_J, so every plot of the dashboard has points and the fits have something to fit.
export const campaign = 'browser-tiny';

const base = { N: 32, strain_transient: 0.5, strain_measure: 1.0, series_blocks: 20, campaign };

export function campaignSpecs() {
  const specs = [];
  for (const gamma_dot of [1e-3, 3e-3, 1e-2]) {
    for (const phi of [0.80, 0.83, 0.86, 0.89]) specs.push({ ...base, method: 'sllod', phi, gamma_dot, mu: 0 });
  }
  // The QS runs set the jammed fraction: relaxed to force balance (FIRE, chosen explicitly for
  // speed), so an unjammed state carries no stress and the paper's s_th = 1e-6 tells the two
  // apart. Three sizes and phi steps of 0.01 around phi_J resolve the finite-size step well enough
  // for the FSS fit to converge.
  for (const N of [32, 64, 128]) {
    for (const phi of [0.80, 0.82, 0.83, 0.84, 0.85, 0.86, 0.88]) {
      specs.push({ ...base, N, method: 'qs', phi, mu: 0, strain_transient: 0.02, strain_measure: 0.16,
        series_blocks: 16, qs: { dgamma: 1e-3, relax: 'fire' } });
    }
  }
  for (const mu of [0.2, 0.4]) {
    for (const phi of [0.83, 0.86, 0.89]) specs.push({ ...base, method: 'sllod', phi, gamma_dot: 1e-2, mu });
  }
  return specs;
}

// A job the test fails through the worker protocol, as a crashed engine would report it.
export const doomedSpec = { ...base, method: 'sllod', phi: 0.85, gamma_dot: 0.5, mu: 0, seed: 99, campaign: `${campaign}-failed` };
export const doomedError = 'non-finite position of disk 3 at step 120 (browser test: reported through /fail)';

// Long enough to watch its progress bar move for several seconds; the test cancels it.
export const liveSpec = { N: 1024, phi: 0.86, gamma_dot: 1e-4, mu: 0, method: 'sllod', strain_transient: 1,
  strain_measure: 10, series_blocks: 2000, campaign: `${campaign}-live` };

export const fitRequests = [
  { model: 'jammed_fraction' },
  { model: 'scaling', case: 'A' },
  { model: 'scaling', case: 'B' },
  { model: 'frictional' },
];

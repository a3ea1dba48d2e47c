// One job: spec, status, attempts and error, and its streamed S and P traces against strain with
// the transient shaded and the running mean ± error of the measured part; polled while it runs.
import * as api from './api.js';
import { el, setChildren, num, pm, emptyState } from './dom.js';
import { startPolling } from './poll.js';
import { plotCard, draw, palette } from './plots.js';
import { progressBar, statusBadge } from './jobs_view.js';

const kPollMs = 1000;
const kFinal = new Set(['done', 'failed', 'cancelled']);

// {mean, err} from either flat ({S, S_err}) or nested ({S: {mean, err}}) averages.
function estimate(src, key) {
  // Before the measured part starts a running average has no samples: nothing to show yet.
  if (!src || src.measuring === false) return null;
  const v = src[key];
  if (v && typeof v === 'object') return { mean: Number(v.mean ?? v.value), err: Number(v.err ?? v.stderr) };
  if (v === undefined || v === null) return null;
  return { mean: Number(v), err: Number(src[`${key}_err`]) };
}

function specList(spec) {
  const dl = el('dl', { class: 'kv', id: 'job-spec' });
  for (const [k, v] of Object.entries(spec)) {
    if (k === 'id' || k === 'status') continue;
    dl.append(el('dt', { text: k }), el('dd', { text: typeof v === 'object' ? JSON.stringify(v) : String(v) }));
  }
  return dl;
}

// Where the job's strain starts: rows are block ends, so one block before the first row.
function strainOrigin(rows) {
  if (rows.length === 0) return 0;
  const s0 = Number(rows[0].strain);
  const block = rows.length > 1 ? Number(rows[1].strain) - s0 : s0;
  return Math.max(0, s0 - block) < 1e-12 ? 0 : s0 - block;
}

// Running mean of the measured rows, drawn as a line that settles onto the final value.
function runningMean(rows, key, from) {
  const x = [], y = [];
  let sum = 0, n = 0;
  for (const r of rows) {
    if (Number(r.strain) <= from + 1e-12) continue;
    sum += Number(r[key]);
    n += 1;
    x.push(Number(r.strain));
    y.push(sum / n);
  }
  return { x, y };
}

function traces(job, rows) {
  const origin = strainOrigin(rows);
  const transientEnd = origin + Number(job.spec.strain_transient ?? 0);
  const strain = rows.map((r) => Number(r.strain));
  const est = job.result || job.running;
  const end = strain.length ? strain[strain.length - 1] : transientEnd;
  const out = [];
  const shapes = [];
  ['S', 'P'].forEach((key, i) => {
    const axis = i === 0 ? '' : '2';
    const color = palette[i];
    out.push({ name: `${key} (block)`, x: strain, y: rows.map((r) => Number(r[key])), type: 'scatter',
      mode: 'lines+markers', marker: { size: 4, color }, line: { width: 1, color }, xaxis: 'x', yaxis: `y${axis}` });
    const rm = runningMean(rows, key, transientEnd);
    out.push({ name: `${key} running mean`, x: rm.x, y: rm.y, type: 'scatter', mode: 'lines', meta: 'mean',
      line: { width: 2, color: '#111', dash: 'dot' }, xaxis: 'x', yaxis: `y${axis}` });
    const e = estimate(est, key);
    if (e && Number.isFinite(e.mean) && end > transientEnd) {
      const err = Number.isFinite(e.err) ? e.err : 0;
      out.push({ name: `${key} = ${pm(e.mean, e.err)}`, x: [transientEnd, end, end, transientEnd],
        y: [e.mean - err, e.mean - err, e.mean + err, e.mean + err], type: 'scatter', mode: 'lines',
        fill: 'toself', fillcolor: 'rgba(20,20,20,0.12)', line: { width: 0 }, meta: 'mean', xaxis: 'x', yaxis: `y${axis}` });
      shapes.push({ type: 'line', xref: 'x', yref: `y${axis}`, x0: transientEnd, x1: end, y0: e.mean, y1: e.mean,
        line: { color: '#111', width: 1.5 } });
    }
  });
  shapes.push({ type: 'rect', xref: 'x', yref: 'paper', x0: origin, x1: transientEnd, y0: 0, y1: 1,
    fillcolor: 'rgba(224,142,11,0.12)', line: { width: 0 }, layer: 'below' });
  const layout = {
    grid: { rows: 2, columns: 1, pattern: 'coupled' },
    xaxis: { title: { text: 'strain γ' }, anchor: 'y2' },
    yaxis: { title: { text: 'S' }, domain: [0.54, 1] },
    yaxis2: { title: { text: 'P' }, domain: [0, 0.46] },
    shapes,
    annotations: [{ xref: 'x', yref: 'paper', x: (origin + transientEnd) / 2, y: 1, yanchor: 'bottom',
      text: 'transient (discarded)', showarrow: false, font: { size: 11, color: '#a06000' } }],
    margin: { l: 64, r: 16, t: 22, b: 48 },
  };
  return { traces: out, layout, origin, transientEnd };
}

function transientText(job) {
  return job.running && job.running.measuring === false && job.status === 'running' ? '– (still in the transient)' : '–';
}

export function mountJob(root, id, ctx) {
  const head = el('div', { class: 'card', id: 'job-head' });
  const plotHolder = el('div', { id: 'job-trace' });
  const specCard = el('div', { class: 'card' }, el('h2', { text: 'Spec' }));
  root.append(el('h1', {}, el('a', { href: '#/jobs', text: 'Jobs' }), ` / job ${id}`), head, plotHolder, specCard);
  let plotDiv = null;
  let specShown = false;
  let csvRows = [];

  function jammedText(r) {
    const eff = typeof r.jammed_samples_effective === 'number'
      ? ` (${r.jammed_samples} states, ${num(r.jammed_samples_effective, 3)} independent)` : '';
    return `${num(r.jammed_fraction)}${eff}`;
  }
  function measuredText(job) {
    const r = job.result;
    const target = job.spec && typeof job.spec.target_rel_error === 'number' ? job.spec.target_rel_error : null;
    if (target === null) return num(r.strain_measured);
    return `${num(r.strain_measured)} of at most ${num(job.spec.strain_measure)}: target error ${num(target)} ` +
      (r.target_reached ? 'reached' : 'not reached');
  }
  function relaxationText(r) {
    return `${num(r.relax_steps_mean, 3)} MD steps per QS step (largest ${r.relax_steps_max}), ` +
      `largest residual force ${num(r.residual_force_max, 2)}`;
  }

  function renderHead(job) {
    const result = job.result || job.running;
    const S = estimate(result, 'S');
    const P = estimate(result, 'P');
    const canCancel = job.status === 'queued' || job.status === 'running';
    setChildren(head,
      el('div', { class: 'plot-head' }, statusBadge(job.status), progressBar(job.progress, job.status),
        el('span', { class: 'muted', text: `attempts: ${job.attempts}` }),
        el('span', { class: 'muted', text: job.campaigns.length ? `campaign: ${job.campaigns.join(', ')}` : '' }),
        el('a', { href: `/api/jobs/${encodeURIComponent(id)}/result.h5`, hidden: job.status !== 'done' }, 'result.h5'),
        canCancel ? el('button', { type: 'button', class: 'danger', onclick: async (e) => {
          e.target.disabled = true;
          try { await api.cancelJob(id); } catch (err) { ctx.showError(err); }
        } }, 'cancel') : null),
      job.error ? el('div', { class: 'error-text', id: 'job-error', text: `error: ${job.error}` }) : null,
      el('dl', { class: 'kv', style: 'margin-top:8px' },
        el('dt', { text: job.result ? 'S (result)' : 'S (running)' }), el('dd', { id: 'job-S', text: S ? pm(S.mean, S.err) : transientText(job) }),
        el('dt', { text: job.result ? 'P (result)' : 'P (running)' }), el('dd', { id: 'job-P', text: P ? pm(P.mean, P.err) : transientText(job) }),
        job.running && job.running.steps_per_second && job.status === 'running'
          ? [el('dt', { text: 'speed' }), el('dd', { text: `${num(job.running.steps_per_second, 3)} steps/s` })] : null,
        job.result && job.result.jammed_fraction !== undefined && job.result.jammed_fraction !== null
          ? [el('dt', { text: 'jammed fraction' }), el('dd', { id: 'job-jammed', text: jammedText(job.result) })] : null,
        job.result && typeof job.result.z_nr === 'number'
          ? [el('dt', { text: 'z, z without rattlers' }), el('dd', { text: `${num(job.result.z)}, ${num(job.result.z_nr)}` })] : null,
        job.result && typeof job.result.strain_measured === 'number'
          ? [el('dt', { text: 'strain measured' }), el('dd', { id: 'job-strain-measured', text: measuredText(job) })] : null,
        job.result && typeof job.result.relax_steps_mean === 'number'
          ? [el('dt', { text: 'relaxation' }), el('dd', { id: 'job-relaxation', text: relaxationText(job.result) })] : null,
        job.result && job.result.steps ? [el('dt', { text: 'steps' }), el('dd', { text: String(job.result.steps) })] : null,
        job.result && job.result.wall_seconds ? [el('dt', { text: 'wall time' }), el('dd', { text: `${num(job.result.wall_seconds, 3)} s` })] : null));
  }

  function renderTrace(job, rows) {
    if (rows.length === 0) {
      plotDiv = null;
      setChildren(plotHolder, el('div', { class: 'card' }, emptyState(
        job.status === 'queued' ? 'Queued: no trace yet.' : 'No series rows recorded for this job.')));
      return;
    }
    csvRows = rows;
    const t = traces(job, rows);
    if (plotDiv) {
      draw(plotDiv, t.traces, t.layout);
      return;
    }
    const card = plotCard({ id: 'trace', title: `Job ${id}: S and P vs strain`, traces: t.traces, layout: t.layout,
      csvRows: () => csvRows, tall: true,
      note: 'Shaded: transient, discarded. Dotted: running mean of the measured blocks. Band: reported mean ± error (time-correlation aware).' });
    setChildren(plotHolder, card);
    plotDiv = card.querySelector('[data-plot]');
  }

  async function refresh() {
    try {
      const job = await api.getJob(id);
      const rows = job.status === 'queued' ? [] : await api.getSeries(id);
      renderHead(job);
      renderTrace(job, rows);
      if (!specShown) {
        specCard.append(specList(job.spec));
        specShown = true;
      }
      ctx.clearError();
      return !kFinal.has(job.status);
    } catch (e) {
      ctx.showError(e);
      return true;
    }
  }

  return startPolling(refresh, kPollMs);
}

// Plot panels on top of Plotly: one titled card per plot with PNG/SVG export (Plotly.downloadImage)
// and a CSV of the exact points drawn, so a figure can always be traced back to numbers.
import { el, emptyState } from './dom.js';
import { toCsv, downloadText } from './csv.js';

const Plotly = window.Plotly;

export const palette = ['#1f5fbf', '#d1495b', '#2e933c', '#e08e0b', '#7a4fbf', '#0e9aa7', '#8c564b',
  '#e377c2', '#555555', '#bcbd22'];

const baseLayout = {
  margin: { l: 64, r: 16, t: 10, b: 48 },
  legend: { font: { size: 11 } },
  font: { size: 12 },
  paper_bgcolor: '#fff',
  plot_bgcolor: '#fff',
};

function slug(s) {
  return String(s).toLowerCase().replace(/[^a-z0-9]+/g, '-').replace(/^-|-$/g, '');
}

// A card holding one plot. `csvRows` (flat objects, or a function giving them) is what "CSV" downloads.
// Returns the card; the plot draws once the card is in the document (Plotly needs a size).
export function plotCard({ id, title, traces, layout, csvRows, note, tall = false }) {
  const plotDiv = el('div', { class: tall ? 'plot plot-tall' : 'plot', id: `plot-${id}`, 'data-plot': id });
  const name = slug(title);
  const buttons = [
    el('button', { type: 'button', 'data-export': `${id}-png`, onclick: () => Plotly.downloadImage(plotDiv, { format: 'png', filename: name, width: 1000, height: 600 }) }, 'PNG'),
    el('button', { type: 'button', 'data-export': `${id}-svg`, onclick: () => Plotly.downloadImage(plotDiv, { format: 'svg', filename: name, width: 1000, height: 600 }) }, 'SVG'),
    el('button', { type: 'button', 'data-csv': id, onclick: () => downloadText(`${name}.csv`, toCsv((typeof csvRows === 'function' ? csvRows() : csvRows) || []), 'text/csv') }, 'CSV'),
  ];
  const card = el('div', { class: 'card plot-card' },
    el('div', { class: 'plot-head' }, el('h3', { text: title }), ...buttons),
    plotDiv,
    note ? el('div', { class: 'muted' }, note) : null);
  queueMicrotask(() => draw(plotDiv, traces, layout));
  return card;
}

export function draw(plotDiv, traces, layout) {
  const merged = { ...baseLayout, ...layout };
  Plotly.react(plotDiv, traces, merged, { displaylogo: false, responsive: true,
    modeBarButtonsToRemove: ['lasso2d', 'select2d'] });
  // Tests and users can tell an empty plot from a drawn one by the points on it.
  const n = traces.filter((t) => !t.meta).reduce((s, t) => s + (t.x ? t.x.length : 0), 0);
  plotDiv.dataset.points = String(n);
  plotDiv.dataset.fitCurves = String(traces.filter((t) => t.meta === 'fit').length);
}

export function emptyCard(title, message, hint) {
  return el('div', { class: 'card plot-card' },
    el('div', { class: 'plot-head' }, el('h3', { text: title })),
    emptyState(message, hint));
}

// Data points with optional y error bars.
export function pointsTrace(name, x, y, yErr, color, extra = {}) {
  const t = { name, x, y, type: 'scatter', mode: 'markers', marker: { color, size: 7 }, ...extra };
  if (yErr) t.error_y = { type: 'data', array: yErr, visible: true, color, thickness: 1 };
  return t;
}

export function fitTrace(name, x, y, color = '#111', extra = {}) {
  return { name, x, y, type: 'scatter', mode: 'lines', line: { color, width: 2 }, meta: 'fit', ...extra };
}

// Small DOM and number-formatting helpers shared by the views (no framework, so escaping lives here).

export function esc(s) {
  return String(s ?? '').replace(/[&<>"']/g, (c) =>
    ({ '&': '&amp;', '<': '&lt;', '>': '&gt;', '"': '&quot;', "'": '&#39;' })[c]);
}

export function el(tag, attrs = {}, ...children) {
  const e = document.createElement(tag);
  for (const [k, v] of Object.entries(attrs)) {
    if (v === undefined || v === null || v === false) continue;
    if (k === 'class') e.className = v;
    else if (k === 'text') e.textContent = v;
    else if (k.startsWith('on')) e.addEventListener(k.slice(2), v);
    else e.setAttribute(k, v === true ? '' : v);
  }
  for (const c of children.flat()) {
    if (c === null || c === undefined || c === false) continue;
    e.append(c instanceof Node ? c : document.createTextNode(String(c)));
  }
  return e;
}

// Significant digits fit to the quantity: stresses span decades, so never fixed decimals.
// replaceChildren() would print null as the text "null": drop absent parts first.
export function setChildren(node, ...kids) {
  node.replaceChildren(...kids.flat().filter((k) => k !== null && k !== undefined && k !== false));
}

export function num(x, digits = 4) {
  if (x === null || x === undefined || x === '') return '–';
  const v = Number(x);
  if (!Number.isFinite(v)) return String(x);
  if (v === 0) return '0';
  const a = Math.abs(v);
  if (a >= 1e5 || a < 1e-3) return v.toExponential(digits - 1);
  return Number(v.toPrecision(digits)).toString();
}

export function pm(value, err, digits = 4) {
  if (value === undefined || value === null) return '–';
  if (err === undefined || err === null || !Number.isFinite(Number(err))) return num(value, digits);
  return `${num(value, digits)} ± ${num(err, 2)}`;
}

export function emptyState(message, hint) {
  return el('div', { class: 'empty' }, el('div', { text: message }),
    hint ? el('div', { class: 'muted', style: 'margin-top:6px' }, ...hint) : null);
}

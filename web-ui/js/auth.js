// The API token of a server started with --token-file (or --submit-token-file): entered once in
// the top bar, kept in sessionStorage (this tab, until it closes; never in localStorage or a
// cookie, so other sites cannot make the browser send it), and sent by api.js as
// Authorization: Bearer on every request. A 401 reply opens the entry.
const kKey = 'shearjam-token';

export function authToken() {
  try {
    return sessionStorage.getItem(kKey) || '';
  } catch {
    return '';  // storage disabled: no token
  }
}

export function authHeaders() {
  const t = authToken();
  return t ? { Authorization: `Bearer ${t}` } : {};
}

let entry = null;  // { form, input, state } once mounted

function showState() {
  if (!entry) return;
  const has = authToken() !== '';
  entry.state.textContent = has ? 'token set' : 'token';
  entry.state.dataset.token = has ? 'set' : 'none';
  entry.forget.hidden = !has;
}

function setToken(t) {
  try {
    if (t) sessionStorage.setItem(kKey, t);
    else sessionStorage.removeItem(kKey);
  } catch {
    // storage disabled: the token lasts until the page reloads at most
  }
  showState();
}

// Called by api.js when the server answered 401: the user needs to give (another) token.
export function noteUnauthorized() {
  if (!entry) return;
  entry.form.hidden = false;
  entry.input.focus();
}

// Adds the token button and its small form to `bar` (the page's top bar).
export function mountTokenEntry(bar) {
  const state = document.createElement('button');
  state.type = 'button';
  state.id = 'token-button';
  state.className = 'token-button';
  state.title = 'API token for servers started with --token-file (kept for this browser tab only)';
  const form = document.createElement('form');
  form.id = 'token-form';
  form.className = 'token-form';
  form.hidden = true;
  const input = document.createElement('input');
  input.type = 'password';
  input.id = 'token-input';
  input.autocomplete = 'off';
  input.placeholder = 'API token';
  const save = document.createElement('button');
  save.type = 'submit';
  save.id = 'token-save';
  save.textContent = 'use';
  const forget = document.createElement('button');
  forget.type = 'button';
  forget.id = 'token-forget';
  forget.textContent = 'forget';
  form.append(input, save, forget);
  bar.append(state, form);
  entry = { form, input, state, forget };
  state.addEventListener('click', () => {
    form.hidden = !form.hidden;
    if (!form.hidden) input.focus();
  });
  form.addEventListener('submit', (e) => {
    e.preventDefault();
    setToken(input.value.trim());
    input.value = '';
    form.hidden = true;
  });
  forget.addEventListener('click', () => {
    setToken('');
    form.hidden = true;
  });
  showState();
}

// token.js - asks for the API token when qcard answers 401 (started with
// --token-read, reads need a token too) or 403 (the read token on a write).
import { getToken, setToken } from './api.js';
import { h } from './dom.js';

let seq = 0;

// A short form: what happened, a password field and a button. onSet runs once
// the token is stored (every later request carries it).
export function tokenPrompt(message, onSet) {
  const id = `token-${++seq}`;
  const input = h('input', { id, type: 'password', autocomplete: 'off', 'data-testid': 'token-input',
    placeholder: 'Bearer token', value: getToken() });
  const form = h('form', { class: 'token-prompt', 'data-testid': 'token-prompt' },
    h('p', { class: 'token-message' }, message),
    h('div', { class: 'token-row' },
      h('label', { for: id, class: 'sr-only' }, 'API token'), input,
      h('button', { type: 'submit', class: 'small', 'data-testid': 'token-use' }, 'Use token')));
  form.addEventListener('submit', (ev) => {
    ev.preventDefault();
    setToken(input.value.trim());
    onSet?.();
  });
  return form;
}

export function tokenMessage(e) {
  return e.status === 403
    ? 'This token may only read (qcard --token-read); writes need the write token.'
    : getToken()
      ? 'qcard refused the API token: enter the right one.'
      : 'This qcard needs an API token (it runs with --token-read): enter it to see the jobs.';
}

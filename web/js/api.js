// api.js - the page's only way to the daemon: fetch() on /api/v1, JSON in and
// out, problem+json errors turned into ApiError (status, problem, errors).

const BASE = '/api/v1';
const TOKEN_KEY = 'qcar.token';

export class ApiError extends Error {
  constructor(status, problem, fallback) {
    const p = problem && typeof problem === 'object' ? problem : null;
    super(p ? [p.title, p.detail].filter(Boolean).join(': ') || `HTTP ${status}` : fallback || `HTTP ${status}`);
    this.status = status;
    this.problem = p;
    this.errors = Array.isArray(p?.errors) ? p.errors : [];
  }
}

// The Bearer token, for a qcard started with --token (POST and DELETE need it).
export function getToken() {
  try { return localStorage.getItem(TOKEN_KEY) || ''; } catch { return ''; }
}
export function setToken(t) {
  try {
    if (t) localStorage.setItem(TOKEN_KEY, t);
    else localStorage.removeItem(TOKEN_KEY);
  } catch { /* storage disabled: the token lives for this page only */ }
}

async function request(method, path, body) {
  const headers = { Accept: 'application/json, application/problem+json' };
  const init = { method, headers, cache: 'no-store' };
  if (body !== undefined) {
    headers['Content-Type'] = 'application/json';
    init.body = JSON.stringify(body);
  }
  const token = getToken();
  if (token && method !== 'GET') headers.Authorization = `Bearer ${token}`;
  let res;
  try {
    res = await fetch(BASE + path, init);
  } catch (e) {
    throw new ApiError(0, null, `qcard does not answer (${e.message})`);
  }
  const text = await res.text();
  let data = null;
  if (text) {
    try { data = JSON.parse(text); } catch { data = text; }
  }
  if (!res.ok) throw new ApiError(res.status, data, typeof data === 'string' ? data.slice(0, 200) : '');
  return data;
}

const enc = encodeURIComponent;

export const api = {
  listJobs(params = {}) {
    const q = new URLSearchParams();
    for (const [k, v] of Object.entries(params)) if (v !== undefined && v !== '') q.set(k, String(v));
    const qs = q.toString();
    return request('GET', '/jobs' + (qs ? `?${qs}` : ''));
  },
  getJob: (id) => request('GET', `/jobs/${enc(id)}`),
  submit: (doc) => request('POST', '/jobs', doc),
  cancel: (id) => request('POST', `/jobs/${enc(id)}/cancel`),
  remove: (id) => request('DELETE', `/jobs/${enc(id)}`),
  result: (id) => request('GET', `/jobs/${enc(id)}/result`),
  jobSchema: () => request('GET', '/schema/job'),
  resultUrl: (id) => `${BASE}/jobs/${enc(id)}/result`,
};

export const TERMINAL = new Set(['succeeded', 'failed', 'cancelled']);

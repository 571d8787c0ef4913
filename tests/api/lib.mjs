// lib.mjs - helpers of the API tests: start the real qcard on a free loopback
// port with a temporary database, talk to it with fetch (or raw sockets for
// requests fetch would normalise), and validate every response against
// schema/openapi.yaml and the JSON Schemas it references (ajv, draft 2020-12).
import { execFileSync, spawn } from 'node:child_process';
import fs from 'node:fs';
import net from 'node:net';
import os from 'node:os';
import path from 'node:path';
import assert from 'node:assert/strict';
import Ajv2020 from 'ajv/dist/2020.js';
import addFormats from 'ajv-formats';
import YAML from 'yaml';

export const ROOT = process.env.QCAR_ROOT ?? path.resolve(import.meta.dirname, '../..');
export const QCARD = process.env.QCARD_BIN ?? path.join(ROOT, 'build/qcard');
const SCHEMA_DIR = path.join(ROOT, 'schema');

// ---- contracts ------------------------------------------------------------

const openapiText = fs.readFileSync(path.join(SCHEMA_DIR, 'openapi.yaml'), 'utf8');
export const openapi = YAML.parse(openapiText);
export const jobSchema = JSON.parse(fs.readFileSync(path.join(SCHEMA_DIR, 'job.schema.json'), 'utf8'));
export const resultSchema = JSON.parse(fs.readFileSync(path.join(SCHEMA_DIR, 'result.schema.json'), 'utf8'));
export const studySchema = JSON.parse(fs.readFileSync(path.join(SCHEMA_DIR, 'study.schema.json'), 'utf8'));
const OPENAPI_ID = 'https://qcar.invalid/openapi.yaml';

// Relative references of openapi.yaml ('job.schema.json', 'result.schema.json#/...'),
// which resolve from the file in schema/ and from its URL /api/v1/openapi.yaml, and its local
// '#/components/...' references, rewritten to absolute ids ajv knows.
function absolutise(node) {
  if (Array.isArray(node)) return node.map(absolutise);
  if (node && typeof node === 'object') {
    const out = {};
    for (const [k, v] of Object.entries(node)) {
      if (k === '$ref' && typeof v === 'string') {
        if (v === 'job.schema.json') out[k] = jobSchema.$id;
        else if (v === 'study.schema.json') out[k] = studySchema.$id;
        else if (v.startsWith('result.schema.json')) out[k] = resultSchema.$id + v.slice('result.schema.json'.length);
        else if (v.startsWith('#/')) out[k] = OPENAPI_ID + v;
        else out[k] = v;
      } else out[k] = absolutise(v);
    }
    return out;
  }
  return node;
}
const doc = absolutise(openapi);

const ajv = new Ajv2020({ strict: false, allErrors: true });
addFormats(ajv);
ajv.addSchema(jobSchema);
ajv.addSchema(resultSchema);
ajv.addSchema(studySchema);
ajv.addSchema({ $id: OPENAPI_ID, components: doc.components });
const compiled = new Map();
function validator(schema, key) {
  if (!compiled.has(key)) compiled.set(key, ajv.compile(schema));
  return compiled.get(key);
}

// Operation templates, for matching a concrete path.
const templates = Object.keys(openapi.paths).map((t) => ({
  t,
  re: new RegExp('^' + t.replace(/\{[^}]+\}/g, t === '/{path}' ? '.*' : '[^/]+') + '$'),
}));
export function templateOf(p) {
  const bare = p.split('?')[0];
  for (const { t, re } of templates) if (t !== '/{path}' && re.test(bare)) return t;
  return '/{path}';
}

function deref(obj) {
  while (obj && obj.$ref) {
    const parts = obj.$ref.replace(OPENAPI_ID + '#/', '').split('/');
    obj = parts.reduce((o, k) => o[k], doc);
  }
  return obj;
}

// (method, template, status) seen by the tests, for the coverage check.
export const seen = new Set();

// Significant digits of a JSON number's text (sign, point, exponent and
// leading/trailing zeros aside).
function sigDigits(t) {
  const m = t.replace(/^-/, '').split(/[eE]/)[0].replace('.', '').replace(/^0+/, '').replace(/0+$/, '');
  return m.length;
}

// Every real in a JSON text is written with its shortest round-trip digits
// (the one JSON writer, server/sys/jsonw.c): no 0.29999999999999999 for 0.3.
// JavaScript's Number -> String is the shortest round-trip text, so compare
// digit counts. Strings are skipped.
export function assertShortestReals(text, where) {
  const re = /"(?:[^"\\]|\\.)*"|-?\d+(?:\.\d+)?(?:[eE][+-]?\d+)?/g;
  for (const m of text.matchAll(re)) {
    const t = m[0];
    if (t[0] === '"' || !/[.eE]/.test(t)) continue;
    const shortest = String(Number(t));
    assert.ok(sigDigits(t) <= sigDigits(shortest), `${where}: real ${t} is longer than ${shortest}`);
  }
}

// Check one response against the OpenAPI document; returns the parsed body.
export function checkResponse(method, p, status, contentType, text) {
  const t = templateOf(p);
  const m = method.toLowerCase() === 'head' ? 'get' : method.toLowerCase();
  const op = doc.paths[t]?.[m];
  const where = `${method} ${p} -> ${status}`;
  if (!op) {
    // A method the path does not have: must be a documented 405/404 problem.
    assert.ok(status === 405 || status === 404, `${where}: undocumented method answered ${status}`);
    seen.add(`${m} ${t} ${status}`);
    const body = JSON.parse(text);
    assert.ok(contentType.startsWith('application/problem+json'), `${where}: ${contentType}`);
    const v = validator({ $ref: OPENAPI_ID + '#/components/schemas/Problem' }, 'Problem');
    assert.ok(v(body), `${where}: ${ajv.errorsText(v.errors)}`);
    assert.equal(body.status, status);
    return body;
  }
  seen.add(`${m} ${t} ${status}`);
  let resp = op.responses[String(status)];
  if (!resp && status === 405) resp = doc.components.responses.MethodNotAllowed;
  assert.ok(resp, `${where}: status not documented for ${m} ${t}`);
  resp = deref(resp);
  if (!resp.content) {
    assert.equal(text, '', `${where}: documented without a body`);
    return null;
  }
  if (method === 'HEAD') return null;
  const ct = contentType.split(';')[0].trim();
  const media = resp.content[ct] ?? resp.content['*/*'];
  assert.ok(media, `${where}: content type ${ct} not documented (${Object.keys(resp.content)})`);
  if (ct.endsWith('json')) {
    const body = JSON.parse(text);
    assertShortestReals(text, where);
    if (media.schema) {
      const v = validator(media.schema, `${m} ${t} ${status} ${ct}`);
      assert.ok(v(body), `${where}: ${ajv.errorsText(v.errors)}\n${text.slice(0, 2000)}`);
    }
    if (ct === 'application/problem+json') assert.equal(body.status, status, `${where}: problem.status`);
    return body;
  }
  return text;
}

// ---- the daemon -------------------------------------------------------------

const made = [];
export function tmpdir(tag) {
  const d = fs.mkdtempSync(path.join(os.tmpdir(), `qcar-api-${tag}-`));
  made.push(d);
  return d;
}
// Temporary folders go when the run ends (QCAR_API_KEEP=1 keeps them).
process.on('exit', () => {
  if (process.env.QCAR_API_KEEP) return;
  for (const d of made) fs.rmSync(d, { recursive: true, force: true });
});

// QCAR_API_DB_URL=postgresql://... runs every daemon on PostgreSQL instead of
// a temporary SQLite file: each daemon started without opts.db gets a fresh
// database, created (createdb) next to the one the URL names.
export const PG_URL = process.env.QCAR_API_DB_URL ?? '';
let pgDatabases = 0;
export function freshDb(dir) {
  if (!PG_URL) return path.join(dir, 'qcar.db');
  const name = `qcar_t${process.pid}_${++pgDatabases}`;
  execFileSync(process.env.QCAR_CREATEDB ?? 'createdb', [`--maintenance-db=${PG_URL}`, name]);
  const u = new URL(PG_URL);
  u.pathname = '/' + name;
  return u.toString();
}

// Start qcard; resolves once it printed its address. opts: db, args, env, web
// (null: no --web), cwd, builtinContracts (no --schema-dir: the copies built
// into the binary).
export function startDaemon(opts = {}) {
  const dir = opts.dir ?? tmpdir('d');
  const db = opts.db ?? freshDb(dir);
  const args = ['--listen', '127.0.0.1:0', '--db', db,
    ...(opts.builtinContracts ? [] : ['--schema-dir', SCHEMA_DIR]),
    ...(opts.web === null ? [] : ['--web', opts.web ?? path.join(ROOT, 'web')]), '--log-level', opts.logLevel ?? 'info',
    ...(opts.args ?? [])];
  const proc = spawn(QCARD, args, {
    cwd: opts.cwd, env: { ...process.env, ...(opts.env ?? {}) }, stdio: ['ignore', 'pipe', 'pipe'],
  });
  let stderr = '';
  proc.stderr.on('data', (d) => { stderr += d; });
  const exited = new Promise((res) => proc.on('exit', (code, sig) => res({ code, sig })));
  return new Promise((resolve, reject) => {
    let out = '';
    const timer = setTimeout(() => reject(new Error(`qcard did not start:\n${stderr}`)), 10000);
    proc.stdout.on('data', (d) => {
      out += d;
      const m = out.match(/listening on (http:\/\/[^\s]+)/);
      if (m) {
        clearTimeout(timer);
        const base = m[1];
        const u = new URL(base);
        resolve({
          base, port: Number(u.port), host: u.hostname, db, dir, proc, exited,
          get stderr() { return stderr; },
          async stop(signal = 'SIGTERM') {
            if (proc.exitCode === null && proc.signalCode === null) proc.kill(signal);
            return exited;
          },
        });
      }
    });
    proc.on('exit', (code) => { clearTimeout(timer); reject(new Error(`qcard exited ${code}:\n${stderr}`)); });
  });
}

// ---- requests ---------------------------------------------------------------

export function client(d, defaults = {}) {
  async function call(method, p, { json, body, headers = {}, validate = true } = {}) {
    const h = { ...(defaults.headers ?? {}), ...headers };
    let b = body;
    if (json !== undefined) {
      b = JSON.stringify(json);
      h['content-type'] ??= 'application/json';
    }
    const init = { method, headers: h, body: b };
    if (b && typeof b === 'object' && typeof b.getReader === 'function') init.duplex = 'half';
    const r = await fetch(d.base + p, init);
    const text = method === 'HEAD' ? '' : await r.text();
    const ct = r.headers.get('content-type') ?? '';
    const out = { status: r.status, headers: r.headers, text, body: null };
    if (validate) out.body = checkResponse(method, p, r.status, ct, text);
    else if (ct.includes('json') && text) out.body = JSON.parse(text);
    return out;
  }
  return {
    get: (p, o) => call('GET', p, o),
    head: (p, o) => call('HEAD', p, o),
    post: (p, o) => call('POST', p, o),
    del: (p, o) => call('DELETE', p, o),
    call,
  };
}

// A raw HTTP/1.1 request (for paths fetch would normalise, or odd framing).
export function raw(d, text) {
  return new Promise((resolve, reject) => {
    const s = net.connect(d.port, d.host, () => s.write(text));
    let data = '';
    s.setTimeout(5000, () => { s.destroy(); reject(new Error('raw request timed out')); });
    s.on('data', (c) => { data += c; });
    s.on('end', () => resolve(parseRaw(data)));
    s.on('error', reject);
  });
}

function parseRaw(data) {
  const i = data.indexOf('\r\n\r\n');
  const head = data.slice(0, i).split('\r\n');
  const status = Number(head[0].split(' ')[1]);
  const headers = {};
  for (const l of head.slice(1)) {
    const k = l.indexOf(':');
    headers[l.slice(0, k).toLowerCase()] = l.slice(k + 1).trim();
  }
  return { status, headers, body: data.slice(i + 4) };
}

export const sleep = (ms) => new Promise((r) => setTimeout(r, ms));

// Poll GET /api/v1/jobs/{id} until pred(job) holds (or time out).
export async function waitFor(c, id, pred, timeoutMs = 60000, everyMs = 50) {
  const t0 = Date.now();
  let last;
  while (Date.now() - t0 < timeoutMs) {
    last = (await c.get(`/api/v1/jobs/${id}`)).body;
    if (pred(last)) return last;
    await sleep(everyMs);
  }
  throw new Error(`job ${id}: condition not reached in ${timeoutMs} ms; last ${JSON.stringify(last?.status)} ${JSON.stringify(last?.progress)}`);
}

export const terminal = (j) => ['succeeded', 'failed', 'cancelled'].includes(j.status);

// The result document without the fields allowed to differ between runs
// (cost.wall_seconds and cost.threads).
export function withoutCost(r) {
  const c = structuredClone(r);
  if (c.cost) {
    delete c.cost.wall_seconds;
    delete c.cost.threads;
  }
  return c;
}

// Each [job, path, rule] is refused: a 400 problem+json with an error at
// path whose message matches rule (the tests of the job fields' rules).
export async function expectRefusals(c, cases) {
  for (const [job, path, rule] of cases) {
    const r = await c.post('/api/v1/jobs', { json: job });
    assert.equal(r.status, 400, JSON.stringify(job));
    assert.match(r.headers.get('content-type'), /problem\+json/);
    const e = r.body.errors.find((x) => x.path === path);
    assert.ok(e, `${JSON.stringify(job)}: ${JSON.stringify(r.body.errors)}`);
    assert.match(e.message, rule);
  }
}

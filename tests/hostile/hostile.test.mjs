// hostile.test.mjs - the catalogue of hostile requests (tests/hostile/cases/
// NNN-name.json) against the real daemon, over raw sockets so that every
// byte is the case's own. After each case GET /api/v1/health must answer 200,
// and at the end a small job must still run to success and the daemon must
// stop cleanly (exit 0: under ASan that also means no leak).
//
// A case file:
//   what          one line: what the request does
//   method, path  path is a string or a list of parts, where a part is a
//                 string or {"repeat": TEXT, "times": N}
//   headers       {name: value} (values may be part lists too); Host and
//                 Connection: close are added unless given (no_host: omit Host)
//   body | body_hex | body_repeat {prefix, text, times, suffix}
//   chunked       send the body with Transfer-Encoding: chunked framing
//   no_content_length   do not add Content-Length
//   raw           the exact bytes to send (method RAW, STALL, HALFCLOSE,
//                 PIPELINE); STALL keeps the socket open and expects the
//                 daemon to close it within within_s; HALFCLOSE shuts the
//                 write side after sending; PIPELINE sends raw `times` times
//                 on one connection; MANY opens `count` idle connections
//   expect        an exact status, "4xx", "2xx", "closed" (no answer, the
//                 daemon closes) or "4xx-or-closed"
//   problem       true: the answer must be application/problem+json with a
//                 matching status member
//   note          why a case is answered the way it is (e.g. by libmicrohttpd)
//
// Run with tests/hostile/run.sh [build/qcard]. QCARD_BIN and QCAR_ROOT as
// for the API tests.
import { describe, it, before, after } from 'node:test';
import assert from 'node:assert/strict';
import fs from 'node:fs';
import net from 'node:net';
import path from 'node:path';
import { startDaemon, client, waitFor, terminal, tmpdir, sleep } from '../api/lib.mjs';

const here = import.meta.dirname;
const IDLE_TIMEOUT_S = 3;
const files = fs.readdirSync(path.join(here, 'cases')).filter((f) => f.endsWith('.json')).sort();

function text(v) {
  if (typeof v === 'string') return v;
  return v.map((p) => (typeof p === 'string' ? p : p.repeat.repeat(p.times))).join('');
}

function bodyOf(k) {
  if (k.body_hex !== undefined) return Buffer.from(k.body_hex, 'hex');
  if (k.body_repeat) {
    const r = k.body_repeat;
    return Buffer.from(r.prefix + r.text.repeat(r.times) + r.suffix, 'utf8');
  }
  if (k.body !== undefined) return Buffer.from(k.body, 'utf8');
  return null;
}

function chunk(body) {
  const parts = [];
  for (let i = 0; i < body.length; i += 65536) {
    const c = body.subarray(i, i + 65536);
    parts.push(Buffer.from(c.length.toString(16) + '\r\n'), c, Buffer.from('\r\n'));
  }
  parts.push(Buffer.from('0\r\n\r\n'));
  return Buffer.concat(parts);
}

function requestBytes(k) {
  if (k.raw !== undefined) return Buffer.from(k.raw, 'latin1');
  const h = {};
  for (const [n, v] of Object.entries(k.headers ?? {})) h[n] = text(v);
  const has = (n) => Object.keys(h).some((x) => x.toLowerCase() === n);
  let body = bodyOf(k);
  if (!k.no_host && !has('host')) h.Host = '127.0.0.1';
  if (!has('connection')) h.Connection = 'close';
  if (body && k.chunked) body = chunk(body);
  else if (body && !k.no_content_length && !has('content-length')) h['Content-Length'] = String(body.length);
  let head = `${k.method} ${text(k.path)} HTTP/1.1\r\n`;
  for (const [n, v] of Object.entries(h)) head += `${n}: ${v}\r\n`;
  return Buffer.concat([Buffer.from(head + '\r\n', 'latin1'), body ?? Buffer.alloc(0)]);
}

// Send bytes, collect everything until the daemon closes (or timeoutMs).
// Write errors (the daemon answering 413 and closing mid-upload) are fine.
function exchange(port, bytes, { timeoutMs = 10000, halfClose = false } = {}) {
  return new Promise((resolve) => {
    const t0 = Date.now();
    const chunks = [];
    let done = false;
    const s = net.connect(port, '127.0.0.1', () => {
      s.write(bytes, () => { if (halfClose) s.end(); });
    });
    const finish = (how) => {
      if (done) return;
      done = true;
      clearTimeout(timer);
      s.destroy();
      resolve({ data: Buffer.concat(chunks), how, ms: Date.now() - t0 });
    };
    const timer = setTimeout(() => finish('timeout'), timeoutMs);
    s.on('data', (c) => chunks.push(c));
    s.on('end', () => finish('closed'));
    s.on('close', () => finish('closed'));
    s.on('error', () => finish('closed'));
  });
}

function parse(buf) {
  const s = buf.toString('latin1');
  const i = s.indexOf('\r\n\r\n');
  if (!s.startsWith('HTTP/') || i < 0) return null;
  const head = s.slice(0, i).split('\r\n');
  const status = Number(head[0].split(' ')[1]);
  const headers = {};
  for (const l of head.slice(1)) {
    const k = l.indexOf(':');
    headers[l.slice(0, k).toLowerCase()] = l.slice(k + 1).trim();
  }
  let body = buf.subarray(Buffer.byteLength(s.slice(0, i + 4), 'latin1'));
  if (headers['content-length'] !== undefined) body = body.subarray(0, Number(headers['content-length']));
  return { status, headers, body: body.toString('utf8') };
}

// GET /api/v1/health on a fresh connection (fetch would reuse a pooled
// keep-alive socket, which the short idle timeout may just have closed).
async function health(port) {
  const r = await exchange(port, Buffer.from('GET /api/v1/health HTTP/1.1\r\nHost: 127.0.0.1\r\nConnection: close\r\n\r\n'));
  const p = parse(r.data);
  return p ? p.status : 0;
}

// fetch, retried once when a pooled connection was closed under it.
async function retry(f) {
  try {
    return await f();
  } catch (e) {
    if (e?.cause?.code !== 'UND_ERR_SOCKET') throw e;
    return f();
  }
}

function checkStatus(k, status, where) {
  const e = k.expect;
  if (typeof e === 'number') assert.equal(status, e, where);
  else if (e === '4xx' || e === '4xx-or-closed') assert.ok(status >= 400 && status < 500, `${where}: ${status}`);
  else if (e === '2xx') assert.ok(status >= 200 && status < 300, `${where}: ${status}`);
  else assert.fail(`${where}: expected ${e}, got an answer ${status}`);
}

function checkProblem(r, where) {
  assert.match(r.headers['content-type'] ?? '', /^application\/problem\+json/, `${where}: content type`);
  const p = JSON.parse(r.body);
  assert.equal(p.status, r.status, `${where}: problem.status`);
  assert.equal(typeof p.type, 'string', where);
  assert.equal(typeof p.title, 'string', where);
  if (p.errors) for (const e of p.errors) assert.ok(typeof e.path === 'string' && typeof e.message === 'string', where);
  return p;
}

describe('hostile requests', () => {
  let d, c, web;
  const summary = [];
  before(async () => {
    const root = tmpdir('hostile');
    web = path.join(root, 'web');
    fs.mkdirSync(web);
    fs.writeFileSync(path.join(web, 'index.html'), '<!doctype html><title>qcar</title>');
    fs.mkdirSync(path.join(web, '.git'));
    fs.writeFileSync(path.join(web, '.git', 'config'), 'SECRET-CONTENT');
    d = await startDaemon({ web, args: ['--workers', '1', '--threads', '2', '--idle-timeout', String(IDLE_TIMEOUT_S)] });
    c = client(d);
  });
  after(async () => {
    const e = await d.stop();
    const bad = d.stderr.split('\n').filter((l) => /runtime error|AddressSanitizer|LeakSanitizer| error /.test(l));
    console.log(summary.join('\n'));
    assert.equal(e.code, 0, d.stderr.slice(-4000));
    assert.deepEqual(bad, [], 'the daemon logged no error');
  });

  it(`the catalogue has at least 40 cases (${files.length})`, () => assert.ok(files.length >= 40));

  for (const f of files) {
    const k = JSON.parse(fs.readFileSync(path.join(here, 'cases', f), 'utf8'));
    it(`${f}: ${k.what}`, async () => {
      const where = f;
      const bytes = requestBytes(k);
      let outcome;
      if (k.method === 'STALL') {
        const r = await exchange(d.port, bytes, { timeoutMs: (k.within_s ?? 6) * 1000 });
        assert.equal(r.how, 'closed', `${where}: the daemon did not close a stalled connection within ${k.within_s} s`);
        assert.ok(r.ms >= (IDLE_TIMEOUT_S - 1) * 1000, `${where}: closed too early (${r.ms} ms)`);
        const p = parse(r.data);
        assert.ok(!p || (p.status >= 400 && p.status < 500), `${where}: answered ${p?.status}`);
        outcome = `closed after ${r.ms} ms`;
      } else if (k.method === 'MANY') {
        const socks = await Promise.all(Array.from({ length: k.count }, () => new Promise((res) => {
          const s = net.connect(d.port, '127.0.0.1', () => res(s));
          s.on('error', () => {});
        })));
        const closed = socks.map((s) => new Promise((res) => s.on('close', res)));
        assert.equal(await health(d.port), 200, `${where}: health while ${k.count} connections idle`);
        const t0 = Date.now();
        const all = await Promise.race([Promise.all(closed).then(() => true), sleep((k.within_s ?? 6) * 1000).then(() => false)]);
        for (const s of socks) s.destroy();
        assert.ok(all, `${where}: idle connections not closed within ${k.within_s} s`);
        outcome = `${k.count} idle closed after ${Date.now() - t0} ms`;
      } else if (k.method === 'PIPELINE') {
        const one = bytes.toString('latin1');
        const all = one.repeat(k.times - 1) + one.replace('\r\n\r\n', '\r\nConnection: close\r\n\r\n');
        const r = await exchange(d.port, Buffer.from(all, 'latin1'), { timeoutMs: 10000 });
        const statuses = [...r.data.toString('latin1').matchAll(/HTTP\/1\.1 (\d{3}) /g)].map((m) => Number(m[1]));
        assert.equal(statuses.length, k.times, `${where}: ${statuses.length} answers of ${k.times}`);
        assert.ok(statuses.every((s) => s === 200), `${where}: ${statuses}`);
        outcome = `${statuses.length} x 200`;
      } else {
        const r = await exchange(d.port, bytes, { halfClose: k.method === 'HALFCLOSE' });
        const p = parse(r.data);
        if (!p) {
          assert.ok(k.expect === 'closed' || k.expect === '4xx-or-closed', `${where}: no answer (${r.how})`);
          outcome = 'closed, no answer';
        } else {
          checkStatus(k, p.status, where);
          assert.ok(p.status < 500, `${where}: a server error ${p.status}`);
          if (k.problem) {
            const pb = checkProblem(p, where);
            outcome = `${p.status} ${pb.type.replace(/^.*:/, '')}`;
          } else {
            outcome = `${p.status} ${(p.headers['content-type'] ?? 'no body').split(';')[0]}`;
          }
          assert.ok(!p.body.includes('SECRET-CONTENT') && !p.body.includes('root:x:0:0'), `${where}: leaked a file`);
        }
      }
      assert.equal(await health(d.port), 200, `${where}: the daemon is not healthy afterwards`);
      summary.push(`  ${f.padEnd(42)} ${outcome}`);
    });
  }

  it('a normal small job still runs afterwards', async () => {
    const r = await retry(() => c.post('/api/v1/jobs', { json: { problem: 'zdt1', robust: { budget: 4000 } } }));
    assert.equal(r.status, 202);
    const done = await waitFor(c, r.body.id, terminal, 60000);
    assert.equal(done.status, 'succeeded', JSON.stringify(done.error));
    const res = await retry(() => c.get(`/api/v1/jobs/${r.body.id}/result`));
    assert.equal(res.status, 200);
    // Nothing a hostile request sent was stored as a job.
    const list = await retry(() => c.get('/api/v1/jobs?limit=500'));
    assert.equal(list.body.items.length, 1, JSON.stringify(list.body.items.map((j) => j.name)));
  });
});

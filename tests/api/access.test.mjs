// access.test.mjs - who may do what: --token guards every write (submit,
// cancel, delete, evaluate), --token-read also guards reads (all but health
// and the published contracts), and qcard listens on loopback by default and
// says so. Run with tests/api/run.sh [build/qcard].
import { describe, it } from 'node:test';
import assert from 'node:assert/strict';
import { spawnSync } from 'node:child_process';
import { startDaemon, client, waitFor, terminal, QCARD } from './lib.mjs';

const W = 'write-token-0123456789';
const R = 'read-token-abcdef';
const ID = '0'.repeat(32);
const ZDT = { problem: 'zdt1', robust: { budget: 4000 } };
const bearer = (t) => ({ authorization: `Bearer ${t}` });

// Tokens that must not pass for W: absent, other schemes, near misses.
const WRONG = [
  {}, { authorization: W }, { authorization: `Basic ${W}` }, bearer(''), bearer(W.slice(0, -1)),
  bearer(W + 'x'), bearer(W.toUpperCase()), bearer(R + W), bearer('x'.repeat(4000)),
];

// stderr arrives on its own pipe, after the "listening" line on stdout.
async function stderrMatches(d, re) {
  for (let i = 0; i < 100 && !re.test(d.stderr); i++) await new Promise((r) => setTimeout(r, 20));
  assert.match(d.stderr, re);
}

function isProblem(r, status) {
  assert.equal(r.status, status, r.text);
  assert.match(r.headers.get('content-type'), /^application\/problem\+json/);
  assert.equal(JSON.parse(r.text).status, status);
}

describe('access control', () => {
  it('--token: each write needs the Bearer token; near misses are refused; reads stay open', async () => {
    const d = await startDaemon({ args: ['--token', W] });
    try {
      const c = client(d);
      const writes = [
        ['POST', '/api/v1/jobs', ZDT], ['POST', `/api/v1/jobs/${ID}/cancel`], ['DELETE', `/api/v1/jobs/${ID}`],
        ['POST', '/api/v1/evaluate', { mc: 0, taylor: false, job: { road: { duration: 0.5 } } }],
      ];
      for (const [m, p, json] of writes) {
        for (const h of WRONG) {
          const r = await c.call(m, p, { json, headers: h });
          isProblem(r, 401);
          assert.match(r.headers.get('www-authenticate'), /^Bearer realm="qcard"/, `${m} ${p}`);
        }
      }
      const ok = await c.post('/api/v1/jobs', { json: ZDT, headers: bearer(W) });
      assert.equal(ok.status, 202);
      assert.equal((await c.post(`/api/v1/jobs/${ID}/cancel`, { headers: bearer(W) })).status, 404);
      assert.equal((await c.del(`/api/v1/jobs/${ID}`, { headers: bearer(W) })).status, 404);
      const ev = await c.post('/api/v1/evaluate', { json: { mc: 0, taylor: false, job: { road: { duration: 0.5 } } }, headers: bearer(W) });
      assert.equal(ev.status, 200, ev.text);
      // Reads need nothing.
      const done = await waitFor(c, ok.body.id, terminal);
      assert.equal(done.status, 'succeeded');
      for (const p of ['/api/v1/jobs', `/api/v1/jobs/${ok.body.id}/result`, '/api/v1/health', '/metrics'])
        assert.equal((await c.get(p)).status, 200, p);
      await stderrMatches(d, /token required for writes/);
      assert.ok(!d.stderr.includes(W), 'the token is never logged');
    } finally {
      assert.equal((await d.stop()).code, 0, d.stderr);
    }
  });

  it('--token-read: reads need a token too (the read or the write one); the read token cannot write (403)', async () => {
    const d = await startDaemon({ args: ['--token', W, '--token-read', R] });
    try {
      const c = client(d);
      const sub = await c.post('/api/v1/jobs', { json: ZDT, headers: bearer(W) });
      assert.equal(sub.status, 202);
      const id = sub.body.id;
      const reads = ['/api/v1/jobs', `/api/v1/jobs/${id}`, `/api/v1/jobs/${id}/result`, `/api/v1/jobs/${id}/pareto`,
        `/api/v1/jobs/${id}/statistics`, `/api/v1/jobs/${id}/histograms`, '/metrics'];
      for (const p of reads) {
        for (const h of [{}, bearer('nope'), { authorization: `Basic ${R}` }, bearer(R + 'x')]) {
          const r = await c.get(p, { headers: h, validate: false });
          isProblem(r, 401);
        }
        assert.equal((await c.head(p, { validate: false })).status, 401, `HEAD ${p}`);
      }
      const done = await (async () => {
        for (let i = 0; i < 600; i++) {
          const r = await c.get(`/api/v1/jobs/${id}`, { headers: bearer(R) });
          if (terminal(r.body)) return r.body;
          await new Promise((res) => setTimeout(res, 50));
        }
        throw new Error('job did not finish');
      })();
      assert.equal(done.status, 'succeeded');
      for (const p of reads) {
        assert.equal((await c.get(p, { headers: bearer(R), validate: p !== '/metrics' })).status, 200, `${p} with the read token`);
        assert.equal((await c.get(p, { headers: bearer(W), validate: p !== '/metrics' })).status, 200, `${p} with the write token`);
      }
      // Liveness and the contracts stay open.
      for (const p of ['/api/v1/health', '/api/v1/openapi.yaml', '/api/v1/schema/job', '/api/v1/schema/result'])
        assert.equal((await c.get(p)).status, 200, p);
      // The read token on a write: 403 (a valid token without the right).
      const f = await c.post('/api/v1/jobs', { json: ZDT, headers: bearer(R), validate: false });
      isProblem(f, 403);
      const g = await c.del(`/api/v1/jobs/${id}`, { headers: bearer(R), validate: false });
      isProblem(g, 403);
      assert.equal((await c.del(`/api/v1/jobs/${id}`, { headers: bearer(W) })).status, 204);
      await stderrMatches(d, /token required for writes and reads/);
    } finally {
      assert.equal((await d.stop()).code, 0, d.stderr);
    }
  });

  it('--token-read without --token is refused at start', () => {
    const r = spawnSync(QCARD, ['--listen', '127.0.0.1:0', '--db', '/nonexistent/x.db', '--token-read', R], { encoding: 'utf8' });
    assert.equal(r.status, 2);
    assert.match(r.stderr, /--token-read needs --token/);
  });

  it('listens on loopback by default, and says so', async () => {
    const help = spawnSync(QCARD, ['--help'], { encoding: 'utf8' });
    assert.match(help.stdout, /default 127\.0\.0\.1:8080/);
    assert.match(help.stdout, /--token-read/);
    const d = await startDaemon();
    try {
      assert.equal(d.host, '127.0.0.1');
      await stderrMatches(d, /listening on loopback only/);
    } finally {
      assert.equal((await d.stop()).code, 0);
    }
    // A non-loopback address is allowed, with a warning (no request is sent to it).
    const e = await startDaemon({ args: ['--listen', '0.0.0.0:0'] });
    try {
      await stderrMatches(e, /warn.*reachable from other hosts, and without --token anyone there can submit jobs/);
    } finally {
      assert.equal((await e.stop()).code, 0);
    }
  });
});


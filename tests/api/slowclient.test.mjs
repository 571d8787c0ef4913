// slowclient.test.mjs - issue 16, items 2 and 7 (one warning per refused
// connection): clients that send their request slowly must not lock
// everyone out.
//
// libmicrohttpd's timeout is an idle timeout that every byte restarts, so 64
// connections that trickle one header byte just under it held all 64
// per-address slots for ever, and health probes from that address (behind a
// proxy or Docker's bridge: everybody) were refused. qcard now bounds the
// time from a request's first byte to the end of its headers
// (--header-timeout) and from there to the end of its body
// (--body-timeout), leaves idle keep-alive connections to the idle timeout,
// and serves health and metrics on a listener of their own
// (--health-listen) whose slots the main listener's clients cannot take.
// The settings go in as QCARD_* variables, which a qcard that does not know
// them ignores (so this test fails on such a qcard instead of refusing to
// start it). Raw sockets on 127.0.0.1. About 12 s.
// Run with tests/api/run.sh [build/qcard].
import { describe, it } from 'node:test';
import assert from 'node:assert/strict';
import net from 'node:net';
import { startDaemon, sleep, PG_URL } from './lib.mjs';

function freePort() {
  return new Promise((resolve) => {
    const s = net.createServer();
    s.listen(0, '127.0.0.1', () => {
      const { port } = s.address();
      s.close(() => resolve(port));
    });
  });
}

// A socket that records when the server closed it.
function open(port) {
  return new Promise((resolve, reject) => {
    const s = net.connect(port, '127.0.0.1');
    const rec = { s, closedAt: 0, data: '' };
    s.on('data', (d) => { rec.data += d; });
    s.on('close', () => { rec.closedAt = Date.now(); });
    s.on('error', () => {});
    s.once('connect', () => resolve(rec));
    s.once('error', reject);
  });
}

// GET on a fresh connection: the status, or the error (refused, reset).
function probe(port, p = '/api/v1/health') {
  return new Promise((resolve) => {
    const s = net.connect(port, '127.0.0.1', () => s.write(`GET ${p} HTTP/1.1\r\nHost: t\r\nConnection: close\r\n\r\n`));
    let data = '';
    s.setTimeout(3000, () => { s.destroy(); resolve('timeout'); });
    s.on('data', (d) => { data += d; });
    s.on('end', () => resolve(Number(data.split(' ')[1]) || `no answer (${JSON.stringify(data.slice(0, 40))})`));
    s.on('error', (e) => resolve(e.code));
  });
}

// Send text one byte every `everyMs` (stops when the socket closes).
function trickle(rec, text, everyMs) {
  let i = 0;
  const t = setInterval(() => {
    if (rec.closedAt || i >= text.length) { clearInterval(t); return; }
    rec.s.write(text[i++]);
  }, everyMs);
  return t;
}

const SETTINGS = { QCARD_IDLE_TIMEOUT: '3', QCARD_HEADER_TIMEOUT: '2', QCARD_BODY_TIMEOUT: '2' };

// HTTP only: on PostgreSQL (tests/pg runs this suite again) it would only repeat itself.
describe('slow clients (issue 16, item 2)', { skip: PG_URL ? 'the transport, not the database' : false }, () => {
  it('64 header tricklers: closed at the header deadline; health answers on --health-listen throughout', async () => {
    const hport = await freePort();
    const d = await startDaemon({ env: { ...SETTINGS, QCARD_HEALTH_LISTEN: `127.0.0.1:${hport}` } });
    const timers = [];
    const conns = [];
    try {
      const t0 = Date.now();
      for (let i = 0; i < 64; i++) {
        const rec = await open(d.port);
        rec.s.write('G');
        timers.push(trickle(rec, 'ET /api/v1/health HTTP/1.1\r\nHost: t\r\nX-Slow: ' + 'a'.repeat(200), 900));
        conns.push(rec);
      }
      await sleep(300);
      // Every slot of 127.0.0.1 is taken: the main listener refuses more.
      const during = await probe(d.port);
      assert.notEqual(during, 200, 'the 64 tricklers should hold every per-address slot');
      // The health listener answers all along.
      const answers = [];
      while (Date.now() - t0 < 4500) {
        answers.push(await probe(hport));
        await sleep(250);
      }
      assert.ok(answers.length >= 8 && answers.every((a) => a === 200), `health on --health-listen: ${answers}`);
      // The tricklers were closed 2 s (+ the watchdog's 0.2 s and some
      // slack) after their first byte, long before the 3 s idle timeout
      // would ever fire (every byte restarts it).
      await sleep(Math.max(0, t0 + 5000 - Date.now()));
      const open_ = conns.filter((c) => !c.closedAt).length;
      assert.equal(open_, 0, `${open_} tricklers still connected after 5 s`);
      const late = conns.map((c) => c.closedAt - t0).filter((ms) => ms > 4000);
      assert.deepEqual(late, [], 'closed within the header deadline');
      assert.equal(await probe(d.port), 200, 'the main listener serves again');
      assert.equal(await probe(hport, '/metrics'), 200, 'metrics on the health listener');
      assert.equal(await probe(hport, '/api/v1/jobs'), 404, 'and nothing else there');
      // One warning for the lot, not one per connection.
      const lines = d.stderr.split('\n').filter((l) => /did not arrive in time/.test(l));
      assert.ok(lines.length >= 1 && lines.length <= 2, lines.join('\n'));
    } finally {
      timers.forEach(clearInterval);
      conns.forEach((c) => c.s.destroy());
      assert.equal((await d.stop()).code, 0, d.stderr);
    }
  });

  it('a body trickler is closed at the body deadline; an idle keep-alive connection is left to the idle timeout', async () => {
    const d = await startDaemon({ env: SETTINGS });
    const timers = [];
    try {
      const body = await open(d.port);
      body.s.write('POST /api/v1/jobs HTTP/1.1\r\nHost: t\r\nContent-Type: application/json\r\nContent-Length: 100\r\n\r\n{');
      timers.push(trickle(body, ' '.repeat(98) + '}', 900));
      const idle = await open(d.port);
      idle.s.write('GET /api/v1/health HTTP/1.1\r\nHost: t\r\n\r\n');
      const t0 = Date.now();
      await sleep(2600);
      assert.match(idle.data, /^HTTP\/1.1 200/, 'the keep-alive request was answered');
      assert.equal(idle.closedAt, 0, 'an idle keep-alive connection is not closed by the header deadline');
      await sleep(1400);
      assert.ok(body.closedAt && body.closedAt - t0 < 3500, body.closedAt ? `body trickler closed after ${body.closedAt - t0} ms` : 'the body trickler is still connected');
      while (!idle.closedAt && Date.now() - t0 < 8000) await sleep(100);
      assert.ok(idle.closedAt, 'the idle timeout still closes an idle connection');
    } finally {
      timers.forEach(clearInterval);
      assert.equal((await d.stop()).code, 0, d.stderr);
    }
  });
});

describe('the log (issue 16, item 7)', { skip: PG_URL ? 'the transport, not the database' : false }, () => {
  it('a %0A in a URL cannot forge a log line at debug level', async () => {
    const d = await startDaemon({ logLevel: 'debug' });
    try {
      const forged = '2026-01-01T00:00:00.000Z error forged by a client';
      assert.equal(await probe(d.port, `/api/v1/jobs/x%0A${encodeURIComponent(forged)}`), 404);
      await sleep(200);
      assert.ok(!d.stderr.split('\n').some((l) => l.startsWith(forged)), 'a client wrote a line of the log');
      assert.match(d.stderr, /\/api\/v1\/jobs\/x\\x0a2026-01-01/);
    } finally {
      assert.equal((await d.stop()).code, 0, d.stderr);
    }
  });

  it('past the per-address limit: a few warning lines, not one per refused connection', async () => {
    const d = await startDaemon({});
    const conns = [];
    try {
      for (let i = 0; i < 100; i++) conns.push(await open(d.port).catch(() => null));
      await sleep(500);
      const lines = d.stderr.split('\n').filter((l) => /reached connection limit/.test(l));
      assert.ok(lines.length >= 1 && lines.length <= 2, `${lines.length} lines:\n${lines.slice(0, 3).join('\n')}`);
    } finally {
      conns.forEach((c) => c?.s.destroy());
      assert.equal((await d.stop()).code, 0, d.stderr);
    }
  });
});

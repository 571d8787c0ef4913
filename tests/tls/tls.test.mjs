// tls.test.mjs - qcard's TLS listener against real clients: curl with a
// throwaway CA (--cacert), openssl s_client for the protocol versions, raw
// sockets for plain HTTP, garbage and handshakes that never complete, node's
// https for keep-alive across a SIGHUP reload; and the refusals at start.
import { after, before, describe, test } from 'node:test';
import assert from 'node:assert/strict';
import { execFile } from 'node:child_process';
import fs from 'node:fs';
import https from 'node:https';
import net from 'node:net';
import path from 'node:path';
import { QCARD, makeCA, makeChain, runToExit, startTLS, tmpdir } from './lib.mjs';

const HEADER_TIMEOUT = 2; // s: --header-timeout of the daemon under test
let dir;
let pki;
let A; // the first certificate: cert, key
let B; // the second, for the reload
let d; // the daemon

const run = (cmd, args, input) => new Promise((resolve) => {
  const p = execFile(cmd, args, { timeout: 30000, maxBuffer: 1 << 24 }, (e, stdout, stderr) =>
    resolve({ code: e ? (e.code ?? 1) : 0, stdout, stderr }));
  if (input !== undefined) p.stdin.end(input); else p.stdin.end();
});
const curl = (...args) => run('curl', ['-sS', '--max-time', '20', ...args]);

before(async () => {
  dir = tmpdir('pki');
  pki = makeCA(dir);
  A = pki.leaf('a', 'qcard test A');
  B = pki.leaf('b', 'qcard test B');
  // The files the daemon reads: copies, so that the reload can change them.
  fs.copyFileSync(A.cert, path.join(dir, 'serve.pem'));
  fs.copyFileSync(A.key, path.join(dir, 'serve.key'));
  fs.chmodSync(path.join(dir, 'serve.key'), 0o600);
  d = await startTLS({
    cert: path.join(dir, 'serve.pem'), key: path.join(dir, 'serve.key'),
    args: ['--header-timeout', String(HEADER_TIMEOUT), '--http-threads', '2', '--health-listen', '127.0.0.1:0'],
  });
});
after(async () => { await d?.stop(); });

describe('https with a throwaway CA', () => {
  test('qcard says https in its address line', () => {
    assert.match(d.url, /^https:\/\/127\.0\.0\.1:\d+$/);
  });

  test('curl --cacert gets /api/v1/health', async () => {
    const r = await curl('--cacert', pki.ca, '-f', `${d.url}/api/v1/health`);
    assert.equal(r.code, 0, r.stderr);
    assert.equal(JSON.parse(r.stdout).status, 'ok');
  });

  test('control: curl without the CA refuses the certificate (exit 60)', async () => {
    const r = await curl('-f', `${d.url}/api/v1/health`);
    assert.equal(r.code, 60, `curl exit ${r.code}: ${r.stderr}`);
  });

  test('a job over https: POST {}, it succeeds, its result', async () => {
    const post = await curl('--cacert', pki.ca, '-f', '-X', 'POST', '-H', 'Content-Type: application/json',
      '-d', '{"road":{"duration":1},"robust":{"particles":10,"budget":3000},"deterministic":{"particles":10,"budget":2000},"monte_carlo":{"samples":500}}',
      `${d.url}/api/v1/jobs`);
    assert.equal(post.code, 0, post.stderr);
    const { id } = JSON.parse(post.stdout);
    let status = '';
    for (let i = 0; i < 240 && !['succeeded', 'failed', 'cancelled'].includes(status); i++) {
      await new Promise((r) => setTimeout(r, 250));
      status = JSON.parse((await curl('--cacert', pki.ca, '-f', `${d.url}/api/v1/jobs/${id}`)).stdout).status;
    }
    assert.equal(status, 'succeeded');
    const res = await curl('--cacert', pki.ca, '-f', `${d.url}/api/v1/jobs/${id}/result`);
    assert.ok(JSON.parse(res.stdout).designs.robust, 'a result document');
  });

  test('the page and Plotly over https', async () => {
    const page = await curl('--cacert', pki.ca, '-f', `${d.url}/`);
    assert.match(page.stdout, /<html/i);
    const plotly = await curl('--cacert', pki.ca, '-f', '-o', '/dev/null', '-w', '%{size_download}',
      `${d.url}/node_modules/plotly.js-cartesian-dist-min/plotly-cartesian.min.js`);
    assert.ok(Number(plotly.stdout) > 1000000, `Plotly: ${plotly.stdout} bytes`);
  });

  test('TLS 1.2 and 1.3 are taken, 1.1 and 1.0 refused', async () => {
    const sc = (...v) => run('openssl', ['s_client', '-connect', `127.0.0.1:${d.port}`, '-CAfile', pki.ca,
      '-verify_return_error', ...v], 'Q\n');
    for (const v of ['-tls1_2', '-tls1_3']) {
      const r = await sc(v);
      assert.equal(r.code, 0, `${v}: ${r.stderr}`);
      assert.match(r.stdout, /Verify return code: 0 \(ok\)/);
    }
    // SECLEVEL=0 so that it is the server that refuses, not this openssl.
    for (const v of ['-tls1_1', '-tls1']) {
      const r = await sc(v, '-cipher', 'DEFAULT@SECLEVEL=0');
      assert.notEqual(r.code, 0, `${v} was accepted:\n${r.stdout}`);
      assert.doesNotMatch(r.stdout, /Cipher is (?!\(NONE\))/, `${v}: a cipher was agreed`);
    }
  });

  test('an RSA key and a chain file (leaf, then the intermediate): curl with only the root CA verifies', async () => {
    const chain = makeChain(dir);
    const c = await startTLS({ cert: chain.cert, key: chain.key });
    try {
      const r = await curl('--cacert', pki.ca, '-f', `${c.url}/api/v1/health`);
      assert.equal(r.code, 0, r.stderr);
      assert.match(c.log(), /CN=qcard rsa leaf, 2 in its chain/);
    } finally {
      assert.equal((await c.stop()).code, 0);
    }
    // Control: the leaf alone does not verify against the root.
    const l = await startTLS({ cert: chain.leafOnly, key: chain.key });
    try {
      const r = await curl('--cacert', pki.ca, '-f', `${l.url}/api/v1/health`);
      assert.equal(r.code, 60, `without the intermediate curl exits ${r.code}`);
    } finally {
      await l.stop();
    }
  });

  test('--health-listen stays plain HTTP', async () => {
    const r = await curl('-f', `http://127.0.0.1:${d.health}/api/v1/health`);
    assert.equal(r.code, 0, r.stderr);
    assert.equal(JSON.parse(r.stdout).status, 'ok');
  });
});

// Connect, send bytes, and report what came back and when the server closed.
function rawExchange(bytes, { waitMs = 15000 } = {}) {
  return new Promise((resolve, reject) => {
    const t0 = Date.now();
    const s = net.connect(d.port, '127.0.0.1');
    let got = Buffer.alloc(0);
    const t = setTimeout(() => { s.destroy(); resolve({ got, closedAfter: null }); }, waitMs);
    s.on('connect', () => { if (bytes.length) s.write(bytes); });
    s.on('data', (b) => { got = Buffer.concat([got, b]); });
    s.on('error', () => {}); // a reset is a close too
    s.on('close', () => { clearTimeout(t); resolve({ got, closedAfter: (Date.now() - t0) / 1000 }); });
    s.on('timeout', reject);
  });
}
const healthOK = async () => {
  const t0 = Date.now();
  const r = await curl('--cacert', pki.ca, '-f', '--max-time', '3', `${d.url}/api/v1/health`);
  return { ok: r.code === 0, seconds: (Date.now() - t0) / 1000 };
};

describe('what is not TLS, or never finishes its handshake', () => {
  test('plain HTTP to the TLS port gets no HTTP answer and is closed', async () => {
    const r = await rawExchange(Buffer.from('GET /api/v1/health HTTP/1.1\r\nHost: 127.0.0.1\r\n\r\n'));
    assert.notEqual(r.closedAfter, null, 'the connection was never closed');
    assert.ok(r.closedAfter < HEADER_TIMEOUT + 1.5, `closed after ${r.closedAfter} s`);
    assert.ok(!r.got.toString('latin1').startsWith('HTTP/'), `an HTTP answer: ${r.got.toString('latin1').slice(0, 40)}`);
  });

  test('plain HTTP clients do not hold the server: 16 of them at once, then https answers at once', async () => {
    const many = Array.from({ length: 16 }, () => rawExchange(Buffer.from('GET / HTTP/1.1\r\nHost: x\r\n\r\n')));
    const h = await healthOK();
    assert.ok(h.ok && h.seconds < 2, `health over https while plain clients came: ${JSON.stringify(h)}`);
    for (const r of await Promise.all(many)) assert.notEqual(r.closedAfter, null);
  });

  test('a garbage ClientHello is cut off', async () => {
    // A handshake record whose body is noise.
    const junk = Buffer.concat([Buffer.from([0x16, 0x03, 0x01, 0x00, 0x20]), Buffer.alloc(32, 0xa5)]);
    const r = await rawExchange(junk);
    assert.notEqual(r.closedAfter, null, 'the connection was never closed');
    assert.ok(r.closedAfter < HEADER_TIMEOUT + 1.5, `closed after ${r.closedAfter} s`);
  });

  test('a handshake that never completes is cut off by the header deadline, and does not hold a thread', async () => {
    // A ClientHello record announcing 512 bytes, of which 40 come: the server
    // waits for the rest, until the header deadline.
    const part = Buffer.concat([Buffer.from([0x16, 0x03, 0x01, 0x02, 0x00, 0x01, 0x00, 0x01, 0xfc, 0x03, 0x03]),
      Buffer.alloc(29, 0x11)]);
    const stalls = Array.from({ length: 8 }, () => rawExchange(part));
    await new Promise((r) => setTimeout(r, 300));
    const h = await healthOK();
    assert.ok(h.ok && h.seconds < 2, `health over https while 8 handshakes stall: ${JSON.stringify(h)}`);
    for (const r of await Promise.all(stalls)) {
      assert.notEqual(r.closedAfter, null, 'a stalled handshake was never closed');
      assert.ok(r.closedAfter >= HEADER_TIMEOUT - 0.3 && r.closedAfter < HEADER_TIMEOUT + 1.5,
        `closed after ${r.closedAfter} s (header deadline ${HEADER_TIMEOUT} s)`);
    }
    assert.match(d.log(), /closed \d+ connection\(s\) whose request did not arrive in time/);
  });

  test('control: a connection that sends nothing is left to the idle timeout, not the header deadline', async () => {
    const r = await rawExchange(Buffer.alloc(0), { waitMs: (HEADER_TIMEOUT + 1.5) * 1000 });
    assert.equal(r.closedAfter, null, `closed after ${r.closedAfter} s`);
  });
});

// The certificate a fresh handshake gets: its subject CN.
async function servedCN() {
  const r = await run('openssl', ['s_client', '-connect', `127.0.0.1:${d.port}`, '-CAfile', pki.ca], 'Q\n');
  const m = /subject=.*CN\s*=\s*([^,\n]+)/.exec(r.stdout);
  return m ? m[1].trim() : `(none: ${r.stderr.slice(0, 200)})`;
}

describe('SIGHUP reloads the certificate', () => {
  test('new handshakes get the new pair, a kept-alive connection goes on, a bad pair is refused', async () => {
    assert.equal(await servedCN(), 'qcard test A');
    const agent = new https.Agent({ keepAlive: true, maxSockets: 1, ca: fs.readFileSync(pki.ca) });
    const get = () => new Promise((resolve, reject) => {
      const req = https.get(`${d.url}/api/v1/health`, { agent }, (res) => {
        const cn = res.socket.getPeerCertificate().subject?.CN;
        res.resume();
        res.on('end', () => resolve({ status: res.statusCode, reused: req.reusedSocket, cn }));
      });
      req.on('error', reject);
    });
    const first = await get();
    assert.equal(first.status, 200);
    assert.equal(first.cn, 'qcard test A');

    fs.copyFileSync(B.cert, path.join(dir, 'serve.pem'));
    fs.copyFileSync(B.key, path.join(dir, 'serve.key'));
    d.proc.kill('SIGHUP');
    await new Promise((r) => setTimeout(r, 500));
    assert.match(d.log(), /SIGHUP: tls: reloaded: CN=qcard test B/);
    assert.equal(await servedCN(), 'qcard test B', 'a new handshake gets the new certificate');
    const again = await get();
    assert.equal(again.status, 200);
    assert.equal(again.reused, true, 'the kept-alive connection was kept across the reload');
    assert.equal(again.cn, 'qcard test A', 'with the certificate of its own handshake');
    agent.destroy();

    // A key that is not the certificate's: logged, the pair in use stays.
    fs.copyFileSync(A.key, path.join(dir, 'serve.key'));
    d.proc.kill('SIGHUP');
    await new Promise((r) => setTimeout(r, 500));
    assert.match(d.log(), /SIGHUP: tls: --tls-key .* is not the key of --tls-cert .*; still serving/);
    assert.equal(await servedCN(), 'qcard test B');
    // A world-readable key: the same.
    fs.copyFileSync(B.key, path.join(dir, 'serve.key'));
    fs.chmodSync(path.join(dir, 'serve.key'), 0o644);
    d.proc.kill('SIGHUP');
    await new Promise((r) => setTimeout(r, 500));
    assert.match(d.log(), /SIGHUP: tls: --tls-key .*readable by every user/);
    assert.equal(d.proc.exitCode, null, 'qcard still runs');
    assert.ok((await healthOK()).ok);
  });
});

describe('refused at start, exit 1, a clear message', () => {
  const db = () => path.join(tmpdir('db'), 'q.db');
  const start = (...tls) => runToExit(['--listen', '127.0.0.1:0', '--db', db(), ...tls]);
  const refused = (r, re) => {
    assert.equal(r.code, 1, `exit ${r.code ?? r.sig}: ${r.err}`);
    assert.match(r.err, re);
    assert.doesNotMatch(r.out, /listening on/);
  };

  test('a key that is not the certificate\'s', async () => {
    refused(await start('--tls-cert', A.cert, '--tls-key', B.key), /--tls-key .*b\.key is not the key of --tls-cert .*a\.pem/);
  });
  test('a missing key file', async () => {
    refused(await start('--tls-cert', A.cert, '--tls-key', path.join(dir, 'nope.key')), /--tls-key .*nope\.key: No such file/);
  });
  test('a missing certificate file', async () => {
    refused(await start('--tls-cert', path.join(dir, 'nope.pem'), '--tls-key', A.key), /--tls-cert .*nope\.pem: No such file/);
  });
  test('--tls-cert without --tls-key (and QCARD_TLS_KEY without a certificate)', async () => {
    refused(await start('--tls-cert', A.cert), /--tls-cert without --tls-key/);
    const r = await new Promise((resolve) => {
      execFile(process.env.QCARD_BIN, ['--listen', '127.0.0.1:0', '--db', db()], { env: { ...process.env, QCARD_TLS_KEY: A.key } },
        (e, stdout, stderr) => resolve({ code: e ? e.code : 0, out: stdout, err: stderr }));
    });
    refused(r, /--tls-key without --tls-cert/);
  });
  test('a world-readable key', async () => {
    const wr = path.join(dir, 'world.key');
    fs.copyFileSync(A.key, wr);
    fs.chmodSync(wr, 0o644);
    refused(await start('--tls-cert', A.cert, '--tls-key', wr), /world\.key: the private key is readable by every user \(mode 0644\)/);
    fs.chmodSync(wr, 0o640);
    const ok = await startTLS({ cert: A.cert, key: wr });
    assert.equal((await ok.stop()).code, 0, 'control: mode 0640 is taken');
  });
  test('an unreadable key (the daemon\'s user may not read it)', async (t) => {
    const un = path.join(dir, 'unreadable.key');
    fs.copyFileSync(A.key, un);
    fs.chmodSync(un, 0o600);
    if (process.getuid() === 0) {
      // As nobody: root reads any file. The database in a folder nobody may write.
      // The binary is copied there too: the checkout may sit below a folder
      // nobody may not enter (a mktemp -d clone is 0700).
      const nd = tmpdir('nobody');
      fs.chmodSync(nd, 0o777);
      fs.chmodSync(dir, 0o755);
      const bin = path.join(nd, 'qcard');
      fs.copyFileSync(QCARD, bin);
      fs.chmodSync(bin, 0o755);
      const r = await runToExit(['--listen', '127.0.0.1:0', '--db', path.join(nd, 'q.db'), '--tls-cert', A.cert, '--tls-key', un],
        { uid: 65534, gid: 65534, bin });
      refused(r, /unreadable\.key: Permission denied/);
    } else {
      fs.chmodSync(un, 0o000);
      refused(await start('--tls-cert', A.cert, '--tls-key', un), /unreadable\.key: Permission denied/);
    }
  });
  test('a certificate that is not one, and a key that is not one', async () => {
    refused(await start('--tls-cert', A.key, '--tls-key', A.key), /--tls-cert .*a\.key: not a PEM certificate/);
    const nk = path.join(dir, 'notakey.key');
    fs.writeFileSync(nk, 'not a key\n', { mode: 0o600 });
    refused(await start('--tls-cert', A.cert, '--tls-key', nk), /--tls-key .*notakey\.key: not a PEM private key/);
  });
});

test('SIGTERM: the TLS daemon stops cleanly, exit 0 (under ASan: no leak of the reloaded pairs)', async () => {
  const r = await d.stop();
  assert.equal(r.code, 0, `exit ${r.code ?? r.sig}:\n${d.log().slice(-2000)}`);
});

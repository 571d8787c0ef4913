// lib.mjs - what the TLS tests share: a throwaway CA and server certificates
// made with openssl at test time, and qcard started with --tls-cert/--tls-key
// on a free loopback port.
import { execFileSync, spawn } from 'node:child_process';
import fs from 'node:fs';
import os from 'node:os';
import path from 'node:path';

export const ROOT = process.env.QCAR_ROOT ?? path.resolve(import.meta.dirname, '../..');
export const QCARD = process.env.QCARD_BIN ?? path.join(ROOT, 'build/qcard');

const made = [];
export function tmpdir(tag) {
  const d = fs.mkdtempSync(path.join(os.tmpdir(), `qcar-tls-${tag}-`));
  made.push(d);
  return d;
}
process.on('exit', () => {
  for (const d of made) fs.rmSync(d, { recursive: true, force: true });
});

const openssl = (...args) => execFileSync('openssl', args, { stdio: ['ignore', 'pipe', 'pipe'] });

// A CA (P-256) in dir/ca.pem; leaf(name) then signs a certificate for
// 127.0.0.1 and localhost with a new key: dir/NAME.pem, dir/NAME.key (0600).
export function makeCA(dir) {
  openssl('req', '-x509', '-newkey', 'ec', '-pkeyopt', 'ec_paramgen_curve:P-256', '-nodes',
    '-keyout', path.join(dir, 'ca.key'), '-out', path.join(dir, 'ca.pem'), '-days', '2',
    '-subj', '/CN=qcar throwaway test CA');
  fs.writeFileSync(path.join(dir, 'leaf.ext'),
    'subjectAltName=IP:127.0.0.1,DNS:localhost\nextendedKeyUsage=serverAuth\n');
  return {
    ca: path.join(dir, 'ca.pem'),
    leaf(name, cn = name) {
      const key = path.join(dir, `${name}.key`);
      const cert = path.join(dir, `${name}.pem`);
      openssl('req', '-newkey', 'ec', '-pkeyopt', 'ec_paramgen_curve:P-256', '-nodes', '-keyout', key,
        '-out', path.join(dir, `${name}.csr`), '-subj', `/CN=${cn}`);
      openssl('x509', '-req', '-in', path.join(dir, `${name}.csr`), '-CA', path.join(dir, 'ca.pem'),
        '-CAkey', path.join(dir, 'ca.key'), '-CAcreateserial', '-out', cert, '-days', '1',
        '-extfile', path.join(dir, 'leaf.ext'));
      fs.chmodSync(key, 0o600);
      return { cert, key };
    },
  };
}

// An RSA leaf signed by an intermediate CA signed by pki's CA: dir/chain.pem
// holds the leaf then the intermediate (what a server must send), dir/chain.key
// the leaf's RSA key.
export function makeChain(dir) {
  const f = (n) => path.join(dir, n);
  fs.writeFileSync(f('inter.ext'), 'basicConstraints=critical,CA:TRUE\nkeyUsage=critical,keyCertSign,cRLSign\n');
  openssl('req', '-newkey', 'ec', '-pkeyopt', 'ec_paramgen_curve:P-256', '-nodes', '-keyout', f('inter.key'),
    '-out', f('inter.csr'), '-subj', '/CN=qcar throwaway intermediate');
  openssl('x509', '-req', '-in', f('inter.csr'), '-CA', f('ca.pem'), '-CAkey', f('ca.key'), '-CAcreateserial',
    '-out', f('inter.pem'), '-days', '1', '-extfile', f('inter.ext'));
  openssl('req', '-newkey', 'rsa:2048', '-nodes', '-keyout', f('chain.key'), '-out', f('rsa.csr'), '-subj', '/CN=qcard rsa leaf');
  openssl('x509', '-req', '-in', f('rsa.csr'), '-CA', f('inter.pem'), '-CAkey', f('inter.key'), '-CAcreateserial',
    '-out', f('rsa.pem'), '-days', '1', '-extfile', f('leaf.ext'));
  fs.writeFileSync(f('chain.pem'), fs.readFileSync(f('rsa.pem')) + fs.readFileSync(f('inter.pem')));
  fs.chmodSync(f('chain.key'), 0o600);
  return { cert: f('chain.pem'), key: f('chain.key'), leafOnly: f('rsa.pem') };
}

// base64 SHA-256 of a certificate's public key (Chromium's
// --ignore-certificate-errors-spki-list).
export function spki(certFile) {
  const pub = openssl('x509', '-pubkey', '-noout', '-in', certFile);
  const der = execFileSync('openssl', ['pkey', '-pubin', '-outform', 'der'], { input: pub });
  return execFileSync('openssl', ['dgst', '-sha256', '-binary'], { input: der }).toString('base64');
}

// Start qcard; resolves with { url, port, health, proc, log(), stop() } once it
// printed its address, or rejects with its log when it exits first.
export function startTLS({ cert, key, args = [], env = {} }) {
  const dir = tmpdir('d');
  const argv = ['--listen', '127.0.0.1:0', '--db', path.join(dir, 'qcar.db'), '--web', path.join(ROOT, 'web'),
    ...(cert ? ['--tls-cert', cert] : []), ...(key ? ['--tls-key', key] : []), ...args];
  const proc = spawn(QCARD, argv, { stdio: ['ignore', 'pipe', 'pipe'], env: { ...process.env, ...env } });
  let out = '';
  let err = '';
  proc.stderr.on('data', (d) => { err += d; });
  const exited = new Promise((res) => proc.on('exit', (code, sig) => res({ code, sig })));
  return new Promise((resolve, reject) => {
    const timer = setTimeout(() => { proc.kill('SIGKILL'); reject(new Error(`qcard did not start:\n${err}`)); }, 10000);
    proc.stdout.on('data', (d) => {
      out += d;
      const m = /listening on (https?):\/\/127\.0\.0\.1:(\d+)/.exec(out);
      const wantHealth = args.includes('--health-listen');
      const h = /health on http:\/\/127\.0\.0\.1:(\d+)/.exec(out);
      if (m && (!wantHealth || h)) {
        clearTimeout(timer);
        resolve({
          url: `${m[1]}://127.0.0.1:${m[2]}`, port: Number(m[2]), health: h ? Number(h[1]) : 0, proc, exited,
          log: () => err,
          async stop() {
            if (proc.exitCode !== null || proc.signalCode !== null) return exited;
            proc.kill('SIGTERM');
            const t = setTimeout(() => proc.kill('SIGKILL'), 10000);
            const r = await exited;
            clearTimeout(t);
            return r;
          },
        });
      }
    });
    exited.then(({ code, sig }) => { clearTimeout(timer); reject(Object.assign(new Error(`qcard exited (${code ?? sig}):\n${err}`), { code, log: err, out })); });
  });
}

// Run qcard to its exit (a start that must fail): { code, out, err }.
export function runToExit(argv, { uid, gid, bin = QCARD } = {}) {
  return new Promise((resolve) => {
    const proc = spawn(bin, argv, { stdio: ['ignore', 'pipe', 'pipe'], uid, gid });
    let out = '';
    let err = '';
    proc.stdout.on('data', (d) => { out += d; });
    proc.stderr.on('data', (d) => { err += d; });
    const t = setTimeout(() => proc.kill('SIGKILL'), 15000);
    proc.on('exit', (code, sig) => { clearTimeout(t); resolve({ code, sig, out, err }); });
  });
}

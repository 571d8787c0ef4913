// lib.mjs - helpers of the browser tests: the real qcard on a free loopback
// port with a temporary database, Debian's chromium driven by playwright-core
// (never a downloaded browser), and a watch on the page's console.
import { spawn } from 'node:child_process';
import fs from 'node:fs';
import os from 'node:os';
import path from 'node:path';
import assert from 'node:assert/strict';
import { chromium } from 'playwright-core';

export const ROOT = process.env.QCAR_ROOT ?? path.resolve(import.meta.dirname, '../..');
export const QCARD = process.env.QCARD_BIN ?? path.join(ROOT, 'build/qcard');
export const CHROMIUM = process.env.CHROMIUM ?? '/usr/bin/chromium';
export const ARTIFACTS = path.join(ROOT, 'tests/artifacts/web');

const made = [];
export function tmpdir(tag) {
  const d = fs.mkdtempSync(path.join(os.tmpdir(), `qcar-web-${tag}-`));
  made.push(d);
  return d;
}
process.on('exit', () => {
  if (process.env.QCAR_WEB_KEEP) return;
  for (const d of made) fs.rmSync(d, { recursive: true, force: true });
});

// Start qcard on 127.0.0.1 port 0; resolves with { url, stop(), log() } once it printed its address.
export function startDaemon({ args = [] } = {}) {
  const dir = tmpdir('d');
  const argv = ['--listen', '127.0.0.1:0', '--db', path.join(dir, 'qcar.db'),
    '--schema-dir', path.join(ROOT, 'schema'), '--web', path.join(ROOT, 'web'), ...args];
  const proc = spawn(QCARD, argv, { stdio: ['ignore', 'pipe', 'pipe'] });
  let out = '';
  let err = '';
  proc.stderr.on('data', (d) => { err += d; });
  const exited = new Promise((res) => proc.on('exit', (code, sig) => res({ code, sig })));
  return new Promise((resolve, reject) => {
    const timer = setTimeout(() => { proc.kill('SIGKILL'); reject(new Error(`qcard did not start:\n${err}`)); }, 10000);
    proc.on('error', (e) => { clearTimeout(timer); reject(e); });
    proc.stdout.on('data', (d) => {
      out += d;
      const m = /listening on (http:\/\/127\.0\.0\.1:\d+)/.exec(out);
      if (m) {
        clearTimeout(timer);
        resolve({
          url: m[1],
          log: () => err,
          async stop() {
            if (proc.exitCode !== null || proc.signalCode !== null) return;
            proc.kill('SIGTERM');
            const t = setTimeout(() => proc.kill('SIGKILL'), 10000);
            await exited;
            clearTimeout(t);
          },
        });
      }
    });
    exited.then(({ code, sig }) => { clearTimeout(timer); reject(new Error(`qcard exited (${code ?? sig}):\n${err}`)); });
  });
}

export const CHROMIUM_ARGS = ['--headless', '--no-sandbox', '--disable-gpu', '--disable-background-networking',
  '--disable-component-update', '--disable-sync', '--no-first-run', '--disable-quic'];

// Debian's chromium with a fresh profile (launchPersistentContext passes it as --user-data-dir).
export async function launchBrowser() {
  assert.ok(fs.existsSync(CHROMIUM), `${CHROMIUM} is missing: scripts/deps.sh test installs chromium`);
  const profile = tmpdir('profile');
  return chromium.launchPersistentContext(profile, {
    executablePath: CHROMIUM, headless: true, args: CHROMIUM_ARGS,
    viewport: { width: 1280, height: 800 }, deviceScaleFactor: 1, locale: 'en-GB', timezoneId: 'UTC',
    acceptDownloads: false,
  });
}

// Every console error and uncaught exception of a page. check() fails on any
// that `allowed` (a list of RegExps, each to be seen exactly `times`) does not cover.
export function watchConsole(page) {
  const seen = [];
  page.on('console', (m) => {
    if (m.type() === 'error' || m.type() === 'warning') {
      seen.push({ type: m.type(), text: m.text(), where: `${m.location().url}:${m.location().lineNumber}` });
    }
  });
  page.on('pageerror', (e) => seen.push({ type: 'pageerror', text: `${e.message}\n${e.stack ?? ''}` }));
  return {
    seen,
    check(allowed = []) {
      const left = seen.filter((s) => s.type !== 'warning');
      for (const { re, times = 1 } of allowed) {
        const hits = left.filter((s) => re.test(s.text));
        assert.equal(hits.length, times, `expected ${times} console error(s) matching ${re}, saw: ${JSON.stringify(seen)}`);
        for (const h of hits) left.splice(left.indexOf(h), 1);
      }
      assert.deepEqual(left, [], `the page logged errors:\n${left.map((s) => `${s.type}: ${s.text} ${s.where ?? ''}`).join('\n')}`);
      const warnings = seen.filter((s) => s.type === 'warning');
      if (warnings.length) console.log(`console warnings (not failures): ${JSON.stringify(warnings)}`);
    },
  };
}

export async function api(base, method, p, body) {
  const res = await fetch(base + p, {
    method, headers: body === undefined ? {} : { 'Content-Type': 'application/json' },
    body: body === undefined ? undefined : JSON.stringify(body),
  });
  const text = await res.text();
  return { status: res.status, body: text ? JSON.parse(text) : null };
}

export async function waitJob(base, id, statuses = ['succeeded', 'failed', 'cancelled'], ms = 60000) {
  const t0 = Date.now();
  for (;;) {
    const { body } = await api(base, 'GET', `/api/v1/jobs/${id}`);
    if (statuses.includes(body.status)) return body;
    if (Date.now() - t0 > ms) throw new Error(`job ${id} still ${body.status} after ${ms} ms`);
    await new Promise((r) => setTimeout(r, 150));
  }
}

// A number as the page prints it, at the precision it shows: the text must be
// the API's value rounded to as many decimals as the text has (at least min).
export function assertShown(text, value, what, min = 2) {
  if (value === null || value === undefined) {
    assert.equal(text, '—', `${what}: a null value shows as a dash`);
    return;
  }
  const m = /^-?\d+(?:\.(\d+))?$/.exec(text);
  assert.ok(m, `${what}: "${text}" is not a plain number`);
  const decimals = m[1]?.length ?? 0;
  assert.ok(decimals >= min, `${what}: "${text}" shows ${decimals} decimals, expected at least ${min}`);
  assert.equal(text, value.toFixed(decimals), `${what}: shows ${text}, the API says ${value}`);
}

// The page's general number format (web/js/format.js num()): 6 significant digits.
export const num6 = (v) => String(Number(v.toPrecision(6)));

export async function screenshot(page, name, fullPage = true) {
  fs.mkdirSync(ARTIFACTS, { recursive: true });
  const file = path.join(ARTIFACTS, name);
  await page.screenshot({ path: file, fullPage });
  return file;
}

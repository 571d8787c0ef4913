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

// The small suspension job the tests submit (the web form's "Small test job"
// button: web/js/form.js SMALL_JOB), a second or so of compute.
export const SMALL = {
  road: { duration: 1 },
  robust: { particles: 10, budget: 3000 },
  deterministic: { particles: 10, budget: 2000 },
  monte_carlo: { samples: 500 },
};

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
  const context = await chromium.launchPersistentContext(profile, {
    executablePath: CHROMIUM, headless: true, args: CHROMIUM_ARGS,
    viewport: { width: 1280, height: 800 }, deviceScaleFactor: 1, locale: 'en-GB', timezoneId: 'UTC',
    acceptDownloads: false,
  });
  // The machine may be shared: give slow moments room (Plotly.js parses for
  // seconds on a loaded CPU) rather than fail on Playwright's 30 s.
  context.setDefaultTimeout(90000);
  return context;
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
    clear() { seen.length = 0; },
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

export async function api(base, method, p, body, token) {
  const headers = body === undefined ? {} : { 'Content-Type': 'application/json' };
  if (token) headers.Authorization = `Bearer ${token}`;
  const res = await fetch(base + p, {
    method, headers,
    body: body === undefined ? undefined : JSON.stringify(body),
  });
  const text = await res.text();
  return { status: res.status, body: text ? JSON.parse(text) : null };
}

export async function waitJob(base, id, statuses = ['succeeded', 'failed', 'cancelled'], ms = 60000, token) {
  const t0 = Date.now();
  for (;;) {
    const { body } = await api(base, 'GET', `/api/v1/jobs/${id}`, undefined, token);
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

// ---- page helpers shared by the test files ------------------------------------

const PLOT_MIN = { width: 200, height: 150 };

export async function formReady(page) {
  await page.waitForSelector('[data-testid=submit-form][data-ready]');
  return page.getAttribute('[data-testid=submit-form]', 'data-ready');
}

// Each plot: an svg of real size, with something drawn in it.
// Bring an element into the window only when none of it is in it: scrolling
// further would draw the plots around it (drawn when they come into view),
// costly for the WebGL parallel coordinates.
export async function intoView(page, testid) {
  await page.evaluate((t) => {
    const el = document.querySelector(`[data-testid=${t}]`);
    const r = el.getBoundingClientRect();
    if (r.bottom <= 0 || r.top >= window.innerHeight) el.scrollIntoView({ block: 'start' });
  }, testid);
}

// Plots below the first screen are drawn when they come into view: scroll to it.
export async function assertPlotDrawn(page, testid) {
  const root = page.getByTestId(testid);
  await intoView(page, testid);
  await root.locator('svg.main-svg').first().waitFor({ timeout: 60000 });
  const box = await root.locator('svg.main-svg').first().boundingBox();
  assert.ok(box && box.width >= PLOT_MIN.width && box.height >= PLOT_MIN.height,
    `${testid}: svg of ${box?.width}x${box?.height}`);
  return box;
}

// The visible bars of a histogram plot (height > 0).
export const barsDrawn = (page, testid) => page.evaluate((t) =>
  [...document.querySelectorAll(`[data-testid=${t}] .barlayer .point path`)]
    .filter((p) => p.getBBox().height > 0.5).length, testid);

// Page coordinates of point i of the trace named traceName (the first of that
// name), from Plotly's own axes (each with its offset: the front plot has two
// panels).
export const pointPosition = (page, testid, traceName, i = 0) => page.evaluate(([t, name, k]) => {
  const gd = document.querySelector(`[data-testid=${t}]`);
  const fl = gd._fullLayout;
  const tr = gd._fullData.find((d) => d.name === name);
  if (!tr) throw new Error(`no trace "${name}" in ${t}: ${gd._fullData.map((d) => d.name).join(', ')}`);
  const xa = fl[tr.xaxis.replace('x', 'xaxis')];
  const ya = fl[tr.yaxis.replace('y', 'yaxis')];
  const r = gd.getBoundingClientRect();
  return { x: r.left + xa._offset + xa.l2p(tr.x[k]), y: r.top + ya._offset + ya.l2p(tr.y[k]) };
}, [testid, traceName, i]);

export async function hoverText(page, testid, pos) {
  await page.mouse.move(pos.x - 30, pos.y - 30);
  await page.mouse.move(pos.x, pos.y, { steps: 4 });
  const label = page.locator(`[data-testid=${testid}] .hoverlayer .hovertext`).first();
  await label.waitFor();
  // Plotly throttles hover (one event per 50 ms, the last one trailing): the
  // first label can be that of a point passed on the way in. Read until the
  // label holds still for 150 ms, the last move's answer.
  let text = await label.textContent();
  for (let n = 0, last = null; n < 30 && text !== last; n++) {
    last = text;
    await page.waitForTimeout(150);
    text = await label.textContent();
  }
  return text.replace(/\u200b/g, '');
}

// Hover point i of a trace (the plot scrolled into view first): its hover text.
export async function hoverPoint(page, testid, traceName, i = 0) {
  let pos = await pointPosition(page, testid, traceName, i);
  const h = await page.evaluate(() => window.innerHeight);
  if (pos.y < 40 || pos.y > h - 40) { // scroll just enough to have the point well inside the window
    await page.evaluate((dy) => window.scrollBy(0, dy), pos.y < 40 ? pos.y - 120 : pos.y - h + 120);
    pos = await pointPosition(page, testid, traceName, i);
  }
  return hoverText(page, testid, pos);
}

// The text Plotly drew (titles, legend, annotations), without its zero-width spaces.
export const plotText = async (page, testid) =>
  (await page.locator(`[data-testid=${testid}] svg.main-svg`).allTextContents()).join(' ').replace(/\u200b/g, '');

// After a resize: wait until every plot has redrawn within the window.
export async function plotsFit(page) {
  await page.waitForFunction(() => [...document.querySelectorAll('.plot svg.main-svg:first-child')]
    .every((s) => s.getBoundingClientRect().width <= window.innerWidth - 10), null, { timeout: 30000 })
    .catch(() => {}); // the overflow check says what did not fit
  await page.waitForTimeout(300); // Plotly's responsive relayout
}

export async function noHorizontalOverflow(page, what) {
  const m = await page.evaluate(() => ({
    doc: document.documentElement.scrollWidth, body: document.body.scrollWidth, inner: window.innerWidth,
    wide: [...document.querySelectorAll('main *')].filter((el) => el.getBoundingClientRect().right > window.innerWidth + 0.5
      && !el.closest('.table-wrap')).slice(0, 5).map((el) => `${el.tagName}.${el.className}`),
  }));
  assert.ok(m.doc <= m.inner && m.body <= m.inner, `${what}: page ${m.doc} px wide in a ${m.inner} px window`);
  assert.deepEqual(m.wide, [], `${what}: elements past the right edge`);
}

// One job on a fresh daemon, run to success, its result read and its page
// open at 1280 x 800 (the fixture of the tests that read one job's page):
// { daemon, base, context, page, con, id, result }; close with closeJobPage.
export async function openJobPage(job, ms = 120000) {
  const daemon = await startDaemon({ args: ['--workers', '1', '--threads', '2', '--log-level', 'warn'] });
  const base = daemon.url;
  const r = await api(base, 'POST', '/api/v1/jobs', job);
  if (r.status !== 202) throw new Error(`submit: ${r.status} ${JSON.stringify(r.body)}`);
  const id = r.body.id;
  const context = await launchBrowser();
  const page = await context.newPage();
  await page.setViewportSize({ width: 1280, height: 800 });
  const con = watchConsole(page);
  const done = await waitJob(base, id, undefined, ms);
  if (done.status !== 'succeeded') throw new Error(`job ${id}: ${done.status} ${JSON.stringify(done.error)}`);
  const result = (await api(base, 'GET', `/api/v1/jobs/${id}/result`)).body;
  await page.goto(`${base}/#/jobs/${id}`);
  await page.waitForSelector(`[data-testid=job-view][data-id="${id}"][data-rendered=true]`, { timeout: 60000 });
  return { daemon, base, context, page, con, id, result };
}

export async function closeJobPage(f) {
  await f?.context?.close();
  await f?.daemon?.stop();
}

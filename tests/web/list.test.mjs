// list.test.mjs - the job list against a qcard started with --token and
// --token-read (every read needs a token): the page asks for the token and
// then lists and opens jobs; "Show older jobs" follows the API's next_cursor
// (30 jobs, 10 a page); jobs submitted together are told apart by their ids'
// random tails. Screenshots go to tests/artifacts/web/.
import { after, before, test } from 'node:test';
import assert from 'node:assert/strict';
import { api, formReady, launchBrowser, screenshot, startDaemon, waitJob, watchConsole } from './lib.mjs';

const WRITE = 'write-token-for-the-browser-tests';
const READ = 'read-token-for-the-browser-tests';
const N = 30;

let daemon;
let base;
let context;
let ids = []; // newest first, as the API lists them

before(async () => {
  daemon = await startDaemon({ args: ['--workers', '1', '--threads', '1', '--log-level', 'warn', '--token', WRITE, '--token-read', READ] });
  base = daemon.url;
  // 30 tiny benchmark jobs, unnamed, submitted together (a few ms each).
  const made = [];
  for (let i = 0; i < N; i++) {
    const r = await api(base, 'POST', '/api/v1/jobs', { problem: 'zdt1', robust: { particles: 2, budget: 4 } }, WRITE);
    assert.equal(r.status, 202, JSON.stringify(r.body));
    made.push(r.body.id);
  }
  context = await launchBrowser();
  await waitJob(base, made.at(-1), undefined, 60000, READ);
  const list = await api(base, 'GET', '/api/v1/jobs?limit=500', undefined, READ);
  ids = list.body.items.map((j) => j.id);
  assert.equal(ids.length, N);
});
after(async () => {
  await context?.close();
  await daemon?.stop();
});

test('under --token-read the page asks for the token, then lists the jobs and opens one', async () => {
  const page = await context.newPage();
  await page.setViewportSize({ width: 1280, height: 800 });
  const con = watchConsole(page);
  await page.goto(`${base}/#/`);
  const prompt = page.locator('.jobs-card [data-testid=token-prompt]');
  await prompt.waitFor();
  assert.match(await prompt.textContent(), /needs an API token/);
  assert.equal(await page.getByTestId('job-row').count(), 0);
  await formReady(page); // the form's defaults come from the open schema route
  await screenshot(page, 'home-token-prompt-1280x800.png', false);
  // From now on every API request carries the token, reads included.
  const seen = [];
  page.on('request', (r) => { if (r.url().includes('/api/v1/jobs')) seen.push(r.headers().authorization); });
  await prompt.getByTestId('token-input').fill(READ);
  await prompt.getByTestId('token-use').click();
  await page.locator('[data-testid=job-row]').first().waitFor();
  assert.ok(await prompt.isHidden());
  assert.equal(await page.inputValue('#f-token'), READ, 'the form\'s token field follows');
  assert.ok(seen.length > 0 && seen.every((a) => a === `Bearer ${READ}`), JSON.stringify(seen));
  await screenshot(page, 'home-token-1280x800.png', false);

  const id = ids[0];
  // The read token cannot write: Delete says so.
  const row = page.locator(`[data-testid=job-row][data-id="${id}"]`);
  await row.locator('[data-action=delete]').click();
  await row.locator('[data-action=delete]').click();
  await page.waitForFunction(() => /cannot write/.test(document.querySelector('[data-testid=list-message]').textContent));
  assert.equal((await api(base, 'GET', `/api/v1/jobs/${id}`, undefined, READ)).status, 200, 'not deleted');
  // The view of a job and its result, through the token.
  await page.locator(`[data-testid=job-row][data-id="${id}"] [data-testid=job-link]`).click();
  await page.waitForSelector(`[data-testid=job-view][data-id="${id}"][data-status=succeeded]`);
  await page.waitForSelector('[data-testid=download-json]:not(.disabled)');
  const href = await page.getAttribute('[data-testid=download-json]', 'href');
  assert.match(href, /^blob:/, 'with a token the result JSON is fetched by the page, not a bare link');
  const text = await page.evaluate(async (u) => (await fetch(u)).text(), href);
  assert.deepEqual(JSON.parse(text), (await api(base, 'GET', `/api/v1/jobs/${id}/result`, undefined, READ)).body);
  await page.getByTestId('pareto-plot').waitFor(); // the result is in the page (the plots are page.test's)

  con.check([
    { re: /Failed to load resource: the server responded with a status of 401/, times: 1 },
    { re: /Failed to load resource: the server responded with a status of 403/, times: 1 },
  ]);
  await page.close();
});

test('"Show older jobs" follows next_cursor: 30 jobs, 10 a page', async () => {
  const page = await context.newPage();
  await page.setViewportSize({ width: 1280, height: 800 });
  const con = watchConsole(page);
  await page.addInitScript((t) => localStorage.setItem('qcar.token', t), READ);
  const answers = [];
  page.on('response', async (r) => {
    const u = new URL(r.url());
    if (u.pathname === '/api/v1/jobs' && r.request().method() === 'GET') {
      answers.push({ limit: u.searchParams.get('limit'), cursor: u.searchParams.get('cursor'), body: await r.json() });
    }
  });
  await page.goto(`${base}/#/?limit=10`);
  const rows = page.locator('[data-testid=job-row]');
  const shown = () => rows.evaluateAll((els) => els.map((e) => e.dataset.id));
  await page.waitForFunction(() => document.querySelectorAll('[data-testid=job-row]').length === 10);
  assert.deepEqual(await shown(), ids.slice(0, 10));
  const more = page.getByTestId('list-more');
  assert.ok(await more.isVisible());
  await more.click();
  await page.waitForFunction(() => document.querySelectorAll('[data-testid=job-row]').length === 20);
  assert.deepEqual(await shown(), ids.slice(0, 20));
  await more.click();
  await page.waitForFunction(() => document.querySelectorAll('[data-testid=job-row]').length === 30);
  assert.deepEqual(await shown(), ids, 'all 30, in the API\'s order');
  await page.waitForFunction(() => document.querySelector('[data-testid=list-more]').hidden, null, { timeout: 5000 });
  assert.match(await page.getByTestId('list-count').textContent(), /^30 jobs shown$/);
  // Each request asked for 10; each later page for the cursor the one before returned.
  assert.ok(answers.every((a) => a.limit === '10'), JSON.stringify(answers.map((a) => a.limit)));
  const withCursor = answers.filter((a) => a.cursor);
  assert.ok(withCursor.length >= 2);
  const cursors = new Set(answers.map((a) => a.body.next_cursor).filter(Boolean));
  for (const a of withCursor) assert.ok(cursors.has(a.cursor), 'a cursor the API gave');
  assert.ok(answers.some((a) => a.cursor && !a.body.next_cursor), 'the last page had no next_cursor');
  con.check();
  await page.close();
});

test('jobs submitted together are told apart by their ids\' random tails', async () => {
  const page = await context.newPage();
  await page.setViewportSize({ width: 400, height: 800 });
  const con = watchConsole(page);
  await page.addInitScript((t) => localStorage.setItem('qcar.token', t), READ);
  await page.goto(`${base}/#/?limit=${N}`);
  await page.waitForFunction((n) => document.querySelectorAll('[data-testid=job-row]').length === n, N);
  // The ids' heads (their creation time) repeat: the old short id told nothing apart.
  assert.ok(new Set(ids.map((id) => id.slice(0, 8))).size < N / 2, 'jobs submitted together share the head of their ids');
  const rows = await page.$$eval('[data-testid=job-row]', (els) => els.map((e) => ({
    id: e.dataset.id, line: e.querySelector('.job-line').innerText.trim(),
    short: e.querySelector('[data-testid=job-short-id]').textContent, title: e.querySelector('[data-testid=job-short-id]').title,
  })));
  assert.equal(new Set(rows.map((r) => r.line)).size, N, 'every row reads differently');
  for (const r of rows) {
    assert.equal(r.short, `#${r.id.slice(-8)}`);
    assert.equal(r.title, r.id, 'the full id in the title');
    assert.match(r.line, /unnamed job/);
  }
  await screenshot(page, 'home-unnamed-400x800.png', false);
  con.check();
  await page.close();
});

// page.test.mjs - the result page in a real browser (Debian's chromium through
// playwright-core) against a real qcard on a loopback port with a temporary
// database: submit through the form, watch the list, read a job's view (plots,
// Table 2 against the API's numbers, downloads), validation errors beside
// their fields, a running job (progress, cancel, delete), a benchmark job, a
// failed job, the narrow layout and the console. Screenshots go to
// tests/artifacts/web/.
import { after, afterEach, before, test } from 'node:test';
import assert from 'node:assert/strict';
import {
  api, SMALL, assertPlotDrawn, assertShown, barsDrawn, formReady, hoverPoint, launchBrowser, noHorizontalOverflow, num6, plotText,
  screenshot, startDaemon, waitJob, watchConsole,
} from './lib.mjs';

let daemon;
let base;
let context;
const pages = [];

before(async () => {
  daemon = await startDaemon({ args: ['--workers', '2', '--threads', '2', '--log-level', 'warn'] });
  base = daemon.url;
  context = await launchBrowser();
});
after(async () => {
  await context?.close();
  await daemon?.stop();
});
afterEach(async () => {
  while (pages.length) await pages.pop().close();
});

async function openPage(width = 1280, height = 800) {
  const page = await context.newPage();
  pages.push(page);
  await page.setViewportSize({ width, height });
  const con = watchConsole(page);
  return { page, con };
}

test('submit a small job through the form, see it finish in the list, read its view', async () => {
  const { page, con } = await openPage(1280, 800);
  await page.goto(`${base}/`);
  assert.equal(await formReady(page), 'schema', 'the defaults come from GET /api/v1/schema/job');

  // The paper's defaults are filled in (schema/job.schema.json).
  const schema = (await api(base, 'GET', '/api/v1/schema/job')).body.properties;
  for (const v of ['css', 'kss', 'cs1', 'ks1']) {
    const [lo, hi] = schema.bounds.properties[v].default;
    assert.equal(Number(await page.inputValue(`#f-bounds-${v}-lo`)), lo, `${v} lower default`);
    assert.equal(Number(await page.inputValue(`#f-bounds-${v}-hi`)), hi, `${v} upper default`);
  }
  for (const k of ['cv', 'speed', 'ws_crit', 'reliability', 'seed']) {
    assert.equal(Number(await page.inputValue(`#f-${k}`)), schema[k].default, `${k} default`);
  }
  assert.equal(await page.inputValue('#f-road_class'), schema.road_class.default);

  // The paper's case (the card's default setup is the recommended preset).
  if (schema.preset) {
    assert.ok(await page.isChecked('[data-testid=preset-recommended]'), 'the recommended setup is the default');
    await page.check('[data-testid=preset-paper]');
  }
  await page.fill('#f-name', 'browser small job');
  await page.click('details.advanced > summary');
  await page.fill('[data-testid=advanced-editor]', JSON.stringify(SMALL, null, 1));
  await page.click('[data-testid=submit-button]');
  await page.getByTestId('submitted-link').waitFor();
  const id = await page.getAttribute('[data-testid=submit-status]', 'data-job-id');
  assert.match(id, /^[0-9a-f]{32}$/);

  // The list shows it first (newest first), then finished, with a full bar.
  const item = page.locator(`[data-testid=job-list] [data-testid=job-row][data-id="${id}"]`);
  await item.waitFor();
  await page.waitForSelector(`[data-testid=job-row][data-id="${id}"][data-status=succeeded]`, { timeout: 60000 });
  assert.equal(await page.locator('[data-testid=job-list] [data-testid=job-row]').first().getAttribute('data-id'), id);
  assert.equal(await item.getByTestId('job-link').textContent(), 'browser small job');
  assert.equal(await item.getByTestId('job-status').textContent(), 'succeeded');
  assert.match(await item.getByTestId('job-created').textContent(), /^\d{4}-\d\d-\d\d \d\d:\d\d:\d\d$/);
  assert.equal(await item.getByTestId('job-progress').getAttribute('aria-valuenow'), '100.0');
  assert.ok(await item.locator('[data-action=cancel]').isDisabled(), 'a finished job cannot be cancelled');
  assert.ok(await item.locator('[data-action=delete]').isEnabled());

  // What the form sent: its fields (the defaults) with the advanced fields merged in.
  const job = (await api(base, 'GET', `/api/v1/jobs/${id}?view=full`)).body;
  const s = job.spec;
  assert.equal(s.name, 'browser small job');
  assert.equal(s.problem, 'suspension');
  assert.deepEqual(s.bounds, { css: [1000, 4000], kss: [50000, 150000], cs1: [500, 2000], ks1: [10000, 40000] });
  assert.deepEqual([s.cv, s.road_class, s.speed, s.ws_crit, s.reliability, s.seed], [0.04, 'C', 20, 0.3, 0.9, 1]);
  assert.deepEqual([s.road.duration, s.robust.particles, s.robust.budget, s.deterministic.particles,
    s.deterministic.budget, s.monte_carlo.samples], [1, 10, 3000, 10, 2000, 500]);
  await screenshot(page, 'home-1280x800.png');

  // The job's view.
  await item.getByTestId('job-link').click();
  await page.waitForURL(`**/#/jobs/${id}`);
  await page.waitForSelector('[data-testid=job-view][data-rendered]');
  const result = (await api(base, 'GET', `/api/v1/jobs/${id}/result`)).body;
  const D = result.designs;
  for (const t of ['pareto-plot', 'hist-aw', 'hist-ws', 'convergence-plot']) await assertPlotDrawn(page, t);

  // Pareto front: every front point plus A and B; axis titles with units.
  const points = await page.locator('[data-testid=pareto-plot] .scatterlayer .point').count();
  assert.ok(points >= result.pareto.length + 2, `pareto-plot draws ${points} points for a front of ${result.pareto.length}`);
  const ptext = await plotText(page, 'pareto-plot');
  assert.match(ptext, /mean of aw \(m\/s²\)/);
  assert.match(ptext, /variance of aw \(\(m\/s²\)²\)/);
  const labels = await page.locator('[data-testid=pareto-plot] .scatterlayer .textpoint').allTextContents();
  assert.deepEqual(labels.sort(), ['A', 'B'], 'A and B are labelled on the front');

  // Histograms: the three designs on shared bins; ws_crit drawn on the ws plot.
  for (const t of ['hist-aw', 'hist-ws']) {
    const traces = await page.evaluate((tid) => document.querySelector(`[data-testid=${tid}]`)._fullData.map((d) => d.name), t);
    assert.deepEqual(traces, ['Reference', 'B (deterministic)', 'A (robust)'], `${t} traces`);
    assert.ok(await barsDrawn(page, t) > 10, `${t}: bars drawn`);
  }
  const shape = await page.evaluate(() => document.querySelector('[data-testid=hist-ws]')._fullLayout.shapes[0]);
  assert.equal(shape.x0, result.job.ws_crit);
  assert.equal(shape.x1, result.job.ws_crit);
  assert.equal(await page.locator('[data-testid=hist-ws] .shapelayer path').count(), 1, 'the ws_crit line is drawn');
  assert.match(await plotText(page, 'hist-ws'), /wscrit = 0\.3 m/);
  assert.match(await plotText(page, 'hist-aw'), /aw, weighted RMS seat acceleration \(m\/s²\)/);
  assert.match(await plotText(page, 'hist-ws'), /wsmax, maximum working space \(m\)/);
  // Shared edges: each histogram trace's bins are the result's edges.
  const centers = await page.evaluate(() => document.querySelector('[data-testid=hist-ws]')._fullData.map((d) => [...d.x]));
  const e = D.reference.histograms.ws.edges;
  for (const c of centers) assert.deepEqual(c, e.slice(0, -1).map((v, i) => (v + e[i + 1]) / 2));

  // Table 2: the same numbers as the API, at the precision shown.
  const rows = await page.$$eval('[data-testid=stats-table] tbody tr', (trs) => trs.map((tr) => tr.dataset.row));
  assert.deepEqual(rows, ['reference', 'deterministic', 'robust'], "rows in the paper's order");
  const cells = await page.$$eval('[data-testid=stats-table] td[data-stat]', (tds) => tds.map((td) => ({
    row: td.closest('tr').dataset.row, stat: td.dataset.stat, src: td.dataset.src, text: td.textContent.trim(),
    lo: td.querySelector('[data-bound=lo]')?.textContent, hi: td.querySelector('[data-bound=hi]')?.textContent,
  })));
  assert.equal(cells.length, 3 * 11);
  for (const c of cells) {
    const d = D[c.row];
    const where = `${c.row} ${c.stat} ${c.src}`;
    if (c.stat === 'p_fail_ci') {
      assertShown(c.lo, d.monte_carlo.p_fail_ci[0] * 100, `${where} lower`);
      assertShown(c.hi, d.monte_carlo.p_fail_ci[1] * 100, `${where} upper`);
      continue;
    }
    const v = (c.src === 'mc' ? d.monte_carlo : d.taylor)[c.stat];
    assertShown(c.text, c.stat === 'p_fail' ? v * 100 : v, where, c.stat === 'p_fail' ? 2 : 4);
  }
  const thead = await page.locator('[data-testid=stats-table] thead').textContent();
  for (const t of ['Failure probability [%]', 'μ(aw) [m/s²]', 'σ(aw) [m/s²]', 'μ(ws) [m]', 'σ(ws) [m]', 'MC', 'Taylor', '95 % interval']) {
    assert.ok(thead.includes(t), `table head has "${t}": ${thead}`);
  }

  // Hover: B (off the front, at its Taylor moments) and A show their design variables.
  await page.evaluate(() => window.scrollTo(0, 0));
  for (const [name, key] of [['B (deterministic)', 'deterministic'], ['A (robust)', 'robust']]) {
    const text = await hoverPoint(page, 'pareto-plot', name);
    assert.match(text, key === 'robust' ? /A \(robust\)|front point \d+/ : /B \(deterministic\)/);
    for (const v of ['css', 'kss', 'cs1', 'ks1']) assert.ok(text.includes(`${v} = ${num6(D[key].design[v])}`), `${name} hover: ${v} in "${text}"`);
    assert.match(text, /ws: μ = \d\.\d{4} m, σ = \d\.\d{4} m/);
    assert.match(text, /reliability = \d+\.\d\d %/);
  }
  await page.mouse.move(5, 5);

  // Zoom: a box drag narrows both axes; double-click resets.
  const range = () => page.evaluate(() => {
    const fl = document.querySelector('[data-testid=pareto-plot]')._fullLayout;
    return [[...fl.xaxis.range], [...fl.yaxis.range]];
  });
  const before0 = await range();
  const area = await page.locator('[data-testid=pareto-plot] .nsewdrag').first().boundingBox();
  await page.mouse.move(area.x + area.width * 0.3, area.y + area.height * 0.3);
  await page.mouse.down();
  await page.mouse.move(area.x + area.width * 0.6, area.y + area.height * 0.6, { steps: 6 });
  await page.mouse.up();
  await page.waitForFunction((r) => {
    const fl = document.querySelector('[data-testid=pareto-plot]')._fullLayout;
    return fl.xaxis.range[1] - fl.xaxis.range[0] < (r[0][1] - r[0][0]) * 0.5;
  }, before0);
  const zoomed = await range();
  assert.ok(zoomed[1][1] - zoomed[1][0] < (before0[1][1] - before0[1][0]) * 0.5, 'y zoomed too');
  await page.mouse.dblclick(area.x + area.width * 0.5, area.y + area.height * 0.5);
  // Back to the autorange (the two panels share x: its padding may differ from
  // the first draw's in the 5th digit).
  await page.waitForFunction((r) => {
    const fl = document.querySelector('[data-testid=pareto-plot]')._fullLayout;
    const tol = (r[0][1] - r[0][0]) * 1e-3;
    return fl.xaxis.autorange && Math.abs(fl.xaxis.range[0] - r[0][0]) < tol && Math.abs(fl.xaxis.range[1] - r[0][1]) < tol;
  }, before0);
  await page.mouse.move(2, 2); // off the plots: no hover label or mode bar in the screenshots

  // The σ button plots the standard deviation instead of the variance, and back.
  await page.click('[data-ymode=std]');
  await page.waitForFunction(() => document.querySelector('[data-testid=pareto-plot]')._fullLayout.yaxis.title.text.startsWith('σ'));
  const ys = await page.evaluate(() => [...document.querySelector('[data-testid=pareto-plot]')._fullData[0].y]);
  const feasible = result.pareto.filter((p) => p.feasible !== false);
  assert.deepEqual(ys, feasible.map((p) => p.aw_std));
  assert.match(await plotText(page, 'pareto-plot'), /σ of aw \(m\/s²\)/);
  await page.click('[data-ymode=var]');
  await page.waitForFunction(() => document.querySelector('[data-testid=pareto-plot]')._fullLayout.yaxis.title.text.startsWith('f'));

  // Downloads: the result JSON from the API, the front as CSV made in the page.
  const jsonHref = await page.getAttribute('[data-testid=download-json]', 'href');
  assert.equal(jsonHref, `/api/v1/jobs/${id}/result`);
  assert.ok(await page.getAttribute('[data-testid=download-json]', 'download'));
  const csvHref = await page.getAttribute('[data-testid=download-csv]', 'href');
  assert.match(await page.getAttribute('[data-testid=download-csv]', 'download'), /\.csv$/);
  const csv = await page.evaluate(async (u) => (await fetch(u)).text(), csvHref);
  const lines = csv.trim().split(/\r\n/);
  assert.equal(lines[0], 'index,css,kss,cs1,ks1,f1,f2,aw_std,ws_mean,ws_std,reliability,feasible,chosen');
  assert.equal(lines.length, result.pareto.length + 1);
  lines.slice(1).forEach((line, i) => {
    const c = line.split(',');
    const p = result.pareto[i];
    assert.deepEqual(c.slice(1, 11).map(Number), [p.design.css, p.design.kss, p.design.cs1, p.design.ks1,
      p.f1, p.f2, p.aw_std, p.ws_mean, p.ws_std, p.reliability]);
    assert.equal(c[12], i === D.robust.front_index ? 'A' : '');
  });

  // Settings and cost.
  assert.ok((await page.getByTestId('job-cost').textContent()).includes(result.cost.simulations.toLocaleString('en-US')));
  const settings = await page.getByTestId('job-settings').textContent();
  assert.ok(settings.includes('10 particles, budget 3,000 simulations'), settings);
  assert.ok(settings.includes('500 samples (lhs), 40 bins'), settings);
  await page.evaluate(() => window.scrollTo(0, 0));
  await screenshot(page, 'job-1280x800.png');
  await screenshot(page, 'job-1280x800-first-screen.png', false);

  // Narrow window: one column, plots redrawn to fit, nothing past the right edge.
  await page.setViewportSize({ width: 400, height: 800 });
  await page.waitForFunction(() => [...document.querySelectorAll('.plot svg.main-svg:first-child')]
    .every((s) => s.getBoundingClientRect().width <= window.innerWidth - 10), null, { timeout: 10000 })
    .catch(() => {}); // the overflow check below says what did not fit
  await page.waitForTimeout(300); // Plotly's responsive relayout
  for (const t of ['pareto-plot', 'hist-aw', 'hist-ws', 'convergence-plot']) await assertPlotDrawn(page, t);
  await noHorizontalOverflow(page, 'job view at 400 px');
  await screenshot(page, 'job-400x800.png');
  await page.goto(`${base}/#/`);
  await formReady(page);
  await page.locator(`[data-testid=job-row][data-id="${id}"]`).waitFor();
  await noHorizontalOverflow(page, 'job list at 400 px');
  await screenshot(page, 'home-400x800.png');
  con.check();
});

test('a bad field shows the API error beside it; fixing it submits', async () => {
  const { page, con } = await openPage(1280, 800);
  await page.goto(`${base}/`);
  await formReady(page);
  const jobsBefore = (await api(base, 'GET', '/api/v1/jobs?limit=500')).body.items.length;

  await page.fill('#f-speed', '-5');
  await page.fill('#f-bounds-ks1-lo', '50000'); // above its upper bound 40000
  await page.click('details.advanced > summary');
  await page.fill('[data-testid=advanced-editor]', '{"robust": {"budget": 10}}');
  const answer = page.waitForResponse((r) => r.url() === `${base}/api/v1/jobs` && r.request().method() === 'POST');
  await page.click('[data-testid=submit-button]');
  const res = await answer;
  assert.equal(res.status(), 400);
  assert.match(res.headers()['content-type'], /^application\/problem\+json/);
  const problem = await res.json();
  const byPath = Object.fromEntries(problem.errors.map((e) => [e.path, e.message]));
  assert.ok(byPath['/speed'] && byPath['/bounds/ks1'] && byPath['/robust/budget'], JSON.stringify(problem.errors));
  // The API says the same of speed = -5 alone.
  const alone = await api(base, 'POST', '/api/v1/jobs', { speed: -5 });
  assert.equal(alone.status, 400);
  assert.equal(alone.body.errors.find((e) => e.path === '/speed').message, byPath['/speed']);

  // Beside speed, beside the ks1 bounds, and the one not on the form beside the advanced editor.
  const speedErr = page.locator('.field[data-path="/speed"] [data-error-for="/speed"]');
  await speedErr.waitFor();
  assert.equal(await speedErr.textContent(), byPath['/speed']);
  assert.equal(await page.getAttribute('#f-speed', 'aria-invalid'), 'true');
  const ib = await page.locator('#f-speed').boundingBox();
  const eb = await speedErr.boundingBox();
  assert.ok(eb.y >= ib.y + ib.height - 1 && eb.y - (ib.y + ib.height) < 40 && Math.abs(eb.x - ib.x) < 5,
    `the speed error sits right under the speed input (${JSON.stringify({ ib, eb })})`);
  const ksErr = page.locator('.bound-row[data-path="/bounds/ks1"] [data-error-for="/bounds/ks1"]');
  assert.equal(await ksErr.textContent(), byPath['/bounds/ks1']);
  assert.equal(await page.getAttribute('#f-bounds-ks1-lo', 'aria-invalid'), 'true');
  assert.equal(await page.getAttribute('#f-bounds-ks1-hi', 'aria-invalid'), 'true');
  const advErr = page.locator('details.advanced [data-error-for=advanced]');
  assert.equal(await advErr.textContent(), `/robust/budget: ${byPath['/robust/budget']}`);
  for (const other of ['/ws_crit', '/cv', '/bounds/css', '/seed']) {
    assert.ok(await page.locator(`[data-error-for="${other}"]`).isHidden(), `no error beside ${other}`);
  }
  assert.match(await page.getByTestId('submit-status').textContent(), /Not submitted/);
  assert.equal((await api(base, 'GET', '/api/v1/jobs?limit=500')).body.items.length, jobsBefore, 'no job was stored');
  await screenshot(page, 'form-errors-1280x800.png');

  // Fix the fields: the errors go and the job is accepted.
  await page.fill('#f-speed', '20');
  await page.fill('#f-bounds-ks1-lo', '10000');
  await page.fill('[data-testid=advanced-editor]', JSON.stringify({ ...SMALL, name: 'fixed' }));
  await page.click('[data-testid=submit-button]');
  await page.getByTestId('submitted-link').waitFor();
  assert.equal(await page.locator('.field-error:not([hidden])').count(), 0);
  assert.equal(await page.locator('[aria-invalid=true]').count(), 0);
  // The browser reports the one 400 answer itself; nothing else may reach the console.
  con.check([{ re: /Failed to load resource: the server responded with a status of 400/, times: 1 }]);
});

test('a running job shows its phase and progress; cancel and delete from the page', async () => {
  const long = await api(base, 'POST', '/api/v1/jobs', { name: 'browser long job', robust: { budget: 19000000 } });
  assert.equal(long.status, 202);
  const id = long.body.id;
  const { page, con } = await openPage(1280, 800);
  // The list follows it live: status, phase and a growing bar.
  await page.goto(`${base}/`);
  const row = page.locator(`[data-testid=job-row][data-id="${id}"]`);
  await page.waitForSelector(`[data-testid=job-row][data-id="${id}"][data-status=running]`, { timeout: 20000 });
  await page.waitForFunction((jid) => Number(document.querySelector(`[data-testid=job-row][data-id="${jid}"] [data-testid=job-progress]`)
    .getAttribute('aria-valuenow')) >= 0.5, id, { timeout: 30000 });
  assert.match(await row.getByTestId('job-phase').textContent(), /^robust optimisation/);
  assert.match(await row.getByTestId('job-percent').textContent(), /^\d+ %$/);
  assert.ok(await row.locator('[data-action=cancel]').isEnabled());
  assert.ok(await row.locator('[data-action=delete]').isDisabled(), 'a running job cannot be deleted');
  // The view polls the light resource; the spec (?view=full) is read once.
  const gets = [];
  page.on('request', (r) => {
    const u = new URL(r.url());
    if (r.method() === 'GET' && u.pathname === `/api/v1/jobs/${id}`) gets.push(u.search);
  });
  await row.getByTestId('job-link').click();
  await page.waitForSelector('[data-testid=job-view][data-status=running]', { timeout: 20000 });
  const panel = page.getByTestId('job-progress-panel');
  await panel.waitFor();
  await page.waitForFunction(() => Number(document.querySelector('[data-testid=job-progress-counts]')?.dataset.fraction) > 0);
  assert.equal(await page.getAttribute('[data-testid=job-phase]', 'data-phase'), 'robust');
  assert.match(await page.getByTestId('job-phase').textContent(), /Running: robust optimisation/);
  assert.match(await page.getByTestId('job-progress-counts').textContent(), /^\d+\.\d % · [\d,]+ of [\d,]+ simulations$/);
  // The settings card's compute time follows the head's (both from the polled resource).
  await page.waitForFunction(() => {
    const dt = [...document.querySelectorAll('.job-meta-block dt')].find((d) => d.textContent === 'compute time');
    const head = dt?.nextElementSibling?.textContent;
    return head && head !== '—' && document.querySelector('[data-testid=cost-run-time]')?.textContent === head;
  });
  // Why the bar may jump: the budget is an upper bound, phases can end early.
  assert.match(await page.getByTestId('progress-note').textContent(), /upper bound.*stop/);
  assert.match(await page.getAttribute('[data-testid=job-progress]', 'title'), /upper bound/);
  // The bar and the counts show the API's fraction (read before ours, so at most ours).
  const [fraction, valuenow] = await page.evaluate(() => [
    Number(document.querySelector('[data-testid=job-progress-counts]').dataset.fraction),
    document.querySelector('[data-testid=job-progress]').getAttribute('aria-valuenow')]);
  const now = (await api(base, 'GET', `/api/v1/jobs/${id}`)).body;
  assert.ok(fraction > 0 && fraction <= now.progress.fraction, `page ${fraction} against the API's ${now.progress.fraction}`);
  assert.equal(valuenow, (fraction * 100).toFixed(1));
  assert.ok(await page.locator('.job-head [data-action=delete]').isDisabled());
  await screenshot(page, 'job-running-1280x800.png', false);

  await page.click('.job-head [data-action=cancel]');
  await page.waitForSelector('[data-testid=job-view][data-status=cancelled]', { timeout: 15000 });
  assert.match(await page.getByTestId('job-error').textContent(), /cancelled/);
  assert.ok(await panel.isHidden());
  assert.equal((await api(base, 'GET', `/api/v1/jobs/${id}`)).body.status, 'cancelled');
  assert.equal(gets.filter((q) => q === '?view=full').length, 1, `one full read: ${gets}`);
  assert.ok(gets.filter((q) => q === '').length >= 2, `polled light: ${gets}`);

  // Delete from the list: the first click arms, the second deletes.
  await page.click('nav.crumbs a');
  const item = page.locator(`[data-testid=job-row][data-id="${id}"]`);
  await item.waitFor();
  assert.equal(await item.getAttribute('data-status'), 'cancelled');
  await item.locator('[data-action=delete]').click();
  assert.equal(await item.locator('[data-action=delete]').textContent(), 'Really delete?');
  await item.locator('[data-action=delete]').click();
  await item.waitFor({ state: 'detached' });
  assert.equal((await api(base, 'GET', `/api/v1/jobs/${id}`)).status, 404);
  con.check();
});

test('a benchmark job shows its front and indicators without the Monte Carlo parts', async () => {
  const sub = await api(base, 'POST', '/api/v1/jobs', { name: 'browser zdt1', problem: 'zdt1', robust: { particles: 20, budget: 2000 } });
  assert.equal(sub.status, 202);
  const id = sub.body.id;
  assert.equal((await waitJob(base, id)).status, 'succeeded');
  const result = (await api(base, 'GET', `/api/v1/jobs/${id}/result`)).body;
  const { page, con } = await openPage(1280, 800);
  await page.goto(`${base}/#/jobs/${id}`);
  await page.waitForSelector('[data-testid=job-view][data-rendered]');
  await assertPlotDrawn(page, 'pareto-plot');
  await assertPlotDrawn(page, 'convergence-plot');
  const traces = await page.evaluate(() => document.querySelector('[data-testid=pareto-plot]')._fullData.map((d) => d.name));
  assert.deepEqual(traces, ['true front (zdt1)', `front (${result.pareto.length} points)`]);
  assert.ok(await page.locator('[data-testid=pareto-plot] .scatterlayer .point').count() >= result.pareto.length);
  assertShown(await page.getByTestId('igd').textContent(), result.indicators.igd, 'igd', 4);
  assertShown(await page.getByTestId('hypervolume').textContent(), result.indicators.hypervolume, 'hypervolume', 4);
  // The convergence on the indicator's scale, with the true front's hypervolume (2/3 for zdt1).
  const conv = await page.evaluate(() => { const gd = document.querySelector('[data-testid=convergence-plot]');
    return { y: [...gd._fullData[0].y], shape: gd._fullLayout.shapes[0]?.y0 }; });
  assert.deepEqual(conv.y, result.history.map((r) => r.hypervolume));
  assert.equal(conv.shape, 2 / 3);
  assert.match(await plotText(page, 'convergence-plot'), /true front 0\.6667/);
  assert.match(await page.getByTestId('indicators').textContent(), new RegExp(`front size${result.indicators.front_size}`));
  for (const t of ['hist-aw', 'hist-ws', 'stats-table', 'designs-table']) {
    assert.equal(await page.getByTestId(t).count(), 0, `no ${t} for a benchmark`);
  }
  const csv = await page.evaluate(async () => (await fetch(document.querySelector('[data-testid=download-csv]').href)).text());
  assert.ok(csv.startsWith('index,f1,f2,x1,x2,'), csv.slice(0, 80));
  await screenshot(page, 'job-benchmark-1280x800.png');
  con.check();
});

test('a failed job shows its error', async () => {
  // A real job's resource, answered to the page as failed (the daemon has no
  // way to make a job fail on purpose).
  const sub = await api(base, 'POST', '/api/v1/jobs', { name: 'browser failed job', ...SMALL });
  const real = await waitJob(base, sub.body.id);
  const failed = {
    ...real, status: 'failed', progress: { phase: 'robust', fraction: 0.4, simulations: 1200, budget: 3000 },
    error: { code: 'numeric', message: 'a_w is not finite at css=1000 kss=50000 cs1=500 ks1=10000' },
  };
  const { page, con } = await openPage(1280, 800);
  await page.route(`${base}/api/v1/jobs/${real.id}`, (route) =>
    route.fulfill({ status: 200, contentType: 'application/json', body: JSON.stringify(failed) }));
  await page.goto(`${base}/#/jobs/${real.id}`);
  await page.waitForSelector('[data-testid=job-view][data-status=failed]');
  assert.equal(await page.getByTestId('job-error-code').textContent(), 'numeric');
  assert.equal(await page.getByTestId('job-error-message').textContent(), failed.error.message);
  assert.equal(await page.locator('.job-head [data-testid=job-status]').textContent(), 'failed');
  assert.ok(await page.getByTestId('job-progress-panel').isHidden());
  assert.equal(await page.getByTestId('pareto-plot').count(), 0);
  assert.ok(await page.locator('.job-head [data-action=delete]').isEnabled());
  assert.ok(await page.getByTestId('job-settings').isVisible(), 'the settings of a failed job are shown');
  con.check();
});

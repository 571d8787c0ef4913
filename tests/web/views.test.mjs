// views.test.mjs - a succeeded job's view beyond the basics (page.test.mjs),
// in a real browser against a real qcard: the front's hover and feasibility
// (the reliability panel, infeasible points, the note on B), one hypervolume
// scale, the warnings of an infeasible result, the parallel coordinates with
// box selection and hover, the evaluate panel, Clone, and the compare view of a
// ws_crit sweep, with screenshots at 1280 and 400 px (tests/artifacts/web/).
// One browser page serves the tests in turn (Plotly.js starts once).
import { after, before, test } from 'node:test';
import assert from 'node:assert/strict';
import {
  api, SMALL, assertPlotDrawn, assertShown, formReady, hoverPoint, launchBrowser, noHorizontalOverflow, num6, plotText, plotsFit,
  screenshot, startDaemon, waitJob, watchConsole,
} from './lib.mjs';

let daemon;
let base;
let context;
let page;
let con;
const jobs = {}; // name -> { id, job, result }

before(async () => {
  daemon = await startDaemon({ args: ['--workers', '2', '--threads', '2', '--log-level', 'warn'] });
  base = daemon.url;
  // A ws_crit sweep of three small jobs: 0.29, 0.30 (the default), 0.31.
  const specs = { s29: { ws_crit: 0.29 }, s30: {}, s31: { ws_crit: 0.31 } };
  const ids = {};
  for (const [k, extra] of Object.entries(specs)) {
    const r = await api(base, 'POST', '/api/v1/jobs', { name: `sweep ${k}`, ...SMALL, ...extra });
    assert.equal(r.status, 202);
    ids[k] = r.body.id;
  }
  context = await launchBrowser();
  page = await context.newPage();
  await page.setViewportSize({ width: 1280, height: 800 });
  con = watchConsole(page);
  for (const [k, id] of Object.entries(ids)) {
    assert.equal((await waitJob(base, id)).status, 'succeeded');
    // The full resource: GET /jobs/{id} alone is the light one (no spec).
    const job = (await api(base, 'GET', `/api/v1/jobs/${id}?view=full`)).body;
    jobs[k] = { id, job, result: (await api(base, 'GET', `/api/v1/jobs/${id}/result`)).body };
  }
});
after(async () => {
  await context?.close();
  await daemon?.stop();
});

// The evaluate panel's answer: not one of the view's own evaluations (the
// frequency responses and the series, sent when it opens).
const panelAnswer = () => page.waitForResponse((r) => r.url() === `${base}/api/v1/evaluate` &&
  !/"response":true|"series":true/.test(r.request().postData() ?? ''));

async function openJob(id) {
  // Through another route, so that the view is made afresh even when it is
  // the one shown (the same URL would not navigate).
  await page.goto(`${base}/#/none`);
  await page.goto(`${base}/#/jobs/${id}`);
  await page.waitForSelector(`[data-testid=job-view][data-id="${id}"][data-rendered=true]`, { timeout: 60000 });
  await assertPlotDrawn(page, 'pareto-plot');
}
const gdData = (testid) => page.evaluate((t) => document.querySelector(`[data-testid=${t}]`)._fullData.map((d) => ({
  name: d.name, x: d.x ? [...d.x] : null, y: d.y ? [...d.y] : null, yaxis: d.yaxis, selectedpoints: d.selectedpoints ?? null,
  symbol: d.marker?.symbol,
})), testid);

test('the front: each point\'s own numbers on hover, the reliability panel, B explained on the plot', async () => {
  const { id, result } = jobs.s30;
  const P = result.pareto;
  const D = result.designs;
  await openJob(id);
  // Every front point hovers with its own μ(a_w) (= its f1), not a dash.
  const F = P.map((p, i) => i).filter((i) => P[i].feasible !== false);
  const front = `robust front (${F.length})`;
  for (const k of [F.length - 1, Math.floor(F.length / 2)]) {
    const text = await hoverPoint(page, 'pareto-plot', front, k);
    // (the point hovered, or a neighbour drawn on top of it: each says its own numbers)
    const i = Number(/front point (\d+)/.exec(text)?.[1]);
    assert.ok(Math.abs(F.indexOf(i) - k) <= 1, text);
    assert.ok(text.includes(`μ(aw) = ${P[i].f1.toFixed(4)} m/s²`), `front point ${i}: ${text}`);
    assert.ok(!text.includes('μ(aw) = —'), text);
    assert.ok(text.includes(`css = ${num6(P[i].design.css)}`), text);
    assert.match(text, /meets the reliability target \(≥ 90 %\)/);
  }
  await page.mouse.move(2, 2);

  // The lower panel: every design's reliability against the required one.
  const traces = await gdData('pareto-plot');
  const lower = traces.filter((t) => t.yaxis === 'y2');
  const frontLow = lower.find((t) => t.name === front);
  assert.deepEqual(frontLow.y, F.map((i) => P[i].reliability * 100));
  const bLow = lower.find((t) => t.name === 'B (deterministic)');
  const bRel = (1 - D.deterministic.taylor.p_fail) * 100;
  assert.equal(bLow.y[0], bRel);
  assert.ok(bRel < 90, `B is below the reliability target (${bRel} %)`);
  const layout = await page.evaluate(() => {
    const fl = document.querySelector('[data-testid=pareto-plot]')._fullLayout;
    return { shapes: fl.shapes.map((s) => ({ yref: s.yref, y0: s.y0 })), notes: fl.annotations.map((a) => a.text),
      y2: fl.yaxis2.title.text };
  });
  assert.deepEqual(layout.shapes, [{ yref: 'y2', y0: 90 }], 'the dashed line at the required 90 %');
  assert.match(layout.y2, /reliability/);
  const bNote = layout.notes.find((t) => t.includes('■ B'));
  const pf = D.deterministic.taylor.p_fail * 100;
  assert.ok(bNote.includes(`≈ ${Math.round(pf)} %`), bNote);
  assert.match(bNote, /violates the reliability target \(P<sub>f<\/sub> ≤ 10 %\)/);
  const drawn = await plotText(page, 'pareto-plot');
  assert.match(drawn, /violates the reliability target/);
  assert.match(drawn, /required 90 %: below is infeasible/);
  // B hovers as off the constraint too.
  const bText = await hoverPoint(page, 'pareto-plot', 'B (deterministic)');
  assert.match(bText, /violates the reliability target/);
  await page.mouse.move(2, 2);

  // One hypervolume scale on the page: the indicator says which it is, the
  // convergence curve is relative to its last iteration.
  assert.match(await page.getByTestId('indicators').textContent(), /hypervolume \(own scale\)/);
  assertShown(await page.getByTestId('hypervolume').textContent(), result.indicators.hypervolume, 'hypervolume', 4);
  const conv = (await gdData('convergence-plot'))[0];
  const last = result.history.at(-1).hypervolume;
  assert.deepEqual(conv.y, result.history.map((r) => (r.hypervolume / last) * 100));
  assert.equal(conv.y.at(-1), 100);
  assert.match(await plotText(page, 'convergence-plot'), /hypervolume \(% of last\)/);
  assert.match(await page.getByTestId('hypervolume-scale').textContent(), /another scale/);
  // A normal result: no warnings banner.
  assert.ok(await page.getByTestId('warnings').isHidden());
  con.check();
  con.clear();
});

test('an infeasible result shows its warnings and marks its infeasible points', async () => {
  // The daemon cannot produce an infeasible result with warnings yet (the
  // result document is gaining "feasible" and "warnings" in parallel): the
  // test answers the page's /result with a real result plus those fields and
  // two front points made infeasible.
  const { id, result } = jobs.s29;
  const doctored = structuredClone(result);
  doctored.feasible = false;
  doctored.warnings = [
    { code: 'infeasible', message: 'no design reaches the reliability 0.9 (best 0.85)' },
    { code: 'budget', message: 'the robust optimizer spent its budget before its archive settled' },
  ];
  // The two front points most isolated on the plot (objectives scaled to the
  // front's range), A excepted: a hover on one of them cannot land on a
  // neighbour drawn at nearly the same pixel (the high-mean end of this front
  // has points 0.0002 m/s² apart, which made the hover test flaky).
  const P = result.pareto;
  const span = (k) => Math.max(...P.map((q) => q[k])) - Math.min(...P.map((q) => q[k])) || 1;
  const s1 = span('f1'), s2 = span('f2');
  const gap = (i) => Math.min(...P.map((q, j) => (j === i ? Infinity
    : Math.hypot((q.f1 - P[i].f1) / s1, (q.f2 - P[i].f2) / s2))));
  const bad = P.map((_, i) => i).filter((i) => i !== result.designs.robust.front_index)
    .sort((i, j) => gap(j) - gap(i)).slice(0, 2).sort((i, j) => i - j);
  assert.ok(!bad.includes(result.designs.robust.front_index));
  for (const i of bad) Object.assign(doctored.pareto[i], { feasible: false, reliability: 0.85 });
  const url = `${base}/api/v1/jobs/${id}/result`;
  await page.route(url, (route) => route.fulfill({ status: 200, contentType: 'application/json', body: JSON.stringify(doctored) }));
  try {
    await openJob(id);
    const banner = page.getByTestId('warnings');
    await banner.waitFor();
    const text = await banner.textContent();
    assert.match(text, /No design meets the reliability target/);
    for (const w of doctored.warnings) assert.ok(text.includes(w.message) && text.includes(w.code), text);
    assert.equal(await banner.getAttribute('role'), 'alert');
    const box = await banner.boundingBox();
    assert.ok(box.y < 400, 'the banner is in the first screen, in the head');

    const traces = await gdData('pareto-plot');
    const inf = traces.filter((t) => t.name === 'infeasible (2)');
    assert.equal(inf.length, 2, 'infeasible points in both panels');
    assert.equal(inf[0].symbol, 'circle-open');
    assert.deepEqual(inf.find((t) => t.yaxis === 'y2').y, [85, 85]);
    const hover = await hoverPoint(page, 'pareto-plot', 'infeasible (2)', 1);
    assert.ok(bad.some((i) => hover.includes(`front point ${i} (infeasible)`)), hover);
    assert.match(hover, /violates the reliability target/);
    await page.mouse.move(2, 2);
    await screenshot(page, 'job-infeasible-1280x800.png', false);

    // Only warnings (feasible true): the banner lists them; neither field: no banner.
    doctored.feasible = true;
    doctored.warnings = [{ code: 'budget', message: 'the robust optimizer spent its budget' }];
    await page.goto(`${base}/#/none`);
    await page.goto(`${base}/#/jobs/${id}`);
    await banner.waitFor();
    assert.match(await banner.textContent(), /A warning about this result.*budget.*spent its budget/);
  } finally {
    await page.unroute(url);
  }
  con.check();
  con.clear();
});

test('parallel coordinates of the front: a box selects designs, highlighted on the front; hover shows a design', async () => {
  const { id, result } = jobs.s30;
  const P = result.pareto;
  const ai = result.designs.robust.front_index;
  await openJob(id);
  await assertPlotDrawn(page, 'front-parcoords');
  // One axis per variable, with its unit.
  const drawn = await plotText(page, 'front-parcoords');
  for (const l of ['css(N·s/m)', 'kss(N/m)', 'cs1(N·s/m)', 'ks1(N/m)', 'f1 = μ(aw)(m/s²)', 'f2 = var(aw)((m/s²)²)', 'μ(ws)(m)', 'reliability(%)']) {
    assert.ok(drawn.includes(l), `axis "${l}" in ${drawn}`);
  }
  // Each design crosses each axis at its value, on the axis's own scale (the front's range).
  const markers = (await gdData('front-parcoords')).find((t) => t.name === 'designs');
  const cols = [(p) => p.design.css, (p) => p.design.kss, (p) => p.design.cs1, (p) => p.design.ks1, (p) => p.f1, (p) => p.f2,
    (p) => p.ws_mean, (p) => p.reliability * 100];
  cols.forEach((f, k) => {
    const v = P.map(f);
    const lo = Math.min(...v);
    const hi = Math.max(...v);
    P.forEach((p, i) => assert.ok(Math.abs(markers.y[i * 8 + k] - (f(p) - lo) / (hi - lo)) < 1e-12, `design ${i} axis ${k}`));
  });
  assert.match(await page.getByTestId('parcoords-status').textContent(), new RegExp(`^${P.length} designs`));

  // Hover: a marker tells its design.
  const i = P.length - 1;
  const tip = await hoverPoint(page, 'front-parcoords', 'designs', i * 8);
  assert.ok(tip.includes(`front point ${i}`) && tip.includes(`css = ${num6(P[i].design.css)}`) &&
    tip.includes(`μ(aw) = ${P[i].f1.toFixed(4)} m/s²`), tip);
  const tipA = await hoverPoint(page, 'front-parcoords', 'designs', ai * 8 + 7);
  assert.ok(tipA.includes(`front point ${ai} (A)`) && tipA.includes(`reliability = ${(P[ai].reliability * 100).toFixed(2)} %`), tipA);

  // Select: a box over the upper half of the css axis.
  const box = await page.evaluate(() => {
    const gd = document.querySelector('[data-testid=front-parcoords]');
    const fl = gd._fullLayout;
    const r = gd.getBoundingClientRect();
    const px = (x) => r.left + fl.xaxis._offset + fl.xaxis.l2p(x);
    const py = (y) => r.top + fl.yaxis._offset + fl.yaxis.l2p(y);
    return { x0: px(-0.25), x1: px(0.25), y0: py(1.03), y1: py(0.45) };
  });
  // (from the right of the axis: its tick labels are on its left)
  await page.mouse.move(box.x1, box.y0);
  await page.mouse.down();
  await page.mouse.move(box.x0, box.y1, { steps: 8 });
  await page.mouse.up();
  await page.waitForFunction(() => document.querySelector('[data-testid=front-parcoords]').dataset.selected);
  const [sel, selected] = await page.evaluate(() => {
    const gd = document.querySelector('[data-testid=front-parcoords]');
    return [gd.layout.selections[0], gd.dataset.selected.split(',').map(Number)];
  });
  const [ylo, yhi] = [Math.min(sel.y0, sel.y1), Math.max(sel.y0, sel.y1)];
  const cssV = P.map(cols[0]);
  const cmin = Math.min(...cssV);
  const cmax = Math.max(...cssV);
  const expected = P.map((p, j) => j).filter((j) => {
    const y = (cssV[j] - cmin) / (cmax - cmin);
    return y >= ylo && y <= yhi;
  });
  assert.ok(expected.length > 0 && expected.length < P.length, `the box keeps some designs (${expected})`);
  assert.deepEqual(selected, expected);
  assert.match(await page.getByTestId('parcoords-status').textContent(), new RegExp(`^${expected.length} of ${P.length} designs selected`));
  // The front plot shows exactly those at full strength (both panels).
  await page.waitForFunction(() => document.querySelector('[data-testid=pareto-plot]')._fullData[0].selectedpoints);
  const front = await gdData('pareto-plot');
  const feasibleIdx = P.map((p, j) => j).filter((j) => P[j].feasible !== false);
  const want = feasibleIdx.map((j, k) => (expected.includes(j) ? k : -1)).filter((k) => k >= 0);
  assert.deepEqual(front[0].selectedpoints, want);
  assert.deepEqual(front.find((t) => t.yaxis === 'y2').selectedpoints, want);
  const bright = await page.evaluate(() => [...document.querySelectorAll('[data-testid=pareto-plot] .subplot.xy .scatterlayer .trace:first-child .point')]
    .map((p) => Number(getComputedStyle(p).opacity)));
  assert.equal(bright.filter((o) => o > 0.9).length, want.length, `bright points ${bright}`);
  // The selected designs' lines are drawn bold, the box stays.
  const lines = (await gdData('front-parcoords')).find((t) => t.name === 'lines picked' || t.name === 'lines A');
  assert.ok(lines, 'the selected lines are drawn');
  assert.equal(await page.evaluate(() => document.querySelector('[data-testid=front-parcoords]').layout.selections?.length), 1);
  await page.mouse.move(2, 2);
  await screenshot(page, 'parcoords-selected-1280x800.png', false);

  // Clear: every point back at full strength.
  await page.click('[data-testid=parcoords-clear]');
  await page.waitForFunction(() => !document.querySelector('[data-testid=pareto-plot]')._fullData[0].selectedpoints);
  assert.equal(await page.getAttribute('[data-testid=front-parcoords]', 'data-selected'), '');
  con.check();
  con.clear();
});

test('evaluate a design against the job: its numbers beside A, B and the reference, E on the front', async () => {
  const { id, result } = jobs.s30;
  const D = result.designs;
  await openJob(id);
  const panel = page.getByTestId('evaluate-panel');
  await panel.scrollIntoViewIfNeeded();
  // Filled with A; "reference" fills the nominal design.
  assert.equal(await page.inputValue('[data-testid=evaluate-css]'), String(D.robust.design.css));
  await panel.locator('[data-fill=reference]').click();
  for (const k of ['css', 'kss', 'cs1', 'ks1']) assert.equal(Number(await page.inputValue(`[data-testid=evaluate-${k}]`)), D.reference.design[k]);
  assert.equal(await page.inputValue('[data-testid=evaluate-mc]'), '500', 'the job\'s own sample count');
  const answer = panelAnswer();
  await page.click('[data-testid=evaluate-button]');
  const res = await answer;
  assert.equal(res.status(), 200);
  const req = JSON.parse(res.request().postData());
  assert.deepEqual(req.design, D.reference.design);
  assert.equal(req.taylor, true);
  assert.equal(req.mc, 500);
  assert.deepEqual(req.job, result.job, 'evaluated against the job\'s own normalised settings');
  const ev = await res.json();
  await page.waitForSelector('[data-testid=evaluate-result][data-evaluated=true]');
  // The page shows the API's numbers, and the same design with the job's
  // sampling gives the job's own reference row.
  const cells = await page.$$eval('[data-testid=evaluate-result] tbody tr[data-stat]', (trs) => trs.map((tr) => ({
    stat: tr.dataset.stat, E: tr.querySelector('[data-design=E]').textContent, ref: tr.querySelector('[data-design=reference]').textContent,
  })));
  // 15 rows of the job's own numbers, and 8 of road holding and ISO 2631-1
  // (issue 20) that an evaluation always has and this job's designs do not
  // (no outputs.ride).
  const RIDE = ['dtl', 'dtl_max', 'liftoff', 'vdv', 'crest', 'mtvv', 'iso2631.comfort', 'iso2631.health'];
  assert.equal(cells.length, 15 + RIDE.length);
  for (const c of cells.filter((x) => !RIDE.includes(x.stat))) assert.equal(c.E, c.ref, `${c.stat}: E ${c.E} against the reference ${c.ref}`);
  const get = (o, path) => path.split('.').reduce((v, k) => v?.[k], o);
  for (const c of cells.filter((x) => RIDE.includes(x.stat))) assert.equal(c.ref, '—', `${c.stat}: the job's reference has no ride figures`);
  for (const k of ['dtl', 'dtl_max', 'mtvv']) assertShown(cells.find((c) => c.stat === k).E, ev[k], k, 4);
  assertShown(cells.find((c) => c.stat === 'liftoff').E, ev.liftoff * 100, 'liftoff', 2);
  assert.equal(cells.find((c) => c.stat === 'iso2631.comfort').E, ev.iso2631.comfort.join(' / '));
  assert.ok(cells.find((c) => c.stat === 'iso2631.health').E.startsWith(ev.iso2631.health.reading), 'health reading');
  for (const c of cells.filter((x) => /^(taylor|monte_carlo)\.(aw|ws)_/.test(x.stat) || x.stat === 'aw' || x.stat === 'ws_max')) {
    assertShown(c.E, get(ev, c.stat), c.stat, 4);
  }
  assertShown(cells.find((c) => c.stat === 'monte_carlo.p_fail').E, ev.monte_carlo.p_fail * 100, 'MC p_fail', 2);
  const traces = await gdData('pareto-plot');
  const e = traces.find((t) => t.name === 'E (evaluated)');
  assert.deepEqual([e.x[0], e.y[0]], [ev.taylor.aw_mean, ev.taylor.aw_std ** 2]);

  // Another design, Taylor only: E moves; the status says what it cost.
  await page.fill('[data-testid=evaluate-css]', '3000');
  await page.fill('[data-testid=evaluate-mc]', '0');
  const answer2 = panelAnswer();
  await page.click('[data-testid=evaluate-button]');
  const ev2 = await (await answer2).json();
  assert.equal(ev2.design.css, 3000);
  await page.waitForFunction((x) => document.querySelector('[data-testid=pareto-plot]')._fullData
    .find((d) => d.name === 'E (evaluated)')?.x[0] === x, ev2.taylor.aw_mean);
  assert.match(await page.getByTestId('evaluate-status').textContent(), /16 simulations/);
  assert.equal(await page.locator('[data-testid=evaluate-result] tr[data-stat="monte_carlo.aw_mean"] [data-design=E]').textContent(), '—');
  await page.getByTestId('pareto-plot').scrollIntoViewIfNeeded();
  const eText = await hoverPoint(page, 'pareto-plot', 'E (evaluated)');
  assert.ok(eText.includes('E (evaluated design)') && eText.includes('css = 3000'), eText);
  await page.mouse.move(2, 2);

  // A bad value: the API's error beside the field.
  await page.fill('[data-testid=evaluate-css]', '-1');
  const answer3 = panelAnswer();
  await page.click('[data-testid=evaluate-button]');
  const res3 = await answer3;
  assert.equal(res3.status(), 400);
  const problem = await res3.json();
  const msg = problem.errors.find((x) => x.path === '/design/css').message;
  const err = panel.locator('[data-error-for="/design/css"]');
  await err.waitFor();
  assert.equal(await err.textContent(), msg);
  assert.equal(await page.getAttribute('[data-testid=evaluate-css]', 'aria-invalid'), 'true');
  assert.match(await page.getByTestId('evaluate-status').textContent(), /Not evaluated/);
  await page.fill('[data-testid=evaluate-css]', '3000');
  await page.click('[data-testid=evaluate-button]');
  await page.waitForFunction(() => document.querySelector('[data-testid=evaluate-status]').textContent.startsWith('Evaluated'));
  assert.ok(await err.isHidden());

  // The whole view with E and the parallel coordinates drawn, wide and narrow.
  await assertPlotDrawn(page, 'front-parcoords');
  await page.evaluate(() => window.scrollTo(0, 0));
  await page.mouse.move(2, 2);
  await screenshot(page, 'job-tools-1280x800.png');
  await page.setViewportSize({ width: 400, height: 800 });
  await plotsFit(page);
  for (const t of ['pareto-plot', 'front-parcoords', 'convergence-plot']) await assertPlotDrawn(page, t);
  await noHorizontalOverflow(page, 'job view with the tools at 400 px');
  await screenshot(page, 'job-tools-400x800.png');
  await page.setViewportSize({ width: 1280, height: 800 });
  // The browser reports the one 400 answer itself.
  con.check([{ re: /Failed to load resource: the server responded with a status of 400/, times: 1 }]);
  con.clear();
});

test('Clone opens the form filled with the job\'s settings; submitting makes the same job', async () => {
  const { id, job } = jobs.s29;
  await page.goto(`${base}/#/jobs/${id}`);
  await page.waitForSelector('[data-testid=clone-button]:not(.disabled)'); // there once the job (and its spec) is read
  await page.click('[data-testid=clone-button]');
  await page.waitForURL(`**/#/?clone=${id}`);
  await page.waitForSelector(`[data-testid=submit-form][data-ready][data-cloned-from="${id}"]`);
  assert.equal(await page.inputValue('#f-name'), 'sweep s29');
  assert.equal(Number(await page.inputValue('#f-ws_crit')), 0.29);
  assert.equal(Number(await page.inputValue('#f-speed')), job.spec.speed);
  assert.equal(Number(await page.inputValue('#f-bounds-ks1-hi')), job.spec.bounds.ks1[1]);
  // The advanced editor holds what else differs from the defaults, and only that.
  assert.deepEqual(JSON.parse(await page.inputValue('[data-testid=advanced-editor]')), SMALL);
  assert.match(await page.getByTestId('submit-status').textContent(), /Filled in from sweep s29/);
  await page.fill('#f-name', 'sweep s29 again');
  await page.click('[data-testid=submit-button]');
  await page.getByTestId('submitted-link').waitFor();
  const newId = await page.getAttribute('[data-testid=submit-status]', 'data-job-id');
  assert.notEqual(newId, id);
  const copy = (await api(base, 'GET', `/api/v1/jobs/${newId}?view=full`)).body;
  assert.deepEqual({ ...copy.spec, name: job.spec.name }, job.spec, 'the same normalised job, its name aside');
  assert.equal(await page.evaluate(() => location.hash), '#/', 'a reload does not fill the form again');
  await api(base, 'POST', `/api/v1/jobs/${newId}/cancel`);
  con.check();
  con.clear();
});

test('the optimizer on the card: NSGA-II chosen, sent as robust.algorithm, kept by Clone', async () => {
  await page.goto(`${base}/#/`);
  await formReady(page);
  // The test before may leave this very address with a cloned job in the form.
  await page.click('button:text("Reset to defaults")');
  const props = (await api(base, 'GET', '/api/v1/schema/job')).body.properties;
  const schema = props.robust.properties.algorithm;
  const options = await page.locator('#f-algorithm option').evaluateAll((o) => o.map((x) => x.value));
  // With presets the card starts at "the setup's" optimizer ('').
  assert.deepEqual(options, props.preset ? ['', ...schema.enum] : schema.enum, 'the schema\'s algorithms');
  assert.equal(await page.inputValue('#f-algorithm'), props.preset ? '' : schema.default);
  if (props.preset) await page.check('[data-testid=preset-paper]'); // the advanced editor of the clone: SMALL alone
  await page.fill('#f-name', 'nsga2 from the card');
  await page.selectOption('#f-algorithm', 'nsga2');
  await page.evaluate(() => { document.querySelector('details.advanced').open = true; }); // open whatever a test before left
  await page.fill('[data-testid=advanced-editor]', JSON.stringify(SMALL));
  await page.click('[data-testid=submit-button]');
  await page.getByTestId('submitted-link').waitFor();
  const id = await page.getAttribute('[data-testid=submit-status]', 'data-job-id');
  const job = (await api(base, 'GET', `/api/v1/jobs/${id}?view=full`)).body;
  assert.equal(job.spec.robust.algorithm, 'nsga2');
  assert.equal(job.spec.robust.particles, SMALL.robust.particles, 'merged with the advanced fields');
  await page.goto(`${base}/#/?clone=${id}`);
  await page.waitForSelector(`[data-testid=submit-form][data-ready][data-cloned-from="${id}"]`);
  assert.equal(await page.inputValue('#f-algorithm'), 'nsga2', 'Clone fills the card');
  assert.deepEqual(JSON.parse(await page.inputValue('[data-testid=advanced-editor]')), SMALL,
    'and leaves robust.algorithm out of the advanced editor');
  await page.goto(`${base}/#/`);
  await api(base, 'POST', `/api/v1/jobs/${id}/cancel`);
  con.check();
  con.clear();
});

test('compare: tick jobs in the list, Compare shows their fronts, A and B against ws_crit, and their statistics', async () => {
  const keys = ['s29', 's30', 's31'];
  await page.goto(`${base}/#/`);
  await formReady(page);
  for (const k of keys) await page.locator(`[data-testid=job-row][data-id="${jobs[k].id}"]`).waitFor();
  const compare = page.getByTestId('compare-button');
  assert.ok(await compare.isDisabled(), 'nothing ticked: nothing to compare');
  await page.locator(`[data-testid=job-row][data-id="${jobs.s29.id}"] [data-testid=job-select]`).check();
  assert.ok(await compare.isDisabled(), 'one job is not a comparison');
  for (const k of ['s30', 's31']) await page.locator(`[data-testid=job-row][data-id="${jobs[k].id}"] [data-testid=job-select]`).check();
  assert.equal(await compare.textContent(), 'Compare (3)');
  await screenshot(page, 'home-compare-1280x800.png', false);
  await compare.click();
  await page.waitForURL('**/#/compare?ids=*');
  const ids = new URL(page.url().replace('#', '')).searchParams.get('ids').split(',');
  assert.deepEqual(ids.sort(), keys.map((k) => jobs[k].id).sort());
  await page.waitForSelector('[data-testid=compare-view][data-rendered=true]', { timeout: 60000 });
  await assertPlotDrawn(page, 'compare-plot');
  await assertPlotDrawn(page, 'compare-sweep');

  // The fronts: each job's front, A and B; hover names the job.
  const label = (k) => `sweep ${k} #${jobs[k].id.slice(-8)}`;
  const fronts = await gdData('compare-plot');
  for (const k of keys) {
    const P = jobs[k].result.pareto.filter((p) => p.feasible !== false);
    assert.deepEqual(fronts.find((t) => t.name === label(k)).x, P.map((p) => p.f1));
    const A = fronts.find((t) => t.name === `${label(k)}: A`);
    assert.equal(A.x[0], jobs[k].result.pareto[jobs[k].result.designs.robust.front_index].f1);
    assert.equal(fronts.find((t) => t.name === `${label(k)}: B`).x[0], jobs[k].result.designs.deterministic.taylor.aw_mean);
  }
  const hover = await hoverPoint(page, 'compare-plot', `${label('s31')}: B`);
  assert.ok(hover.includes(`${label('s31')}: B (deterministic)`), hover);
  await page.mouse.move(2, 2);
  // The setting that differs is ws_crit: A and B against it, in its order.
  assert.equal(await page.inputValue('[data-testid=sweep-key]'), 'ws_crit');
  const sweep = await gdData('compare-sweep');
  const aTop = sweep.find((t) => t.name === 'A (robust)' && t.yaxis === 'y');
  assert.deepEqual(aTop.x, [0.29, 0.3, 0.31]);
  assert.deepEqual(aTop.y, keys.map((k) => jobs[k].result.designs.robust.monte_carlo.aw_mean));
  const bLow = sweep.find((t) => t.name === 'B (deterministic)' && t.yaxis === 'y2');
  assert.deepEqual(bLow.y, keys.map((k) => jobs[k].result.designs.deterministic.monte_carlo.p_fail * 100));
  assert.match(await plotText(page, 'compare-sweep'), /ws_crit \(m\)/);
  // The jobs and what differs between them; the statistics of A and B.
  assert.deepEqual(await page.$$eval('[data-testid=compare-jobs] thead th', (ths) => ths.map((t) => t.textContent)),
    ['job', 'status', 'ws_crit (m)']);
  const rows = await page.$$eval('[data-testid=compare-table] tbody tr', (trs) => trs.map((tr) => ({
    id: tr.dataset.id, design: tr.dataset.design, pf: tr.querySelector('[data-stat=p_fail]').textContent,
    aw: tr.querySelector('[data-stat=aw_mean]').textContent,
  })));
  assert.equal(rows.length, 6);
  for (const r of rows) {
    const d = Object.values(jobs).find((j) => j.id === r.id).result.designs[r.design];
    assertShown(r.pf, d.monte_carlo.p_fail * 100, `${r.id} ${r.design} p_fail`, 2);
    assertShown(r.aw, d.monte_carlo.aw_mean, `${r.id} ${r.design} aw_mean`, 4);
  }
  await page.evaluate(() => window.scrollTo(0, 0));
  await screenshot(page, 'compare-1280x800.png');
  await page.setViewportSize({ width: 400, height: 800 });
  await plotsFit(page);
  await noHorizontalOverflow(page, 'compare view at 400 px');
  await assertPlotDrawn(page, 'compare-plot');
  await screenshot(page, 'compare-400x800.png');
  await page.setViewportSize({ width: 1280, height: 800 });
  con.check();
  con.clear();
});

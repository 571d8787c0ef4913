// objectives.test.mjs - a job with its own objectives (issue 20 §3,
// robust.objectives [aw mean, dtl mean]: the comfort–road-holding front) in a
// real browser against a real qcard: the front's axes are named by the
// objectives with their units, its points are the result's values under
// their names, A and B sit at their moments of the two objectives, the hover
// names them, the variance/σ switch (a_w's) is gone, and the parallel
// coordinates and the front CSV follow the names. A job without objectives
// keeps the paper's axes (page.test.mjs).
import { after, before, test } from 'node:test';
import assert from 'node:assert/strict';
import { api, assertPlotDrawn, hoverPoint, plotText, screenshot, waitJob, openJobPage, closeJobPage } from './lib.mjs';

const OBJ = [{ output: 'aw', stat: 'mean' }, { output: 'dtl', stat: 'mean' }];
const JOB = {
  name: 'conflict', evaluation: 'spectral',
  robust: { particles: 10, budget: 4000, objectives: OBJ }, deterministic: { particles: 10, budget: 2000 }, monte_carlo: { samples: 400 },
};

let fx;
let base;
let page;
let con;
let id;
let result;

before(async () => {
  fx = await openJobPage(JOB);
  ({ base, page, con, id, result } = fx);
});
after(() => closeJobPage(fx));

const four = (v) => (v !== 0 && Math.abs(v) < 0.01 ? v.toExponential(3) : v.toFixed(4));

test('the front: axes, points, A and B, hover by the job\'s objectives', async () => {
  assert.deepEqual(result.objectives.map((o) => o.name), ['aw_mean', 'dtl_mean']);
  assert.ok(result.pareto.length >= 3, `front of ${result.pareto.length}`);
  await assertPlotDrawn(page, 'pareto-plot');
  const text = await plotText(page, 'pareto-plot');
  assert.match(text, /f1 = mean of aw \(m\/s²\)/);
  assert.match(text, /f2 = mean of dtl/);
  assert.doesNotMatch(text, /variance of aw/);
  assert.equal(await page.locator('[data-ymode]').count(), 0, 'no variance/σ switch');
  const fig = await page.evaluate(() => document.querySelector('[data-testid=pareto-plot]')._fullData
    .map((d) => ({ name: d.name, x: [...d.x], y: [...d.y], xaxis: d.xaxis })));
  const feasible = result.pareto.filter((p) => p.feasible !== false);
  const front = fig.find((d) => d.name.startsWith('robust front') && d.xaxis === 'x');
  assert.deepEqual(front.x, feasible.map((p) => p.aw_mean), 'x: the points\' aw_mean');
  assert.deepEqual(front.y, feasible.map((p) => p.dtl_mean), 'y: the points\' dtl_mean');
  const A = fig.find((d) => d.name === 'A (robust)' && d.xaxis === 'x');
  const ai = result.designs.robust.front_index;
  if (Number.isInteger(ai)) assert.deepEqual([A.x[0], A.y[0]], [result.pareto[ai].aw_mean, result.pareto[ai].dtl_mean]);
  const B = fig.find((d) => d.name === 'B (deterministic)' && d.xaxis === 'x');
  const tb = result.designs.deterministic.taylor;
  assert.deepEqual([B.x[0], B.y[0]], [tb.aw_mean, tb.dtl_mean], 'B at its Taylor moments of the two objectives');

  const k = feasible.length > 1 ? 1 : 0;
  const hover = await hoverPoint(page, 'pareto-plot', front.name, k);
  assert.ok(hover.includes(`f1 = mean of aw = ${four(feasible[k].aw_mean)} m/s²`), hover);
  assert.ok(hover.includes(`f2 = mean of dtl = ${four(feasible[k].dtl_mean)}`), hover);
  assert.doesNotMatch(hover, /var\(aw\)/);
  await page.mouse.move(2, 2);
  await page.evaluate(() => window.scrollTo(0, 0));
  await screenshot(page, 'objectives-front-1280.png', false);
  con.check();
});

test('the parallel coordinates and the front CSV name the objectives', async () => {
  await assertPlotDrawn(page, 'front-parcoords');
  const text = await plotText(page, 'front-parcoords');
  assert.match(text, /f1 = mean of aw/);
  assert.match(text, /f2 = mean of dtl/);
  const csv = await page.evaluate(async () => (await fetch(document.querySelector('[data-testid=download-csv]').href)).text());
  const lines = csv.trim().split('\r\n');
  const head = lines[0].split(',');
  assert.deepEqual(head.slice(5, 9), ['f1', 'f2', 'aw_mean', 'dtl_mean']);
  assert.ok(!head.includes('aw_std'));
  result.pareto.forEach((p, i) => {
    const row = lines[i + 1].split(',');
    assert.equal(Number(row[head.indexOf('dtl_mean')]), p.dtl_mean, `row ${i} dtl_mean`);
  });
  assert.equal(await page.getByTestId('settings-objectives').textContent(), 'mean of aw, mean of dtl');
  await page.getByTestId('front-parcoords').scrollIntoViewIfNeeded();
  await screenshot(page, 'objectives-parcoords-1280.png', false);
  con.check();
});

test('compare: two jobs with the same objectives are drawn on their axes', async () => {
  const r = await api(base, 'POST', '/api/v1/jobs', { ...JOB, name: 'conflict seed 2', seed: 2 });
  assert.equal(r.status, 202);
  assert.equal((await waitJob(base, r.body.id, undefined, 120000)).status, 'succeeded');
  const other = (await api(base, 'GET', `/api/v1/jobs/${r.body.id}/result`)).body;
  await page.goto(`${base}/#/compare?ids=${id},${r.body.id}`);
  await page.waitForSelector('[data-testid=compare-view][data-rendered=true]', { timeout: 60000 });
  await assertPlotDrawn(page, 'compare-plot');
  const text = await plotText(page, 'compare-plot');
  assert.match(text, /f1 = mean of aw \(m\/s²\)/);
  assert.match(text, /f2 = mean of dtl/);
  assert.equal(await page.locator('[data-ymode]').count(), 0, 'no variance/σ switch');
  const fronts = await page.evaluate(() => document.querySelector('[data-testid=compare-plot]')._fullData
    .filter((d) => d.mode === 'lines+markers').map((d) => [...d.y]));
  for (const [j, res] of [result, other].entries()) {
    assert.deepEqual(fronts[j], res.pareto.filter((p) => p.feasible !== false).map((p) => p.dtl_mean), `job ${j}: y is dtl_mean`);
  }
  con.check();
});

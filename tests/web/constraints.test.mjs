// constraints.test.mjs - a job with a constraints list (issue 20 §2, §4;
// docs/ride.md, Constraints) in a real browser against a real qcard: one
// reliability panel per constraint whose plotted failure probabilities (the
// uq approximation, the Monte Carlo with its interval) and table cells are
// the result's, the allowed 1 − R line; a histogram for every constrained
// output with its max line on the result's bins; the statistics table's
// per-constraint and system probabilities; the Designs table's ride figures
// and ISO 2631-1 labels; the ride statistics table.
import { after, before, test } from 'node:test';
import assert from 'node:assert/strict';
import { api, assertPlotDrawn, assertShown, barsDrawn, noHorizontalOverflow, plotsFit, plotText, screenshot, openJobPage, closeJobPage } from './lib.mjs';

const CONS = [
  { output: 'ws_max', max: 0.3, reliability: 0.9 },
  { output: 'dtl', max: 0.08, reliability: 0.9 },
  { output: 'aw', max: 0.5, reliability: 0.8 },
];
const JOB = {
  name: 'constraints', evaluation: 'spectral', constraints: CONS,
  robust: { particles: 10, budget: 4000 }, deterministic: { particles: 10, budget: 2000 }, monte_carlo: { samples: 400 },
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

const KEYS = ['reference', 'deterministic', 'robust'];
const close = (a, b, what) => assert.ok(Math.abs(a - b) <= 1e-9 * Math.max(1, Math.abs(b)), `${what}: plotted ${a}, the API says ${b}`);

test('one reliability panel per constraint: the plotted Pf and the table are the result\'s', async () => {
  const D = result.designs;
  for (const k of KEYS) assert.equal(D[k].constraints.length, CONS.length, `${k} carries every constraint`);
  assert.equal(await page.locator('[data-testid^=constraint-panel-]').count(), CONS.length);
  for (let i = 0; i < CONS.length; i++) {
    const panel = page.getByTestId(`constraint-panel-${i}`);
    assert.equal(await panel.getAttribute('data-output'), CONS[i].output);
    const title = await panel.locator('h3').textContent();
    assert.ok(title.includes(`${CONS[i].output === 'aw' ? 'a_w' : CONS[i].output} ≤ ${CONS[i].max}`) && title.includes(`R = ${CONS[i].reliability * 100} %`), title);
    await assertPlotDrawn(page, `constraint-plot-${i}`);
    const fig = await page.evaluate((t) => {
      const gd = document.querySelector(`[data-testid=${t}]`);
      return { data: gd._fullData.map((d) => ({ name: d.name, x: [...d.x], y: [...d.y], up: d.error_y?.array && [...d.error_y.array],
        down: d.error_y?.arrayminus && [...d.error_y.arrayminus] })), shapes: gd._fullLayout.shapes.map((s) => [s.y0, s.y1]) };
    }, `constraint-plot-${i}`);
    assert.deepEqual(fig.data.map((d) => d.name), ['Taylor (what the optimizer saw)', 'Monte Carlo, 95 % interval']);
    assert.deepEqual(fig.data[0].x, ['Reference', 'B (deterministic)', 'A (robust)']);
    KEYS.forEach((k, j) => {
      const c = D[k].constraints[i];
      assert.equal(c.output, CONS[i].output);
      close(fig.data[0].y[j], c.taylor_p_fail * 100, `${k} #${i} Taylor Pf`);
      close(fig.data[1].y[j], c.mc_p_fail * 100, `${k} #${i} MC Pf`);
      close(fig.data[1].y[j] + fig.data[1].up[j], c.mc_p_fail_ci[1] * 100, `${k} #${i} CI upper`);
      close(fig.data[1].y[j] - fig.data[1].down[j], c.mc_p_fail_ci[0] * 100, `${k} #${i} CI lower`);
    });
    close(fig.shapes[0][0], (1 - CONS[i].reliability) * 100, `#${i} allowed line`);
    assert.match(await plotText(page, `constraint-plot-${i}`), new RegExp(`allowed ${Number(((1 - CONS[i].reliability) * 100).toPrecision(6))} %`));
    // The table: the same numbers at the precision shown.
    const cell = (stat, k) => page.locator(`[data-testid=constraint-table-${i}] tr[data-stat=${stat}] td[data-design=${k}]`);
    for (const k of KEYS) {
      const c = D[k].constraints[i];
      assertShown(await cell('taylor_p_fail', k).textContent(), c.taylor_p_fail * 100, `${k} #${i} Taylor Pf cell`, 2);
      assertShown(await cell('mc_p_fail', k).textContent(), c.mc_p_fail * 100, `${k} #${i} MC Pf cell`, 2);
      assertShown(await cell('mc_p_fail_ci', k).locator('[data-bound=lo]').textContent(), c.mc_p_fail_ci[0] * 100, `${k} #${i} lo`, 1);
      assertShown(await cell('mc_p_fail_ci', k).locator('[data-bound=hi]').textContent(), c.mc_p_fail_ci[1] * 100, `${k} #${i} hi`, 1);
      assert.equal(await cell('mc_failures', k).textContent(), c.mc_failures.toLocaleString('en-US'));
      const mean = await cell('mean', k).textContent();
      if (/e/.test(mean)) assert.equal(mean, c.mean.toExponential(2)); else assertShown(mean, c.mean, `${k} #${i} mean`, 4);
      const verdict = await cell('verdict', k).textContent();
      assert.equal(verdict.startsWith('keeps'), c.mc_p_fail <= 1 - c.reliability + 1e-12, `${k} #${i} verdict "${verdict}"`);
    }
  }
  for (const k of KEYS) {
    const li = page.getByTestId(`constraints-any-${k}`);
    assertShown(await li.locator('[data-stat=mc_p_fail]').textContent(), D[k].constraints_any.mc_p_fail * 100, `${k} any`, 2);
  }
  await page.getByTestId('constraint-panel-0').scrollIntoViewIfNeeded();
  await screenshot(page, 'constraints-panels-1280.png', false);
  con.check();
});

test('a histogram for every constrained output, with its max line on the result\'s bins', async () => {
  const D = result.designs;
  for (const [tid, key, output] of [['hist-ws', 'ws', 'ws_max'], ['hist-dtl', 'dtl', 'dtl'], ['hist-aw', 'aw', 'aw']]) {
    await assertPlotDrawn(page, tid);
    const fig = await page.evaluate((t) => {
      const gd = document.querySelector(`[data-testid=${t}]`);
      return { names: gd._fullData.map((d) => d.name), x: gd._fullData.map((d) => [...d.x]), y: gd._fullData.map((d) => [...d.y]),
        shapes: (gd._fullLayout.shapes ?? []).map((s) => s.x0) };
    }, tid);
    assert.deepEqual(fig.names, ['Reference', 'B (deterministic)', 'A (robust)'], `${tid} traces`);
    KEYS.forEach((k, j) => {
      const e = D[k].histograms[key].edges;
      assert.deepEqual(fig.x[j], e.slice(0, -1).map((v, i) => (v + e[i + 1]) / 2), `${tid} ${k} bins`);
      assert.deepEqual(fig.y[j], D[k].histograms[key].counts, `${tid} ${k} counts`);
    });
    assert.deepEqual(fig.shapes, CONS.filter((c) => c.output === output).map((c) => c.max), `${tid}: the max line`);
    assert.ok(await barsDrawn(page, tid) > 5, `${tid}: bars drawn`);
  }
  assert.match(await plotText(page, 'hist-dtl'), /dynamic tyre load RMS\(Fd\)\/Fs/);
  assert.match(await plotText(page, 'hist-dtl'), /max 0\.08/);
  assert.equal(await page.locator('[data-testid=hist-dtl_max]').count(), 0, 'no histogram for an output nobody constrains');
  await page.getByTestId('hist-dtl').scrollIntoViewIfNeeded();
  await screenshot(page, 'constraints-histograms-1280.png', false);
  con.check();
});

test('the statistics and Designs tables: per-constraint Pf, ride figures, ISO 2631-1 labels', async () => {
  const D = result.designs;
  const cells = await page.$$eval('[data-testid=stats-table] td[data-stat]', (tds) => tds.map((td) => ({
    row: td.closest('tr').dataset.row, stat: td.dataset.stat, src: td.dataset.src, text: td.textContent.trim(),
    lo: td.querySelector('[data-bound=lo]')?.textContent, hi: td.querySelector('[data-bound=hi]')?.textContent,
  })));
  // 3 constraints x (MC, interval, Taylor) + any (MC, interval) + 4 moments x 2, per row.
  assert.equal(cells.length, 3 * (CONS.length * 3 + 2 + 8));
  for (const c of cells) {
    const d = D[c.row];
    const where = `${c.row} ${c.stat} ${c.src}`;
    let m = /^c(\d)_p_fail(_ci)?$/.exec(c.stat);
    if (m) {
      const k = d.constraints[Number(m[1])];
      if (m[2]) {
        assertShown(c.lo, k.mc_p_fail_ci[0] * 100, `${where} lo`);
        assertShown(c.hi, k.mc_p_fail_ci[1] * 100, `${where} hi`);
      } else assertShown(c.text, (c.src === 'mc' ? k.mc_p_fail : k.taylor_p_fail) * 100, where);
      continue;
    }
    m = /^any_p_fail(_ci)?$/.exec(c.stat);
    if (m) {
      if (m[1]) assertShown(c.lo, d.constraints_any.mc_p_fail_ci[0] * 100, `${where} lo`);
      else assertShown(c.text, d.constraints_any.mc_p_fail * 100, where);
      continue;
    }
    assertShown(c.text, (c.src === 'mc' ? d.monte_carlo : d.taylor)[c.stat], where, 4);
  }
  const thead = await page.locator('[data-testid=stats-table] thead').textContent();
  for (const t of ['P_f #1: ws_max ≤ 0.3 m', 'P_f #2: dtl ≤ 0.08', 'P_f #3: a_w ≤ 0.5 m/s²', 'P_f, any constraint']) assert.ok(thead.includes(t), `head has "${t}"`);

  // The ride statistics: Monte Carlo and Taylor moments of every figure.
  const ride = await page.$$eval('[data-testid=ride-stats-table] td', (tds) => tds.map((td) => ({
    fig: td.closest('tr').dataset.figure, d: td.dataset.design, src: td.dataset.src, stat: td.dataset.stat, text: td.textContent })));
  assert.equal(ride.length, 6 * 3 * 4);
  for (const c of ride) {
    const v = (c.src === 'mc' ? D[c.d].monte_carlo : D[c.d].taylor)[`${c.fig}_${c.stat}`];
    const where = `ride ${c.d} ${c.fig} ${c.stat} ${c.src}`;
    if (typeof v === 'number' && v !== 0 && Math.abs(v) < 1e-3) assert.equal(c.text, v.toExponential(2), where);
    else assertShown(c.text, v, where, 4);
  }

  // The Designs table: the figures and both ISO 2631-1 labels.
  for (const k of KEYS) {
    const cell = (v) => page.locator(`[data-testid=designs-table] tr[data-var=${v}] td[data-design=${k}]`).textContent();
    assertShown(await cell('dtl'), D[k].dtl, `${k} dtl`, 4);
    assertShown(await cell('dtl_max'), D[k].dtl_max, `${k} dtl_max`, 4);
    assertShown(await cell('vdv'), D[k].vdv, `${k} vdv`, 3);
    assertShown(await cell('crest'), D[k].crest, `${k} crest`, 2);
    assert.equal(await cell('mtvv'), '—', `${k}: spectral mtvv is null`);
    assert.equal(await cell('comfort'), D[k].iso2631.comfort.join(' / '));
    const hz = D[k].iso2631.health;
    assert.equal(await cell('health'), `${hz.reading} ${hz.zone[0].toFixed(2)}–${hz.zone[1].toFixed(2)} m/s²`);
  }
  assert.equal(await page.getByTestId('settings-constraints').textContent(),
    'ws_max ≤ 0.3 m at 0.9; dtl ≤ 0.08 at 0.9; a_w ≤ 0.5 m/s² at 0.8', 'the settings card lists the constraints');
  await page.evaluate(() => window.scrollTo(0, 0));
  await screenshot(page, 'constraints-top-1280.png', false);
  await page.getByTestId('stats-table').scrollIntoViewIfNeeded();
  await screenshot(page, 'constraints-stats-1280.png', false);
  await screenshot(page, 'constraints-full-1280.png');
  con.check();
});

test('at 400 px the constraint panels stack within the window; their tables scroll', async () => {
  await page.setViewportSize({ width: 400, height: 800 });
  await plotsFit(page);
  await noHorizontalOverflow(page, 'constraints at 400 px');
  for (let i = 0; i < CONS.length; i++) {
    const box = await page.getByTestId(`constraint-panel-${i}`).boundingBox();
    assert.ok(box.width <= 400, `panel ${i}: ${box.width} px`);
  }
  assert.equal(await page.locator('[data-testid=scenarios-card]').count(), 0, 'no scenarios: no scenario card');
  await page.getByTestId('constraint-panel-1').scrollIntoViewIfNeeded();
  await screenshot(page, 'constraints-400.png', false);
  await page.setViewportSize({ width: 1280, height: 800 });
  con.check();
});

// scenarios.test.mjs - a job with operating scenarios (issue 21 §1, §3) in a
// real browser against a real qcard: the per-scenario table and grouped bars
// of the reference, B and A (a_w, each constraint's Monte Carlo Pf with its
// interval, the allowed line) are the result's numbers, and the scenario that
// binds each design is marked; the New-job card's scenario editor makes the
// job's scenarios (and Clone fills them back in), and a job without a
// constraints list shows the paper's ws Pf per scenario.
import { after, before, test } from 'node:test';
import assert from 'node:assert/strict';
import {
  api, SMALL, assertPlotDrawn, assertShown, formReady, launchBrowser, noHorizontalOverflow, plotsFit, screenshot, startDaemon, waitJob, watchConsole,
} from './lib.mjs';

const SCEN = [
  { name: 'city', weight: 2, road_class: 'C', speed: 10 },
  { name: 'motorway', weight: 1, road_class: 'A', speed: 33 },
  { name: 'rough laden', weight: 1, road_class: 'D', speed: 15, uncertain: { ms: { mean: 880 } } },
];
const CONS = [{ output: 'ws_max', max: 0.3, reliability: 0.9 }, { output: 'dtl', max: 0.2, reliability: 0.9 }];
const JOB = {
  name: 'scenarios', evaluation: 'spectral', scenarios: SCEN, constraints: CONS,
  robust: { particles: 10, budget: 6000 }, deterministic: { particles: 10, budget: 3000 }, monte_carlo: { samples: 300 },
};

let daemon;
let base;
let context;
let has = false;

before(async () => {
  daemon = await startDaemon({ args: ['--workers', '1', '--threads', '2', '--log-level', 'warn'] });
  base = daemon.url;
  has = Boolean((await api(base, 'GET', '/api/v1/schema/job')).body.properties.scenarios);
  context = await launchBrowser();
});
after(async () => {
  await context?.close();
  await daemon?.stop();
});

const KEYS = ['reference', 'deterministic', 'robust'];
const close = (a, b, what) => assert.ok(Math.abs(a - b) <= 1e-9 * Math.max(1, Math.abs(b)), `${what}: plotted ${a}, the API says ${b}`);

async function openJob(id) {
  const page = await context.newPage();
  await page.setViewportSize({ width: 1280, height: 800 });
  const con = watchConsole(page);
  await page.goto(`${base}/#/jobs/${id}`);
  await page.waitForSelector(`[data-testid=job-view][data-id="${id}"][data-rendered=true]`, { timeout: 60000 });
  return { page, con };
}

test('per-scenario table and grouped bars of Ref., B and A; the binding scenario marked', async () => {
  assert.ok(has, 'the job schema has scenarios');
  const r = await api(base, 'POST', '/api/v1/jobs', JOB);
  assert.equal(r.status, 202, JSON.stringify(r.body));
  assert.equal((await waitJob(base, r.body.id, undefined, 180000)).status, 'succeeded');
  const result = (await api(base, 'GET', `/api/v1/jobs/${r.body.id}/result`)).body;
  const D = result.designs;
  const { page, con } = await openJob(r.body.id);
  for (const k of KEYS) assert.deepEqual(D[k].scenarios.map((s) => s.name), SCEN.map((s) => s.name), `${k} has every scenario`);

  // The table.
  const rows = await page.$$eval('[data-testid=scenarios-table] tbody tr', (trs) => trs.map((tr) => tr.dataset.scenario));
  assert.deepEqual(rows, SCEN.map((s) => s.name));
  for (const [i, s0] of SCEN.entries()) {
    const tr = page.locator(`[data-testid=scenarios-table] tr[data-scenario="${s0.name}"]`);
    assertShown(await tr.locator('[data-stat=weight]').textContent(), D.robust.scenarios[i].weight, `${s0.name} weight`, 3);
    for (const k of KEYS) {
      const s = D[k].scenarios[i];
      const cell = (stat) => tr.locator(`td[data-design=${k}][data-stat=${stat}]`);
      assertShown((await cell('aw').textContent()).replace(' ◆', ''), s.aw, `${k} ${s0.name} aw`, 4);
      assertShown(await cell('aw_mean').textContent(), s.monte_carlo.aw_mean, `${k} ${s0.name} MC aw`, 4);
      for (let c = 0; c < CONS.length; c++) {
        assertShown(await cell(`c${c}_p_fail`).textContent(), s.constraints[c].mc_p_fail * 100, `${k} ${s0.name} Pf #${c}`, 2);
      }
      assert.equal(await cell('aw').evaluate((td) => td.classList.contains('binding')), D[k].binding === s0.name, `${k} binding mark in ${s0.name}`);
    }
  }
  for (const k of KEYS) {
    const row = await page.getByTestId(`binding-${k}`).evaluate((el) => el.closest('tr').dataset.scenario);
    assert.equal(row, D[k].binding, `${k}: the ◆ is in its binding scenario's row`);
  }
  assert.ok((await page.getByTestId('binding-note').textContent()).includes(`bound by ${D.robust.binding}`));

  // The bars: a_w (MC) above, one Pf panel per constraint with its allowed line.
  await assertPlotDrawn(page, 'scenarios-plot');
  const fig = await page.evaluate(() => {
    const gd = document.querySelector('[data-testid=scenarios-plot]');
    return { data: gd._fullData.map((d) => ({ name: d.name, x: [...d.x], y: [...d.y], yaxis: d.yaxis })),
      shapes: gd._fullLayout.shapes.map((s) => s.y0), ann: gd._fullLayout.annotations.map((a) => [a.text, a.x]) };
  });
  for (const [j, k] of KEYS.entries()) {
    const tr = fig.data.filter((d) => d.name === ['Reference', 'B (deterministic)', 'A (robust)'][j]);
    assert.equal(tr.length, 1 + CONS.length);
    assert.deepEqual(tr[0].x, SCEN.map((s) => s.name));
    tr[0].y.forEach((y, i) => close(y, D[k].scenarios[i].monte_carlo.aw_mean, `${k} bar aw ${i}`));
    for (let c = 0; c < CONS.length; c++) {
      assert.equal(tr[c + 1].yaxis, `y${c + 2}`);
      tr[c + 1].y.forEach((y, i) => close(y, D[k].scenarios[i].constraints[c].mc_p_fail * 100, `${k} bar Pf #${c} ${i}`));
    }
  }
  CONS.forEach((c, i) => close(fig.shapes[i], (1 - c.reliability) * 100, `allowed line #${i}`));
  assert.deepEqual(fig.ann.find((a) => a[0] === 'binds A'), ['binds A', D.robust.binding]);
  await page.getByTestId('scenarios-card').scrollIntoViewIfNeeded();
  await screenshot(page, 'scenarios-card-1280.png', false);
  await page.setViewportSize({ width: 400, height: 800 });
  await plotsFit(page);
  await noHorizontalOverflow(page, 'scenarios at 400 px');
  await page.getByTestId('scenarios-card').scrollIntoViewIfNeeded();
  await screenshot(page, 'scenarios-card-400.png', false);
  con.check();
  await page.close();
});

test('the New-job card\'s scenario editor makes the job\'s scenarios; Clone fills them back in', async () => {
  const page = await context.newPage();
  await page.setViewportSize({ width: 1280, height: 900 });
  const con = watchConsole(page);
  await page.goto(`${base}/`);
  await formReady(page);
  if (await page.locator('[data-testid=preset-paper]').count()) await page.check('[data-testid=preset-paper]');
  await page.fill('#f-name', 'card scenarios');
  for (let i = 0; i < 3; i++) await page.click('[data-testid=add-scenario]');
  const row = (i) => page.locator('[data-testid=scenario-row]').nth(i);
  await row(0).locator('[data-field=name]').fill('town');
  await row(0).locator('[data-field=road_class]').selectOption('C');
  await row(0).locator('[data-field=speed]').fill('12');
  await row(1).locator('[data-action=remove-scenario]').click();
  await row(1).locator('[data-field=name]').fill('laden');
  await row(1).locator('[data-field=weight]').fill('3');
  await row(1).locator('[data-field=ms_mean]').fill('880');
  await page.selectOption('[data-testid=scenario-combine]', 'worst');
  await page.getByTestId('scenarios-editor').scrollIntoViewIfNeeded();
  await screenshot(page, 'scenarios-editor-1280.png', false);
  await page.click('details.advanced > summary');
  await page.fill('[data-testid=advanced-editor]', JSON.stringify({ ...SMALL, evaluation: 'spectral' }));
  await page.click('[data-testid=submit-button]');
  await page.getByTestId('submitted-link').waitFor();
  const id = await page.getAttribute('[data-testid=submit-status]', 'data-job-id');
  const spec = (await api(base, 'GET', `/api/v1/jobs/${id}?view=full`)).body.spec;
  assert.equal(spec.scenario_combine, 'worst');
  assert.deepEqual(spec.scenarios.map((s) => [s.name, s.weight]), [['town', 0.25], ['laden', 0.75]], 'weights normalised');
  assert.equal(spec.scenarios[0].road_class, 'C');
  assert.equal(spec.scenarios[0].speed, 12);
  assert.equal(spec.scenarios[1].uncertain.ms.mean, 880);
  assert.equal((await waitJob(base, id, undefined, 120000)).status, 'succeeded');
  const result = (await api(base, 'GET', `/api/v1/jobs/${id}/result`)).body;

  // Without a constraints list: the paper's ws Pf per scenario.
  const { page: view, con: vcon } = await openJob(id);
  for (const [i, s0] of spec.scenarios.entries()) {
    const cell = view.locator(`[data-testid=scenarios-table] tr[data-scenario="${s0.name}"] td[data-design=robust][data-stat=ws_p_fail]`);
    assertShown(await cell.textContent(), result.designs.robust.scenarios[i].monte_carlo.p_fail * 100, `${s0.name} ws Pf`, 2);
  }
  vcon.check();
  await view.close();

  await page.goto(`${base}/#/?clone=${id}`);
  await page.waitForSelector(`[data-testid=submit-form][data-cloned-from="${id}"]`);
  assert.equal(await page.locator('[data-testid=scenario-row]').count(), 2);
  assert.equal(await row(0).locator('[data-field=name]').inputValue(), 'town');
  assert.equal(await row(0).locator('[data-field=road_class]').inputValue(), 'C');
  assert.equal(await row(1).locator('[data-field=ms_mean]').inputValue(), '880');
  assert.equal(await page.inputValue('[data-testid=scenario-combine]'), 'worst');
  const req = page.waitForRequest((r) => r.method() === 'POST' && r.url().endsWith('/api/v1/jobs'));
  await page.click('[data-testid=submit-button]');
  const body = (await req).postDataJSON();
  assert.deepEqual(body.scenarios, spec.scenarios, 'the clone sends the normalised scenarios back');
  await page.getByTestId('submitted-link').waitFor();
  con.check();
  await page.close();
});

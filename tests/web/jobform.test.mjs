// jobform.test.mjs - the New-job card's lists (issues 20, 21) in a real
// browser against a real qcard: the preset choice ("recommended" selected,
// "paper", one sentence each), the constraints editor (add, remove rows) and
// the objectives chooser, checked on the document the card sends; and a job
// submitted with constraints through the card carries them in its normalised
// job, and Clone fills them back in.
// The preset and the objectives are shown when the job schema has them;
// where this qcard's schema lacks one, the first tests add it to the schema
// the page reads (page.route), since they look only at what the card sends.
import { after, afterEach, before, test } from 'node:test';
import assert from 'node:assert/strict';
import { api, SMALL, formReady, launchBrowser, noHorizontalOverflow, screenshot, startDaemon, waitJob, watchConsole } from './lib.mjs';

let daemon;
let base;
let context;
let schema;
const pages = [];

before(async () => {
  daemon = await startDaemon({ args: ['--workers', '1', '--threads', '2', '--log-level', 'warn'] });
  base = daemon.url;
  context = await launchBrowser();
  schema = (await api(base, 'GET', '/api/v1/schema/job')).body;
});
after(async () => {
  await context?.close();
  await daemon?.stop();
});
afterEach(async () => {
  while (pages.length) await pages.pop().close();
});

const OUTS = ['ws_max', 'dtl', 'dtl_max', 'liftoff', 'aw', 'vdv', 'mtvv', 'crest'];
// The schema with the preset and robust.objectives (as the server describes
// them, or as their contract says when this qcard does not have them yet).
function withLists(s) {
  const out = structuredClone(s);
  out.properties.preset ??= { type: 'string', enum: ['paper', 'recommended'] };
  out.properties.robust.properties.objectives ??= { type: 'array', minItems: 2, maxItems: 2,
    items: { type: 'object', properties: { output: { enum: OUTS }, stat: { enum: ['mean', 'std', 'variance'] } } } };
  return out;
}

async function openForm({ patch = true } = {}) {
  const page = await context.newPage();
  pages.push(page);
  await page.setViewportSize({ width: 1280, height: 900 });
  const con = watchConsole(page);
  if (patch) {
    await page.route('**/api/v1/schema/job', async (route) => {
      const res = await route.fetch();
      await route.fulfill({ response: res, json: withLists(await res.json()) });
    });
  }
  await page.goto(`${base}/`);
  assert.equal(await formReady(page), 'schema');
  return { page, con };
}

// Submit and read the document the card sent (whatever the server answers).
async function sent(page) {
  const req = page.waitForRequest((r) => r.method() === 'POST' && r.url().endsWith('/api/v1/jobs'));
  await page.click('[data-testid=submit-button]');
  const body = (await req).postDataJSON();
  await page.waitForFunction(() => !document.querySelector('[data-testid=submit-button]').disabled);
  return body;
}

async function setRow(page, i, { output, max, reliability }) {
  const row = page.locator('[data-testid=constraint-row]').nth(i);
  await row.locator('[data-field=output]').selectOption(output);
  await row.locator('[data-field=max]').fill(String(max));
  await row.locator('[data-field=reliability]').fill(String(reliability));
}

test('the preset: recommended selected with its sentence, paper beside it; the card sends the choice', async () => {
  const { page, con } = await openForm();
  assert.ok(await page.isChecked('[data-testid=preset-recommended]'), 'recommended is selected');
  assert.ok(!await page.isChecked('[data-testid=preset-paper]'));
  const text = await page.getByTestId('preset-field').textContent();
  assert.ok(text.includes('spectral evaluation (seed-free), unscented moments, moqpso2, robust.verify and a Monte Carlo on fresh roads'), text);
  assert.ok(text.includes('the paper\'s case exactly: one road, Taylor moments, MOQPSO, Monte Carlo on the job\'s road'), text);
  await screenshot(page, 'jobform-preset-1280.png', false);
  await page.click('details.advanced > summary');
  await page.fill('[data-testid=advanced-editor]', JSON.stringify(SMALL));
  let body = await sent(page);
  assert.equal(body.preset, 'recommended');
  assert.equal(body.ws_crit, 0.3, 'without constraints the card sends ws_crit and reliability as before');
  assert.equal(body.reliability, 0.9);
  assert.equal(body.constraints, undefined);
  assert.equal(body.robust.objectives, undefined, 'the paper\'s objectives are not sent');
  assert.equal(body.robust.budget, SMALL.robust.budget, 'the advanced fields merge in');
  assert.equal(body.robust.algorithm, undefined, 'the optimizer is the setup\'s unless chosen');
  assert.equal(await page.inputValue('[data-testid=algorithm-select]'), '');
  await page.check('[data-testid=preset-paper]');
  await page.selectOption('[data-testid=algorithm-select]', 'moqpso');
  body = await sent(page);
  assert.equal(body.preset, 'paper');
  assert.equal(body.robust.algorithm, 'moqpso', 'an optimizer chosen on the card is sent, even the paper\'s');
  con.check([{ re: /status of 400|Bad Request/, times: schema.properties.preset ? 0 : 2 }]);
});

test('the constraints editor and the objectives chooser make the job\'s lists', async () => {
  const { page, con } = await openForm();
  await page.check('[data-testid=preset-paper]'); // the paper's setup: the cheaper job
  assert.equal(await page.locator('[data-testid=constraint-row]').count(), 0, 'no rows: the paper\'s constraint');
  for (let i = 0; i < 3; i++) await page.click('[data-testid=add-constraint]');
  await setRow(page, 0, { output: 'ws_max', max: 0.28, reliability: 0.9 });
  await setRow(page, 1, { output: 'liftoff', max: 0.01, reliability: 0.95 });
  await setRow(page, 2, { output: 'dtl', max: 0.08, reliability: 0.9 });
  await page.locator('[data-testid=constraint-row]').nth(1).locator('[data-action=remove-constraint]').click();
  assert.equal(await page.locator('[data-testid=constraint-row]').count(), 2);
  assert.ok(await page.isDisabled('#f-ws_crit') && await page.isDisabled('#f-reliability'), 'the list decides ws_crit and reliability');
  await page.selectOption('[data-testid=objective-1-output]', 'dtl');
  await page.selectOption('[data-testid=objective-1-stat]', 'mean');
  await page.getByTestId('constraints-editor').scrollIntoViewIfNeeded();
  await screenshot(page, 'jobform-lists-1280.png', false);
  await page.setViewportSize({ width: 400, height: 800 });
  await noHorizontalOverflow(page, 'the card\'s lists at 400 px');
  await page.getByTestId('constraints-editor').scrollIntoViewIfNeeded();
  await screenshot(page, 'jobform-lists-400.png', false);
  await page.setViewportSize({ width: 1280, height: 900 });
  await page.click('details.advanced > summary');
  await page.fill('[data-testid=advanced-editor]', JSON.stringify(SMALL));
  const body = await sent(page);
  assert.deepEqual(body.constraints, [{ output: 'ws_max', max: 0.28, reliability: 0.9 }, { output: 'dtl', max: 0.08, reliability: 0.9 }]);
  assert.ok(!('ws_crit' in body) && !('reliability' in body), 'ws_crit and reliability are left to the list');
  assert.deepEqual(body.robust.objectives, [{ output: 'aw', stat: 'mean' }, { output: 'dtl', stat: 'mean' }]);
  assert.equal(body.robust.particles, SMALL.robust.particles);
  // Reset: back to no rows and the paper's objectives.
  await page.click('button:text("Reset to defaults")');
  assert.equal(await page.locator('[data-testid=constraint-row]').count(), 0);
  assert.equal(await page.inputValue('[data-testid=objective-1-stat]'), 'variance');
  assert.ok(!await page.isDisabled('#f-ws_crit'));
  con.check([{ re: /status of 400|Bad Request/, times: schema.properties.robust.properties.objectives ? 0 : 1 }]);
});

test('a job submitted through the card with constraints carries them; Clone fills them back in', async () => {
  const { page, con } = await openForm({ patch: false });
  if (schema.properties.preset) await page.check('[data-testid=preset-paper]');
  await page.fill('#f-name', 'card constraints');
  await page.click('[data-testid=add-constraint]');
  await page.click('[data-testid=add-constraint]');
  await setRow(page, 0, { output: 'ws_max', max: 0.29, reliability: 0.85 });
  await setRow(page, 1, { output: 'aw', max: 0.6, reliability: 0.9 });
  await page.click('details.advanced > summary');
  await page.fill('[data-testid=advanced-editor]', JSON.stringify(SMALL));
  await page.click('[data-testid=submit-button]');
  await page.getByTestId('submitted-link').waitFor();
  const id = await page.getAttribute('[data-testid=submit-status]', 'data-job-id');
  const job = (await api(base, 'GET', `/api/v1/jobs/${id}?view=full`)).body;
  assert.deepEqual(job.spec.constraints, [{ output: 'ws_max', max: 0.29, reliability: 0.85 }, { output: 'aw', max: 0.6, reliability: 0.9 }]);
  assert.equal(job.spec.ws_crit, 0.29, 'ws_crit follows the first ws_max entry');
  assert.equal(job.spec.reliability, 0.85);
  assert.equal((await waitJob(base, id)).status, 'succeeded');
  const result = (await api(base, 'GET', `/api/v1/jobs/${id}/result`)).body;
  assert.equal(result.designs.robust.constraints.length, 2);

  await page.goto(`${base}/#/?clone=${id}`);
  await page.waitForSelector(`[data-testid=submit-form][data-cloned-from="${id}"]`);
  const rows = page.locator('[data-testid=constraint-row]');
  assert.equal(await rows.count(), 2);
  assert.equal(await rows.nth(0).locator('[data-field=output]').inputValue(), 'ws_max');
  assert.equal(await rows.nth(0).locator('[data-field=max]').inputValue(), '0.29');
  assert.equal(await rows.nth(0).locator('[data-field=reliability]').inputValue(), '0.85');
  assert.equal(await rows.nth(1).locator('[data-field=output]').inputValue(), 'aw');
  const adv = JSON.parse(await page.inputValue('[data-testid=advanced-editor]'));
  assert.equal(adv.constraints, undefined, 'the list is on the card, not in the advanced editor');
  if (schema.properties.preset) {
    assert.ok(!await page.isChecked('[data-testid=preset-paper]') && !await page.isChecked('[data-testid=preset-recommended]'), 'a clone chooses no preset');
    assert.ok(await page.getByTestId('preset-none').isVisible());
  }
  const body = await sent(page);
  assert.deepEqual(body.constraints, job.spec.constraints, 'the clone sends the same list');
  assert.equal(body.preset, undefined, 'a clone sends no preset');
  con.check();
});

test('the default setup: a job submitted as the card stands is "recommended", expanded in its normalised job; Clone keeps those fields', async (t) => {
  if (!schema.properties.preset) { t.skip('this qcard has no presets'); return; }
  const { page, con } = await openForm({ patch: false });
  await page.fill('#f-name', 'card recommended');
  await page.click('details.advanced > summary');
  await page.fill('[data-testid=advanced-editor]', JSON.stringify(SMALL));
  await page.click('[data-testid=submit-button]');
  await page.getByTestId('submitted-link').waitFor();
  const id = await page.getAttribute('[data-testid=submit-status]', 'data-job-id');
  const spec = (await api(base, 'GET', `/api/v1/jobs/${id}?view=full`)).body.spec;
  assert.equal(spec.preset, 'recommended');
  assert.equal(spec.evaluation, 'spectral');
  assert.equal(spec.uq?.method, 'unscented');
  assert.equal(spec.robust.algorithm, 'moqpso2');
  assert.ok(spec.robust.verify && typeof spec.robust.verify === 'object', 'robust.verify');
  assert.equal(spec.monte_carlo.roads, 'fresh');
  assert.equal(spec.robust.budget, SMALL.robust.budget, 'the card\'s own fields win');

  await page.goto(`${base}/#/?clone=${id}`);
  await page.waitForSelector(`[data-testid=submit-form][data-cloned-from="${id}"]`);
  assert.equal(await page.inputValue('[data-testid=algorithm-select]'), 'moqpso2', 'the optimizer the preset chose, on the card');
  const req = page.waitForRequest((r) => r.method() === 'POST' && r.url().endsWith('/api/v1/jobs'));
  await page.click('[data-testid=submit-button]');
  const body = (await req).postDataJSON();
  assert.equal(body.preset, undefined, 'no preset re-added');
  await page.waitForFunction(() => document.querySelector('[data-testid=submit-status]')?.dataset.jobId);
  const id2 = await page.getAttribute('[data-testid=submit-status]', 'data-job-id');
  assert.notEqual(id2, id);
  const spec2 = (await api(base, 'GET', `/api/v1/jobs/${id2}?view=full`)).body.spec;
  const { preset, ...rest } = spec;
  assert.deepEqual(spec2, rest, 'the clone is the same job, without the preset\'s name');
  await api(base, 'POST', `/api/v1/jobs/${id2}/cancel`);

  // Its view: the statistics table names the moments by the uq method.
  assert.equal((await waitJob(base, id, undefined, 180000)).status, 'succeeded');
  const D = (await api(base, 'GET', `/api/v1/jobs/${id}/result`)).body.designs;
  await page.goto(`${base}/#/jobs/${id}`);
  await page.waitForSelector(`[data-testid=job-view][data-id="${id}"][data-rendered=true]`, { timeout: 60000 });
  assert.ok((await page.locator('[data-testid=stats-table] thead').textContent()).includes('unscented'));
  assert.equal(await page.getByTestId('settings-preset').textContent(), 'recommended');
  for (const k of ['reference', 'deterministic', 'robust']) {
    const cell = await page.locator(`[data-testid=stats-table] tr[data-row=${k}] td[data-stat=aw_mean][data-src=taylor]`).textContent();
    assert.equal(cell, D[k].uq.aw_mean.toFixed(4), `${k}: the uq block's mean`);
  }
  con.check();
});

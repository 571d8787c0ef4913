// scenarios.test.mjs - issue 21, section 1: operating scenarios through the API.
// Bad lists are 400 problem+json naming each field's path and rule (an
// override breaks the job's own rules at its path under /scenarios/i); a
// small 3-scenario job (city: class C 10 m/s; motorway: class A 33 m/s;
// rough laden: class D 15 m/s with ms + 150 kg) runs, its normalised spec
// carries the normalised weights and the overrides, every design has the
// three scenario blocks, A's combined means are the weighted sums of its
// scenario means, and the laden scenario binds. client() validates every
// response against the schemas. About 10 s.
// Run with tests/api/run.sh [build/qcard].
import { describe, it } from 'node:test';
import assert from 'node:assert/strict';
import { startDaemon, client, waitFor, terminal, expectRefusals } from './lib.mjs';

const SMALL = {
  road: { duration: 2 },
  robust: { particles: 10, budget: 3000 },
  deterministic: { particles: 10, budget: 2000 },
  monte_carlo: { samples: 400 },
};
const MS = 730; // the default uncertain.ms.mean (kg)
const SCENARIOS = [
  { name: 'city', weight: 2, road_class: 'C', speed: 10 },
  { name: 'motorway', weight: 1, road_class: 'A', speed: 33 },
  { name: 'rough laden', weight: 1, road_class: 'D', speed: 15, uncertain: { ms: { mean: MS + 150 } } },
];

const rel = (a, b) => Math.abs(a - b) / Math.abs(b);

describe('scenarios (issue 21, section 1)', () => {
  it('refuses bad lists with 400s that name the paths', async () => {
    const d = await startDaemon({});
    const c = client(d);
    try {
      const cases = [
        [{ scenarios: [] }, '/scenarios', /1 to 16/],
        [{ scenarios: [{ name: 'a', foo: 1 }] }, '/scenarios/0/foo', /unknown field/],
        [{ scenarios: [{ weight: 1 }] }, '/scenarios/0/name', /is required/],
        [{ scenarios: [{ name: 'a' }, { name: 'a' }] }, '/scenarios/1/name', /unique/],
        [{ scenarios: [{ name: 'x'.repeat(41) }] }, '/scenarios/0/name', /1 to 40/],
        [{ scenarios: [{ name: 'a', weight: 0 }] }, '/scenarios/0/weight', /> 0/],
        [{ scenarios: [{ name: 'a', speed: -1 }] }, '/scenarios/0/speed', /> 0/],
        [{ scenarios: [{ name: 'a', road_class: 'Z' }] }, '/scenarios/0/road_class', /./],
        [{ scenarios: [{ name: 'a', road: { duration: -1 } }] }, '/scenarios/0/road/duration', /> 0/],
        [{ scenarios: [{ name: 'a', road: { bumps: 1 } }] }, '/scenarios/0/road/bumps', /unknown field/],
        [{ scenarios: [{ name: 'a', uncertain: { css: { std: 1 } } }] }, '/scenarios/0/uncertain/css', /ms, mc and kp1/],
        [{ scenarios: [{ name: 'a', uncertain: { ms: { mean: -5 } } }] }, '/scenarios/0/uncertain/ms/mean', /./],
        [{ problem: 'zdt1', scenarios: [{ name: 'a' }] }, '/scenarios', /suspension/],
        [
          { robust: { particles: 10, budget: 600 }, scenarios: [{ name: 'a' }, { name: 'b' }, { name: 'c' }] },
          '/robust/budget',
          />= 900 with these scenarios/,
        ],
        [
          { road: { duration: 50, realisations: 40 }, robust: { budget: 432000 }, deterministic: { budget: 72000 },
            scenarios: ['a', 'b', 'c', 'd', 'e', 'f', 'g', 'h', 'i'].map((name) => ({ name })) },
          '/scenarios',
          /road samples|samples in all/,
        ],
        [{ scenario_combine: 'worst' }, '/scenario_combine', /needs "scenarios"/],
        [{ scenario_combine: 'max', scenarios: [{ name: 'a' }] }, '/scenario_combine', /weighted.*worst/],
        [
          { evaluation: 'spectral', scenarios: [{ name: 'a', road: { profile: { dx: 0.1, z: [0, 0.01, 0] } } }] },
          '/scenarios/0',
          /overrides, \/evaluation/,
        ],
      ];
      await expectRefusals(c, cases);
    } finally {
      assert.equal((await d.stop()).code, 0, d.stderr);
    }
  });

  it('a 3-scenario job: every design in every scenario, combined by the weights, laden binds', async () => {
    const d = await startDaemon({});
    const c = client(d);
    try {
      const r = await c.post('/api/v1/jobs', { json: { ...SMALL, scenarios: SCENARIOS } });
      assert.equal(r.status, 202, r.text.slice(0, 300));
      const done = await waitFor(c, r.body.id, terminal, 120000);
      assert.equal(done.status, 'succeeded', JSON.stringify(done.error));
      const res = await c.get(`/api/v1/jobs/${r.body.id}/result`);
      assert.equal(res.status, 200);
      const spec = res.body.job;
      assert.equal(spec.scenario_combine, 'weighted');
      assert.deepEqual(spec.scenarios.map((s) => s.weight), [0.5, 0.25, 0.25], 'normalised weights');
      assert.equal(spec.scenarios[2].uncertain.ms.mean, MS + 150);
      assert.equal(spec.scenarios[1].road_class, 'A');
      assert.equal(spec.scenarios[0].road, undefined, 'only the overrides are shown');
      for (const name of ['reference', 'robust', 'deterministic']) {
        const dz = res.body.designs[name];
        assert.deepEqual(dz.scenarios.map((s) => s.name), SCENARIOS.map((s) => s.name), name);
        const w = dz.scenarios.map((s) => s.weight);
        const sum = (f) => dz.scenarios.reduce((t, s, i) => t + w[i] * f(s), 0);
        assert.ok(rel(dz.aw, sum((s) => s.aw)) <= 1e-9, `${name}: aw`);
        assert.ok(rel(dz.taylor.aw_mean, sum((s) => s.taylor.aw_mean)) <= 1e-9, `${name}: taylor aw_mean`);
        assert.ok(rel(dz.monte_carlo.aw_mean, sum((s) => s.monte_carlo.aw_mean)) <= 1e-9, `${name}: mc aw_mean`);
        assert.ok(Math.abs(dz.monte_carlo.p_fail - sum((s) => s.monte_carlo.p_fail)) <= 1e-12, `${name}: Pf`);
        assert.equal(dz.monte_carlo.samples, 3 * SMALL.monte_carlo.samples);
        for (const s of dz.scenarios) {
          assert.equal(s.monte_carlo.samples, SMALL.monte_carlo.samples);
          assert.equal(typeof s.feasible, 'boolean');
        }
        // Class A at 33 m/s is gentler than class D at 15 m/s for every design.
        assert.ok(dz.scenarios[1].aw < dz.scenarios[2].aw, `${name}: motorway smoother than rough`);
        assert.equal(dz.binding, 'rough laden', `${name}: the laden car is closest to its limit`);
      }
      const A = res.body.designs.robust;
      const limit = (s) => s.monte_carlo.p_fail - 0.1;
      assert.ok(limit(A.scenarios[2]) >= Math.max(limit(A.scenarios[0]), limit(A.scenarios[1])));
      for (const wn of res.body.warnings)
        if (wn.code === 'robust-design-misses-target') assert.match(wn.message, /^scenario "/);
    } finally {
      assert.equal((await d.stop()).code, 0, d.stderr);
    }
  });

  it('with the ride figures, constraints, unscented moments and NSGA-II: the blocks fit the schema', async () => {
    const d = await startDaemon({});
    const c = client(d);
    try {
      const job = {
        uq: { method: 'unscented' },
        road: { duration: 1 },
        robust: { particles: 10, budget: 3000, algorithm: 'nsga2' },
        deterministic: { particles: 10, budget: 2000 },
        monte_carlo: { samples: 300 },
        outputs: { ride: true },
        constraints: [
          { output: 'ws_max', max: 0.3, reliability: 0.9 },
          { output: 'dtl', max: 0.3, reliability: 0.9 },
        ],
        scenario_combine: 'worst',
        scenarios: [SCENARIOS[0], SCENARIOS[2]],
      };
      const r = await c.post('/api/v1/jobs', { json: job });
      assert.equal(r.status, 202, r.text.slice(0, 300));
      const done = await waitFor(c, r.body.id, terminal, 120000);
      assert.equal(done.status, 'succeeded', JSON.stringify(done.error));
      const res = await c.get(`/api/v1/jobs/${r.body.id}/result`);
      assert.equal(res.status, 200);
      assert.equal(res.body.job.scenario_combine, 'worst');
      for (const name of ['reference', 'robust', 'deterministic']) {
        const dz = res.body.designs[name];
        assert.equal(dz.scenarios.length, 2);
        for (const s of dz.scenarios) {
          assert.equal(typeof s.dtl, 'number', `${name} ${s.name}: ride figures`);
          assert.equal(s.uq.method, 'unscented', `${name} ${s.name}: the uq block`);
          assert.equal(typeof s.uq.dtl_mean, 'number', `${name} ${s.name}: ride moments`);
          assert.equal(s.constraints.length, 2);
          assert.equal(s.constraints[1].output, 'dtl');
        }
        // Each design-level constraint entry is its binding scenario's.
        dz.constraints.forEach((k, i) => {
          assert.equal(k.mc_p_fail, Math.max(...dz.scenarios.map((s) => s.constraints[i].mc_p_fail)), `${name} ${k.output}`);
        });
      }
    } finally {
      assert.equal((await d.stop()).code, 0, d.stderr);
    }
  });
});

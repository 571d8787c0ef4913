// constraints.test.mjs - issue 20, section 2: "constraints" through the API.
// A bad list is a 400 problem+json naming each field's path and rule (the
// consistency rule with ws_crit/reliability names both paths); a small
// constraints job runs, its normalised spec carries the list, and every
// design of its result has the constraints block in the job's order, fitting
// result.schema.json (client() validates every response). About 10 s.
// Run with tests/api/run.sh [build/qcard].
import { describe, it } from 'node:test';
import assert from 'node:assert/strict';
import { startDaemon, client, waitFor, terminal, expectRefusals } from './lib.mjs';

const SMALL = {
  evaluation: 'spectral',
  road: { duration: 1 },
  robust: { particles: 10, budget: 3000 },
  deterministic: { particles: 10, budget: 2000 },
  monte_carlo: { samples: 1000 },
};

describe('constraints (issue 20, section 2)', () => {
  it('refuses bad lists with 400s that name the paths', async () => {
    const d = await startDaemon({});
    const c = client(d);
    try {
      const cases = [
        [{ constraints: [] }, '/constraints', /1 to 8/],
        [{ constraints: [{ output: 'comfort', max: 1 }] }, '/constraints/0/output', /must be one of/],
        [{ constraints: [{ output: 'dtl' }] }, '/constraints/0/max', /is required/],
        [{ constraints: [{ output: 'dtl', max: 0.1, reliability: 1 }] }, '/constraints/0/reliability', /<= 0.999999/],
        [{ constraints: [{ output: 'dtl', max: 0.1, x: 1 }] }, '/constraints/0/x', /unknown field/],
        [{ evaluation: 'spectral', constraints: [{ output: 'mtvv', max: 1 }] }, '/constraints/0/output', /spectral/],
        [{ ws_crit: 0.25, constraints: [{ output: 'ws_max', max: 0.3 }] }, '/ws_crit', /\/constraints\/0\/max/],
        [{ reliability: 0.95, constraints: [{ output: 'ws_max', max: 0.3, reliability: 0.9 }] }, '/reliability', /\/constraints\/0\/reliability/],
      ];
      await expectRefusals(c, cases);
    } finally {
      assert.equal((await d.stop()).code, 0, d.stderr);
    }
  });

  it('a small constraints job: its spec carries the list, each design its constraints block', async () => {
    const d = await startDaemon({});
    const c = client(d);
    try {
      const constraints = [
        { output: 'ws_max', max: 0.3, reliability: 0.9 },
        { output: 'dtl', max: 0.08, reliability: 0.9 },
      ];
      const r = await c.post('/api/v1/jobs', { json: { ...SMALL, constraints } });
      assert.equal(r.status, 202, r.text.slice(0, 300));
      const done = await waitFor(c, r.body.id, terminal, 120000);
      assert.equal(done.status, 'succeeded', JSON.stringify(done.error));
      const res = await c.get(`/api/v1/jobs/${r.body.id}/result`);
      assert.equal(res.status, 200);
      assert.deepEqual(res.body.job.constraints, constraints);
      for (const name of ['reference', 'robust', 'deterministic']) {
        const dz = res.body.designs[name];
        assert.equal(dz.constraints.length, 2, name);
        dz.constraints.forEach((k, i) => {
          assert.equal(k.output, constraints[i].output);
          assert.equal(k.max, constraints[i].max);
          assert.ok(k.mc_p_fail >= k.mc_p_fail_ci[0] && k.mc_p_fail <= k.mc_p_fail_ci[1], `${name} ${k.output}`);
          assert.equal(k.mc_p_fail, k.mc_failures / 1000);
        });
        const any = dz.constraints_any;
        assert.ok(any.mc_failures >= Math.max(...dz.constraints.map((k) => k.mc_failures)));
        assert.equal(typeof dz.dtl, 'number', 'a constrained ride figure is in the design');
      }
      // The dtl constraint of A holds under the approximation when the run is feasible.
      if (res.body.feasible) assert.equal(res.body.designs.robust.constraints[1].violation, 0);
      for (const w of res.body.warnings) assert.match(w.message, /constraint \d/, 'every warning names its constraint');
    } finally {
      assert.equal((await d.stop()).code, 0, d.stderr);
    }
  });
});

// objectives.test.mjs - issue 20, section 3: robust.objectives through the
// API. A bad list is a 400 problem+json at its path; a small [aw mean, dtl
// mean] job runs, its normalised spec carries the list, the result has the
// objectives block, its front points the named keys (equal to f1, f2) and
// fit result.schema.json (client() validates every response), and the
// pareto.csv headers carry the objectives' names and units, its columns the
// front's numbers. About 5 s. Run with tests/api/run.sh [build/qcard].
import { describe, it } from 'node:test';
import assert from 'node:assert/strict';
import { startDaemon, client, waitFor, terminal, expectRefusals } from './lib.mjs';

const objectives = [
  { output: 'aw', stat: 'mean' },
  { output: 'dtl', stat: 'mean' },
];
const SMALL = {
  evaluation: 'spectral',
  road: { duration: 2 },
  robust: { particles: 10, budget: 4000, objectives },
  deterministic: { particles: 10, budget: 2000 },
  monte_carlo: { samples: 200 },
};

describe('objectives (issue 20, section 3)', () => {
  it('refuses bad lists at their paths, runs a comfort - road-holding front', async () => {
    const d = await startDaemon({});
    const c = client(d);
    try {
      const cases = [
        [{ robust: { objectives: [{ output: 'aw' }] } }, '/robust/objectives', /exactly 2/],
        [{ robust: { objectives: [{ output: 'aw' }, { output: 'grip' }] } }, '/robust/objectives/1/output', /must be one of/],
        [{ robust: { objectives: [{ output: 'aw', stat: 'p95' }, { output: 'dtl' }] } }, '/robust/objectives/0/stat', /must be one of/],
        [{ robust: { objectives: [{ output: 'dtl' }, { output: 'dtl' }] } }, '/robust/objectives/1', /must differ/],
      ];
      await expectRefusals(c, cases);

      const r = await c.post('/api/v1/jobs', { json: SMALL });
      assert.equal(r.status, 202, r.text.slice(0, 300));
      const done = await waitFor(c, r.body.id, terminal, 120000);
      assert.equal(done.status, 'succeeded', JSON.stringify(done.error));
      const res = (await c.get(`/api/v1/jobs/${r.body.id}/result`)).body;
      assert.deepEqual(res.job.robust.objectives, objectives);
      assert.deepEqual(res.objectives, [
        { output: 'aw', stat: 'mean', name: 'aw_mean', unit: 'm/s^2' },
        { output: 'dtl', stat: 'mean', name: 'dtl_mean', unit: '' },
      ]);
      assert.ok(res.pareto.length >= 2);
      for (const p of res.pareto) {
        assert.equal(p.aw_mean, p.f1);
        assert.equal(p.dtl_mean, p.f2);
        assert.equal(p.aw_std, undefined);
      }
      const csv = await c.get(`/api/v1/jobs/${r.body.id}/pareto.csv`);
      assert.equal(csv.status, 200);
      const lines = csv.text.trim().split('\r\n');
      const head = lines[0].split(',');
      assert.deepEqual(head.slice(4, 7), ['aw_mean [m/s^2]', 'dtl_mean [1]', 'ws_mean [m]']);
      assert.equal(lines.length, res.pareto.length + 1);
      lines.slice(1).forEach((l, i) => {
        const v = l.split(',');
        assert.equal(Number(v[4]), res.pareto[i].f1);
        assert.equal(Number(v[5]), res.pareto[i].f2);
      });
    } finally {
      assert.equal((await d.stop()).code, 0, d.stderr);
    }
  });
});

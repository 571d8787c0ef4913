// preset.test.mjs - issue 21, section 2: "preset" through the API. A job
// submitted with "preset": "recommended" is stored with the expanded fields
// in its normalised spec (and the record of the preset), its own fields win,
// its result carries the same job, and a bad name is a 400 at /preset.
// About 3 s. Run with tests/api/run.sh [build/qcard].
import { describe, it } from 'node:test';
import assert from 'node:assert/strict';
import { startDaemon, client, waitFor, terminal } from './lib.mjs';

describe('preset (issue 21, section 2)', () => {
  it('expands into the normalised spec; a bad name is a 400 at /preset', async () => {
    const d = await startDaemon({});
    const c = client(d);
    try {
      const bad = await c.post('/api/v1/jobs', { json: { preset: 'fastest' } });
      assert.equal(bad.status, 400);
      assert.match(bad.headers.get('content-type'), /problem\+json/);
      assert.ok(bad.body.errors.find((e) => e.path === '/preset' && /must be one of/.test(e.message)),
        JSON.stringify(bad.body.errors));

      const job = {
        preset: 'recommended',
        robust: { particles: 10, budget: 3000, verify: { candidates: 2, samples: 200 } },
        deterministic: { particles: 10, budget: 2000 },
        monte_carlo: { samples: 200, road_pool: 16 },
      };
      const r = await c.post('/api/v1/jobs', { json: job });
      assert.equal(r.status, 202, r.text.slice(0, 300));
      const spec = r.body.spec;
      assert.equal(spec.preset, 'recommended');
      assert.equal(spec.evaluation, 'spectral');
      assert.equal(spec.uq.method, 'unscented');
      assert.equal(spec.robust.algorithm, 'moqpso2');
      assert.deepEqual(spec.robust.verify, { candidates: 2, samples: 200, rounds: 1 });
      assert.equal(spec.robust.particles, 10, "the document's own fields win");
      assert.equal(spec.monte_carlo.roads, 'fresh');
      assert.equal(spec.monte_carlo.road_pool, 16);
      const done = await waitFor(c, r.body.id, terminal, 120000);
      assert.equal(done.status, 'succeeded', JSON.stringify(done.error));
      const res = (await c.get(`/api/v1/jobs/${r.body.id}/result`)).body;
      assert.equal(res.job.preset, 'recommended');
      assert.equal(res.job.evaluation, 'spectral');
      assert.ok(Array.isArray(res.designs.robust.monte_carlo.p_fail_ci_roads), 'validated on fresh roads');
      // Resubmitting the normalised spec (what Clone does) gives the same spec.
      const { conventions, ...again } = spec;
      const r2 = await c.post('/api/v1/jobs', { json: again });
      assert.equal(r2.status, 202, r2.text.slice(0, 300));
      assert.deepEqual(r2.body.spec, spec);
    } finally {
      assert.equal((await d.stop()).code, 0, d.stderr);
    }
  });
});

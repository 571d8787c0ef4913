// shutdown.test.mjs - issue 16, item 7: SIGTERM must not wait for a road
// build. The road of a job (20,000 spectral lines over 200,000 steps: about
// 4 * 10^9 sine updates, seconds of one core) is built before the first step
// of the pipeline; the build now polls the exec cancel callback, so a
// shutdown releases the job at once and the next start builds it again. About
// 5 s. Run with tests/api/run.sh [build/qcard].
import { describe, it } from 'node:test';
import assert from 'node:assert/strict';
import { startDaemon, client, waitFor, terminal, sleep, tmpdir } from './lib.mjs';

const BIG_ROAD = {
  name: 'big road', road: { duration: 200, psd: { lines: 20000 } },
  robust: { particles: 10, budget: 1000 }, deterministic: { particles: 10, budget: 1000 },
  monte_carlo: { samples: 10 },
};

describe('shutdown (issue 16, item 7)', () => {
  it('SIGTERM while a 20,000-line road is being built: prompt exit, the job released', async () => {
    const dir = tmpdir('bigroad');
    let d = await startDaemon({ dir, args: ['--workers', '1', '--threads', '1'] });
    let c = client(d);
    const j = (await c.post('/api/v1/jobs', { json: BIG_ROAD })).body;
    const running = await waitFor(c, j.id, (x) => terminal(x) || x.status === 'running');
    assert.equal(running.status, 'running');
    assert.equal(running.progress.simulations, 0, 'still building its road');
    await sleep(300);
    const t0 = Date.now();
    const e = await d.stop('SIGTERM');
    const ms = Date.now() - t0;
    assert.equal(e.code, 0, d.stderr);
    assert.ok(ms < 2000, `SIGTERM took ${ms} ms (it waited for the road build)`);
    assert.match(d.stderr, /interrupted while its road was being built; released for the next start/);
    // The next start finds it queued, its attempt not counted.
    d = await startDaemon({ dir, db: d.db, args: ['--workers', '1', '--threads', '1'] });
    c = client(d);
    try {
      const again = (await c.get(`/api/v1/jobs/${j.id}`)).body;
      assert.ok(['queued', 'running'].includes(again.status), again.status);
      assert.ok(again.attempts <= 1, `attempts ${again.attempts}`);
      // A cancel reaches a road build too.
      await waitFor(c, j.id, (x) => terminal(x) || x.status === 'running');
      await c.post(`/api/v1/jobs/${j.id}/cancel`);
      const done = await waitFor(c, j.id, terminal, 5000);
      assert.equal(done.status, 'cancelled');
    } finally {
      assert.equal((await d.stop()).code, 0, d.stderr);
    }
  });
});

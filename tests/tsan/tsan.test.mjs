// tsan.test.mjs - the TSan-built daemon under concurrent use (tests/tsan/run.sh).
// Every HTTP thread, job runner, the lease keeper and the compute pool run at
// once: parallel polling, cancel (queued and running), delete, evaluate,
// metrics, a SIGTERM mid-job (checkpoint + release) and a restart that
// resumes it. Passes when every job ends as expected and neither run of the
// daemon reports a data race or a lock-order inversion (TSan exits 66 then).
import { describe, it } from 'node:test';
import assert from 'node:assert/strict';
import { startDaemon, client, waitFor, terminal, tmpdir } from '../api/lib.mjs';

const ZDT = (seed, budget = 20000) => ({ problem: 'zdt1', seed, robust: { budget } });
const LONG = ZDT(1, 20000000); // stopped long before its end
function noRace(d) {
  const i = d.stderr.indexOf('WARNING: ThreadSanitizer');
  assert.equal(i, -1, d.stderr.slice(i, i + 6000));
}

describe('concurrency under TSan', () => {
  it('workers, keeper, pool and HTTP threads together; SIGTERM mid-job; restart', { timeout: 240000 }, async () => {
    const dir = tmpdir('tsan');
    const args = ['--workers', '2', '--threads', '2', '--http-threads', '2'];
    let d = await startDaemon({ dir, args });
    const alive = [d];
    try {
      let c = client(d);
      const long = (await c.post('/api/v1/jobs', { json: LONG })).body.id;
      const ids = [];
      for (let i = 2; i <= 6; i++) ids.push((await c.post('/api/v1/jobs', { json: ZDT(i) })).body.id);
      let polling = true;
      let polls = 0;
      const pollers = Array.from({ length: 6 }, (_, k) => (async () => {
        for (let n = 0; polling; n++) {
          const p = k % 3 === 0 ? '/api/v1/jobs?limit=10' : k % 3 === 1 ? `/api/v1/jobs/${ids[1 + (n % 4)]}` : '/metrics';
          const r = await c.get(p, { validate: false });
          assert.equal(r.status, 200, p);
          polls++;
        }
      })());
      try {
        // Cancel the last small job (queued or running, whichever it is now).
        const k = await c.post(`/api/v1/jobs/${ids[4]}/cancel`);
        assert.ok([202, 409].includes(k.status));
        const ev = await c.post('/api/v1/evaluate', { json: { mc: 0, taylor: false, job: { road: { duration: 0.2 } } } });
        assert.equal(ev.status, 200, ev.text);
        for (const id of ids.slice(0, 4)) assert.equal((await waitFor(c, id, terminal, 120000)).status, 'succeeded');
        assert.equal((await c.del(`/api/v1/jobs/${ids[0]}`)).status, 204);
        const mid = await waitFor(c, long, (j) => terminal(j) || (j.status === 'running' && j.progress.simulations > 0), 60000);
        assert.equal(mid.status, 'running');
      } finally {
        polling = false;
        await Promise.allSettled(pollers);
      }
      for (const p of pollers) await p; // a failed poll fails the test
      let e = await d.stop('SIGTERM');
      noRace(d);
      assert.equal(e.code, 0, d.stderr.slice(-3000));
      assert.match(d.stderr, new RegExp(`job ${long}: checkpointed`));

      d = await startDaemon({ dir, db: d.db, args });
      alive.push(d);
      c = client(d);
      const other = (await c.post('/api/v1/jobs', { json: ZDT(9) })).body.id;
      assert.equal((await waitFor(c, long, (j) => terminal(j) || j.status === 'running', 60000)).status, 'running');
      assert.equal((await c.post(`/api/v1/jobs/${long}/cancel`)).status, 202);
      assert.equal((await waitFor(c, long, terminal, 60000)).status, 'cancelled');
      assert.equal((await waitFor(c, other, terminal, 120000)).status, 'succeeded');
      e = await d.stop('SIGTERM');
      noRace(d);
      assert.equal(e.code, 0, d.stderr.slice(-3000));
      console.log(`tsan: ${polls} concurrent polls during the jobs, no report`);
    } finally {
      for (const x of alive) await x.stop('SIGKILL'); // no-op when already stopped
    }
  });
});

// crash.test.mjs - the store's crash points on PostgreSQL: qcard killed with
// SIGKILL inside the commits that matter, then restarted on the same
// database. Run by tests/pg/run.sh (QCAR_API_DB_URL, QCAR_PSQL).
//
// QCARD_TEST_CRASH=POINT:N:WHEN (server/store/store.c, inert unless set) is
// the same hook tests/crash aims at SQLite with: the N-th commit of a
// submission, a claim, a checkpoint or a result kills the process before the
// COMMIT, during it (a thread fires SIGKILL 0-2 ms into the round trip) or
// after it (committed, nobody told). Each round starts qcard with one point
// on an idle queue, submits one job, and waits for the self-kill; then a
// clean qcard on the same database requeues the dead process's job at start
// (same host, dead pid) and finishes it. After every round, on the database:
// every job succeeded exactly once (one result row, one "succeeded" event)
// with the result a SQLite daemon gives the same job (cost aside).
import { describe, it, before, after } from 'node:test';
import assert from 'node:assert/strict';
import { execFileSync } from 'node:child_process';
import path from 'node:path';
import {
  PG_URL, freshDb, startDaemon, client, waitFor, terminal, withoutCost, tmpdir,
} from '../api/lib.mjs';

const PSQL = process.env.QCAR_PSQL ?? 'psql';
assert.ok(PG_URL, 'run through tests/pg/run.sh (QCAR_API_DB_URL)');
const sql = (db, q) => execFileSync(PSQL, [db, '-XAtc', q], { encoding: 'utf8' }).trim();

// About a second or two of one compute thread, with a checkpoint at each of
// its phase changes (so checkpoint #2 is reached early).
const job = (seed) => ({
  name: `pgcrash-${seed}`, seed, road: { duration: 2 },
  robust: { particles: 20, budget: 150000 }, deterministic: { particles: 20, budget: 50000 },
  monte_carlo: { samples: 2000 },
});
// Inside a checkpoint's commit first (the point this test must prove), then
// the other protocol moments.
const POINTS = [
  'checkpoint:2:during', 'checkpoint:1:before', 'checkpoint:1:after', 'result:1:during',
  'result:1:after', 'claim:1:during', 'submit:1:during',
];
const ARGS = ['--workers', '1', '--threads', '1'];

// p, or null after ms (the timer cleared either way, so it keeps nothing alive).
function within(p, ms) {
  let timer;
  const late = new Promise((res) => { timer = setTimeout(() => res(null), ms); });
  return Promise.race([p, late]).finally(() => clearTimeout(timer));
}

describe('crash points on PostgreSQL: SIGKILL inside commits, then a restart', () => {
  let ref, db;
  const refResults = new Map();
  async function reference(spec) {
    const key = JSON.stringify(spec);
    if (!refResults.has(key)) {
      const c = client(ref);
      const s = await c.post('/api/v1/jobs', { json: spec });
      assert.equal(s.status, 202);
      const j = await waitFor(c, s.body.id, terminal, 120000);
      assert.equal(j.status, 'succeeded');
      refResults.set(key, withoutCost((await c.get(`/api/v1/jobs/${s.body.id}/result`)).body));
    }
    return refResults.get(key);
  }
  before(async () => {
    ref = await startDaemon({ db: path.join(tmpdir('pgcrash-ref'), 'ref.db'), args: ARGS });
    db = freshDb(tmpdir('pgcrash'));
  });
  after(async () => { await ref?.stop(); });

  for (const [round, point] of POINTS.entries()) {
    it(`${point}: the job still finishes exactly once, with the uninterrupted result`, { timeout: 240000 }, async () => {
      const spec = job(round + 1);
      const d = await startDaemon({ db, args: ARGS, env: { QCARD_TEST_CRASH: point } });
      // A submission killed inside its commit gets no answer (and may or may
      // not be stored); every other round's submission is a 202.
      let status = 0;
      try {
        status = (await client(d).post('/api/v1/jobs', { json: spec })).status;
      } catch { /* killed mid-request */ }
      if (!point.startsWith('submit')) assert.equal(status, 202);
      const e = await within(d.exited, 120000);
      if (!e) d.proc.kill('SIGKILL');
      assert.equal(e?.sig, 'SIGKILL', `${point} not reached in 120 s:\n${d.stderr.slice(-2000)}`);
      assert.match(d.stderr, /QCARD_TEST_CRASH: SIGKILL at/);

      // With the instance dead: nothing duplicated, nothing half-written.
      assert.equal(sql(db, 'SELECT count(*) FROM (SELECT job_id FROM results GROUP BY job_id HAVING count(*) > 1) t'), '0');
      assert.equal(sql(db, "SELECT count(*) FROM results r JOIN jobs j ON j.id = r.job_id WHERE j.status <> 'succeeded'"), '0');
      assert.equal(sql(db, "SELECT count(*) FROM jobs WHERE status = 'succeeded' AND id NOT IN (SELECT job_id FROM results)"), '0');

      // A clean instance on the same host takes the orphan over at start.
      const d2 = await startDaemon({ db, args: ARGS });
      try {
        const ids = sql(db, `SELECT id FROM jobs WHERE name = '${spec.name}'`).split('\n').filter(Boolean);
        assert.ok(ids.length === 1 || (point.startsWith('submit') && ids.length === 0), `${ids.length} jobs stored`);
        for (const id of ids) {
          const j = await waitFor(client(d2), id, terminal, 180000, 200);
          assert.equal(j.status, 'succeeded', JSON.stringify(j.error));
          const r = await client(d2).get(`/api/v1/jobs/${id}/result`);
          assert.equal(r.status, 200);
          assert.deepEqual(withoutCost(r.body), await reference(spec));
          assert.equal(sql(db, `SELECT count(*) FROM events WHERE job_id = '${id}' AND kind = 'succeeded'`), '1');
          assert.equal(sql(db, `SELECT count(*) FROM results WHERE job_id = '${id}'`), '1');
          const kinds = sql(db, `SELECT string_agg(kind, ',' ORDER BY seq) FROM events WHERE job_id = '${id}'`);
          console.log(`# ${point}: attempts ${j.attempts}, events ${kinds}`);
        }
      } finally {
        assert.equal((await d2.stop()).code, 0, d2.stderr.slice(-3000));
      }
      assert.equal(sql(db, "SELECT count(*) FROM jobs WHERE status <> 'succeeded'"), '0');
    });
  }
});

// lease.test.mjs - issue 16, item 1: live jobs must not be reaped.
//
// - Two daemons on one SQLite file with the shortest lease qcard accepts:
//   every job runs once (today's code took --lease-seconds 1 and renewed
//   every second whatever the lease, so leases expired between renewals and
//   the other daemon, or the daemon itself, took healthy jobs back).
// - One daemon, a write lock held by another process for longer than the
//   lease (a backup, an external BEGIN IMMEDIATE): the renewals cannot land,
//   and yet the daemon must not reap its own live job when the lock goes.
// The store's contract suite (tests/store) covers the rest of item 1 on both
// backends: stalls are counted only for claims that stored no checkpoint,
// and the reaper skips the leases its caller holds.
// SQLite only (the PostgreSQL lease tests are tests/pg/pg.test.mjs).
// About 25 s. Run with tests/api/run.sh [build/qcard].
import { describe, it } from 'node:test';
import assert from 'node:assert/strict';
import { spawn, spawnSync } from 'node:child_process';
import path from 'node:path';
import { startDaemon, client, waitFor, terminal, tmpdir, sleep, PG_URL, QCARD } from './lib.mjs';

// About 2 s of one core each (the paper's case with a smaller Monte Carlo).
const JOB = { monte_carlo: { samples: 2000 } };

// The shortest --lease-seconds this qcard takes: 1 where it takes 1, else
// the minimum its refusal names.
function shortestLease() {
  const r = spawnSync(QCARD, ['--lease-seconds', '1', '--help'], { encoding: 'utf8' });
  if (r.status === 0) return 1;
  const m = r.stderr.match(/from (\d+) to/);
  assert.ok(m, `qcard refused --lease-seconds 1 without naming its minimum: ${r.stderr}`);
  return Number(m[1]);
}

async function submitAll(c, n, job) {
  const ids = [];
  for (let i = 0; i < n; i++) {
    const r = await c.post('/api/v1/jobs', { json: { ...job, seed: i + 1 } });
    assert.equal(r.status, 202, r.text);
    ids.push(r.body.id);
  }
  return ids;
}

describe('leases (issue 16, item 1)', { skip: PG_URL ? 'SQLite files only' : false }, () => {
  it('the shortest lease is refused below the minimum, with the minimum named', () => {
    const min = shortestLease();
    assert.ok(min >= 3, `qcard takes --lease-seconds ${min}: renewals cannot be spaced inside it`);
  });

  it('two daemons on one file, the shortest lease: every job runs exactly once', async () => {
    const lease = String(shortestLease());
    const dir = tmpdir('lease2');
    const db = path.join(dir, 'qcar.db');
    const args = ['--workers', '1', '--threads', '1', '--lease-seconds', lease];
    const a = await startDaemon({ dir, db, args: [...args, '--instance', 'a'] });
    const b = await startDaemon({ dir, db, args: [...args, '--instance', 'b'] });
    try {
      const ca = client(a);
      const ids = await submitAll(ca, 2, JOB);
      // While they run, the lease left of every running job (read from the
      // file, as another process would) never falls below a quarter of the
      // lease: renewals come every third of it.
      await waitFor(ca, ids[0], (j) => terminal(j) || j.status === 'running');
      let least = Infinity;
      for (let i = 0; i < 30; i++) {
        const r = spawnSync('sqlite3', [db, "SELECT lease_until FROM jobs WHERE status = 'running'"], { encoding: 'utf8' });
        const now = Date.now();
        for (const t of r.stdout.split('\n').filter(Boolean)) least = Math.min(least, Number(t) - now);
        await sleep(97);
      }
      assert.ok(least >= Number(lease) * 250, `a running job had only ${least} ms of its ${lease} s lease left`);
      const done = [];
      for (const id of ids) done.push(await waitFor(ca, id, terminal, 180000, 200));
      for (const j of done) {
        assert.equal(j.status, 'succeeded', `${j.id}: ${JSON.stringify(j.error)}`);
        assert.equal(j.attempts, 1, `${j.id} was taken over (attempts ${j.attempts}, instance ${j.instance})`);
      }
      assert.doesNotMatch(a.stderr + b.stderr, /lease lost|expired lease/);
    } finally {
      assert.equal((await a.stop()).code, 0, a.stderr);
      assert.equal((await b.stop()).code, 0, b.stderr);
    }
  });

  it('a lock held past the lease: the daemon does not reap its own live job', async () => {
    const dir = tmpdir('leaselock');
    const d = await startDaemon({ dir, args: ['--workers', '1', '--threads', '1', '--lease-seconds', '3'] });
    const c = client(d);
    let locker;
    try {
      const long = { road: { duration: 2 }, robust: { budget: 600000 }, deterministic: { budget: 200000 } };
      const r = await c.post('/api/v1/jobs', { json: long });
      assert.equal(r.status, 202);
      await waitFor(c, r.body.id, (j) => terminal(j) || (j.status === 'running' && j.progress.simulations > 0));
      // Another process takes the write lock and keeps it 7 s (> 2 leases).
      locker = spawn('sqlite3', [d.db], { stdio: ['pipe', 'pipe', 'pipe'] });
      let out = '';
      locker.stdout.on('data', (x) => { out += x; });
      locker.stdin.write('.timeout 20000\nBEGIN IMMEDIATE;\nSELECT \'locked\';\n');
      const t0 = Date.now();
      while (!out.includes('locked')) {
        assert.ok(Date.now() - t0 < 20000, 'the lock was never taken');
        await sleep(20);
      }
      await sleep(7000);
      locker.stdin.end('COMMIT;\n');
      await new Promise((res) => locker.on('exit', res));
      const j = await waitFor(c, r.body.id, terminal, 240000, 200);
      assert.equal(j.status, 'succeeded', JSON.stringify(j.error));
      assert.equal(j.attempts, 1, 'the job was taken back from its own live runner');
      assert.doesNotMatch(d.stderr, /reaper: \d+ expired lease/);
      assert.doesNotMatch(d.stderr, /lease lost/);
    } finally {
      if (locker && locker.exitCode === null) locker.kill();
      assert.equal((await d.stop()).code, 0, d.stderr);
    }
  });
});

// crash.test.mjs - kill -9 in a loop while jobs run, restart, and check that
// the queue loses nothing and duplicates nothing (SERVICE-NOTES §5.5).
//
// Each round starts qcard on the same database and ends with a SIGKILL:
// - aimed: QCARD_TEST_CRASH=POINT:N:WHEN (server/store/store.c, inert unless set)
//   makes qcard kill itself at the N-th commit of a checkpoint, a result, a
//   claim or a submission, before the COMMIT, during it (a thread fires
//   SIGKILL 0-2 ms into it: inside the WAL write or its fsync) or after it;
// - timed: the test sends SIGKILL at a random moment (0.2-3 s in).
// Between rounds, with qcard dead: PRAGMA integrity_check is "ok", every job
// that got a 202 exists, no job has more than one result row or more than
// one "succeeded" event. New jobs are submitted during the rounds, so kills
// also land among submissions. Finally qcard runs without kills until every
// job is terminal: each must have succeeded exactly once, with a result equal
// byte for byte (cost.wall_seconds and cost.threads aside) to `qcar run` of
// the job's normalised spec, run without interruption.
//
// Run with tests/crash/run.sh [build/qcard] (QCAR_CRASH_ROUNDS, default 14).
import { describe, it } from 'node:test';
import assert from 'node:assert/strict';
import { spawn, execFile, execFileSync } from 'node:child_process';
import fs from 'node:fs';
import path from 'node:path';
import { ROOT, QCARD, tmpdir, sleep } from '../api/lib.mjs';

const QCAR = process.env.QCAR_BIN ?? path.join(path.dirname(QCARD), 'qcar');
const ROUNDS = Number(process.env.QCAR_CRASH_ROUNDS ?? 14);
// About 2 s of one compute thread each, with several checkpoints and phases.
const job = (seed) => ({
  name: `crash ${seed}`, seed, road: { duration: 2 },
  robust: { particles: 20, budget: 600000 }, deterministic: { particles: 20, budget: 200000 },
  monte_carlo: { samples: 4000 },
});
// The aimed rounds (the rest are timed): every window at least once.
const AIMED = [
  'checkpoint:1:before', 'checkpoint:2:during', 'checkpoint:1:after', 'result:1:before',
  'submit:1:during', 'result:1:during', 'result:1:after', 'checkpoint:3:during', 'claim:1:during',
  'result:1:during',
];

function sql(db, q) {
  const out = execFileSync('sqlite3', ['-json', db, q], { encoding: 'utf8' }).trim();
  return out ? JSON.parse(out) : [];
}

// Start qcard; resolves {proc, base, exited} once it listens, or {died} if
// it was killed (by its crash point) before that.
function start(db, env = {}) {
  const proc = spawn(QCARD, ['--listen', '127.0.0.1:0', '--db', db, '--workers', '2', '--threads', '2',
    '--schema-dir', path.join(ROOT, 'schema'), '--web', path.join(ROOT, 'web')],
  { env: { ...process.env, ...env }, stdio: ['ignore', 'pipe', 'pipe'] });
  let stderr = '';
  proc.stderr.on('data', (d) => { stderr += d; });
  const exited = new Promise((res) => proc.on('exit', (code, sig) => res({ code, sig })));
  return new Promise((resolve, reject) => {
    let out = '';
    const timer = setTimeout(() => reject(new Error(`qcard did not start:\n${stderr}`)), 15000);
    proc.stdout.on('data', (d) => {
      out += d;
      const m = out.match(/listening on (http:\/\/\S+)/);
      if (m) { clearTimeout(timer); resolve({ proc, base: m[1], exited, get stderr() { return stderr; } }); }
    });
    exited.then((e) => {
      clearTimeout(timer);
      if (e.sig === 'SIGKILL') resolve({ proc, died: true, exited, get stderr() { return stderr; } });
      else reject(new Error(`qcard exited ${e.code} ${e.sig}:\n${stderr}`));
    });
  });
}

async function post(base, body) {
  try {
    const r = await fetch(`${base}/api/v1/jobs`, {
      method: 'POST', headers: { 'content-type': 'application/json' }, body: JSON.stringify(body),
    });
    const j = r.status === 202 ? await r.json() : null;
    return { status: r.status, id: j?.id };
  } catch {
    return { status: 0 }; // killed mid-request: no 202, no promise made
  }
}

// The invariants that must hold whenever qcard is dead.
function checkDb(db, accepted, where) {
  assert.deepEqual(sql(db, 'PRAGMA integrity_check'), [{ integrity_check: 'ok' }], `${where}: integrity_check`);
  const rows = sql(db, 'SELECT id, status FROM jobs');
  const ids = new Set(rows.map((r) => r.id));
  for (const id of accepted) assert.ok(ids.has(id), `${where}: job ${id} got a 202 and is gone`);
  const dupRes = sql(db, 'SELECT job_id, count(*) AS n FROM results GROUP BY job_id HAVING n > 1');
  assert.deepEqual(dupRes, [], `${where}: a job with two results`);
  const dupEv = sql(db, "SELECT job_id, count(*) AS n FROM events WHERE kind = 'succeeded' GROUP BY job_id HAVING n > 1");
  assert.deepEqual(dupEv, [], `${where}: a job that succeeded twice`);
  const orphanRes = sql(db, "SELECT r.job_id FROM results r JOIN jobs j ON j.id = r.job_id WHERE j.status <> 'succeeded'");
  assert.deepEqual(orphanRes, [], `${where}: a result of a job that has not succeeded`);
  const noRes = sql(db, "SELECT id FROM jobs WHERE status = 'succeeded' AND id NOT IN (SELECT job_id FROM results)");
  assert.deepEqual(noRes, [], `${where}: a succeeded job without its result`);
  return rows;
}

// Result text with the two fields allowed to differ zeroed.
function normal(text) {
  return text.trimEnd()
    .replace(/"wall_seconds":[-0-9.eE+]+/, '"wall_seconds":0')
    .replace(/("cost":\{[^}]*"threads":)\d+/, '$10');
}

describe('crash safety: SIGKILL at random moments and inside commits', () => {
  it(`${ROUNDS} kills, then every accepted job finishes exactly once with the uninterrupted result`, async () => {
    const dir = tmpdir('crash');
    const db = path.join(dir, 'qcar.db');
    const accepted = [];
    const log = [];
    let seed = 1, kills = 0, aimedHit = 0;
    const aimedQueue = [...AIMED];
    const t0 = Date.now();
    for (let round = 0; round < ROUNDS; round++) {
      // A job orphaned QCD_MAX_ATTEMPTS (5) times in a row without storing
      // a checkpoint fails by design (a job that keeps killing its daemon
      // must not loop forever), so a job that will have four such stalls once
      // this round's start requeues it (a running job's claim counts then,
      // unless it stored a checkpoint) is let finish before the next kill.
      const danger = round === 0 ? [] : sql(db, "SELECT id FROM jobs WHERE (status = 'queued' AND stalls >= 4) OR (status = 'running' AND progressed = 0 AND stalls >= 3)").map((r) => r.id);
      const aimed = !danger.length && round % 3 !== 2 && aimedQueue.length ? aimedQueue.shift() : null;
      const d = await start(db, aimed ? { QCARD_TEST_CRASH: aimed } : {});
      let how = '';
      if (danger.length && !d.died) {
        const until = Date.now() + 60000;
        while (sql(db, `SELECT count(*) AS n FROM jobs WHERE status IN ('queued', 'running') AND id IN (${danger.map((x) => `'${x}'`).join(',')})`)[0].n > 0) {
          assert.ok(Date.now() < until, 'a job with four stalls did not finish in 60 s');
          await sleep(200);
        }
        how = `(let ${danger.length} job(s) with 4 stalls finish) `;
      }
      if (!d.died) {
        // Keep four jobs in flight: a round always has work to be killed in.
        const live = sql(db, "SELECT count(*) AS n FROM jobs WHERE status IN ('queued', 'running')")[0].n;
        const want = round === 0 ? 4 : Math.max(0, 4 - live) + (aimed?.startsWith('submit') ? 1 : 0);
        for (let i = 0; i < want; i++) {
          const r = await post(d.base, job(seed++));
          if (r.status === 202) accepted.push(r.id);
        }
        if (aimed) {
          const e = await Promise.race([d.exited, sleep(20000).then(() => null)]);
          if (e) { how = `${aimed} (self-kill)`; aimedHit++; } else { d.proc.kill('SIGKILL'); await d.exited; how = `${aimed} not reached in 20 s: SIGKILL`; }
        } else {
          const ms = 200 + Math.floor(Math.random() * 2800);
          const e = await Promise.race([d.exited, sleep(ms).then(() => null)]);
          assert.equal(e, null, `round ${round}: qcard exited by itself:\n${d.stderr}`);
          d.proc.kill('SIGKILL');
          await d.exited;
          how += `timed SIGKILL after ${ms} ms`;
        }
      } else {
        how = `${aimed} (self-kill before listening)`;
        aimedHit++;
      }
      kills++;
      const rows = checkDb(db, accepted, `after round ${round}`);
      const by = {};
      for (const r of rows) by[r.status] = (by[r.status] ?? 0) + 1;
      log.push(`  round ${String(round).padStart(2)}: ${how.padEnd(46)} jobs ${JSON.stringify(by)}`);
    }

    // The final run: no kills, every job to its end.
    const d = await start(db);
    let rows;
    const deadline = Date.now() + 180000;
    for (;;) {
      rows = sql(db, 'SELECT id, status, attempts FROM jobs');
      if (rows.every((r) => ['succeeded', 'failed', 'cancelled'].includes(r.status))) break;
      assert.ok(Date.now() < deadline, `jobs not finished: ${JSON.stringify(rows)}`);
      await sleep(250);
    }
    const results = {};
    for (const r of rows) {
      const res = await fetch(`${d.base}/api/v1/jobs/${r.id}/result`);
      results[r.id] = { status: res.status, text: await res.text() };
      const spec = await (await fetch(`${d.base}/api/v1/jobs/${r.id}?view=full`)).json();
      results[r.id].spec = spec.spec;
    }
    d.proc.kill('SIGTERM');
    const e = await d.exited;
    assert.equal(e.code, 0, d.stderr);
    checkDb(db, accepted, 'at the end');
    const events = sql(db, "SELECT job_id, count(*) AS n FROM events WHERE kind = 'succeeded' GROUP BY job_id");
    const succeeded = Object.fromEntries(events.map((x) => [x.job_id, x.n]));

    // Every job: succeeded exactly once, and its result is that of an uninterrupted run.
    const refDir = tmpdir('crash-ref');
    let compared = 0;
    const refs = {};
    const lanes = [0, 1].map(async (lane) => {
      for (let i = lane; i < rows.length; i += 2) {
        const f = path.join(refDir, `${rows[i].id}.json`);
        fs.writeFileSync(f, JSON.stringify(results[rows[i].id].spec));
        refs[rows[i].id] = await new Promise((res, rej) => execFile(QCAR, ['run', f, '--threads', '1', '--quiet'],
          { encoding: 'utf8', maxBuffer: 64 << 20 }, (err, out) => (err ? rej(err) : res(out))));
      }
    });
    await Promise.all(lanes);
    for (const r of rows) {
      assert.equal(r.status, 'succeeded', `job ${r.id}: ${r.status} ${JSON.stringify(sql(db, `SELECT error_message FROM jobs WHERE id = '${r.id}'`))}`);
      assert.equal(succeeded[r.id], 1, `job ${r.id}: succeeded ${succeeded[r.id]} times`);
      assert.equal(results[r.id].status, 200);
      const ref = refs[r.id];
      assert.equal(normal(results[r.id].text), normal(ref), `job ${r.id}: the result differs from an uninterrupted qcar run`);
      compared++;
    }
    const attempts = rows.map((r) => r.attempts);
    console.log(`crash test: ${kills} kills (${aimedHit} at commit points), ${accepted.length} jobs accepted, ` +
      `${rows.length} in the database, ${compared} results identical to qcar run; attempts per job ${JSON.stringify(attempts)}; ` +
      `${((Date.now() - t0) / 1000).toFixed(1)} s`);
    console.log(log.join('\n'));
    assert.ok(kills >= 10);
    // A submission killed inside its commit may be stored without its 202
    // having reached the client: such a job must run like any other (checked
    // above), but no job may appear from nowhere.
    assert.ok(rows.length - accepted.length <= 1, `${rows.length} jobs stored, ${accepted.length} accepted`);
  });
});

// bounds.test.mjs - issue 16, item 6: one client must not be able to fill the
// disk. The queue has a cap by default (--max-queue 1000), a job's stored
// form has a cap (request + normalised spec: 2 MiB, 413 job-too-large past
// it), and --retain-finished keeps the database to the newest N finished
// jobs (their results and events go with them). Settings go in as QCARD_*
// variables, which a qcard that does not know them ignores. About 25 s.
// Run with tests/api/run.sh [build/qcard].
import { describe, it } from 'node:test';
import assert from 'node:assert/strict';
import { execFileSync } from 'node:child_process';
import { startDaemon, client, waitFor, terminal, sleep, PG_URL } from './lib.mjs';

const ZDT = { problem: 'zdt1', robust: { budget: 4000 } };
// Keeps the one worker busy for minutes (cancelled at the end).
const LONG = { road: { duration: 2 }, robust: { budget: 10000000 } };

describe('bounds on what is stored (issue 16, item 6)', () => {
  it('a job whose stored form passes 2 MiB is refused with 413 job-too-large', async () => {
    const d = await startDaemon({});
    try {
      // Under the 1 MiB body cap, but its spec writes every point out again.
      const z = new Array(200000).fill('1e-7').join(',');
      const body = `{"road":{"profile":{"dx":0.01,"z":[${z}]}},"model":{"dt":0.001}}`;
      assert.ok(body.length < 1024 * 1024);
      const r = await client(d).post('/api/v1/jobs', { body, headers: { 'content-type': 'application/json' } });
      assert.equal(r.status, 413, r.text.slice(0, 300));
      assert.equal(r.body.type, 'urn:qcar:problem:job-too-large');
      assert.match(r.body.detail, /the limit is 2097152/);
    } finally {
      assert.equal((await d.stop()).code, 0, d.stderr);
    }
  });

  // The queue is filled to 999 through the file (998 copies of a submitted
  // job in one transaction: 1000 submissions would take half a minute), then
  // through the API to the cap and past it. SQLite only.
  it('the queue has a cap without --max-queue: the 1001st queued job gets 429', { skip: PG_URL ? 'fills the queue through the SQLite file' : false }, async () => {
    const d = await startDaemon({ args: ['--workers', '1'] });
    const c = client(d);
    try {
      const long = await c.post('/api/v1/jobs', { json: LONG });
      await waitFor(c, long.body.id, (j) => terminal(j) || j.status === 'running');
      assert.equal((await c.post('/api/v1/jobs', { json: ZDT })).status, 202);
      execFileSync('sqlite3', ['-cmd', '.timeout 5000', d.db, `
        WITH RECURSIVE n(i) AS (SELECT 1 UNION ALL SELECT i + 1 FROM n WHERE i < 998)
        INSERT INTO jobs (id, name, status, request, spec, created_at, updated_at)
        SELECT printf('ff%030x', i), name, 'queued', request, spec, created_at, updated_at
        FROM n, (SELECT * FROM jobs WHERE status = 'queued' LIMIT 1);`]);
      const last = await c.post('/api/v1/jobs', { json: ZDT });
      assert.equal(last.status, 202, 'the 1000th queued job is accepted');
      const over = await c.post('/api/v1/jobs', { json: ZDT });
      assert.equal(over.status, 429, `${over.status}: ${execFileSync("sqlite3", [d.db, "SELECT status, count(*) FROM jobs GROUP BY status"], { encoding: "utf8" })}`);
      assert.match(over.body.detail, /1000 jobs are queued/);
      assert.ok(over.headers.get('retry-after'));
      await c.post(`/api/v1/jobs/${long.body.id}/cancel`);
    } finally {
      assert.equal((await d.stop()).code, 0, d.stderr);
    }
  });

  it('--retain-finished 3: only the 3 newest finished jobs stay, with their results', async () => {
    const d = await startDaemon({ env: { QCARD_RETAIN_FINISHED: '3' }, args: ['--workers', '1'] });
    const c = client(d);
    try {
      const ids = [];
      for (let i = 0; i < 6; i++) {
        const r = await c.post('/api/v1/jobs', { json: { ...ZDT, seed: i + 1 } });
        ids.push(r.body.id);
        await waitFor(c, r.body.id, terminal);
      }
      // The reaper's tick (at most 5 s) prunes.
      let items = [];
      for (let t = 0; t < 80; t++) {
        items = (await c.get('/api/v1/jobs?limit=50')).body.items.map((j) => j.id);
        if (items.length <= 3) break;
        await sleep(100);
      }
      assert.deepEqual(items, ids.slice(3).reverse(), 'the newest three remain');
      for (const id of ids.slice(3)) assert.equal((await c.get(`/api/v1/jobs/${id}/result`)).status, 200);
      assert.equal((await c.get(`/api/v1/jobs/${ids[0]}`)).status, 404);
      assert.match(d.stderr, /retention: deleted 3 finished job/);
    } finally {
      assert.equal((await d.stop()).code, 0, d.stderr);
    }
  });
});

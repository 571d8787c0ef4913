// dbfile.test.mjs - issue 16, item 3: a database deleted, moved or damaged
// under a running qcard must not go unnoticed. SQLite keeps writing through
// its open descriptors into files nobody will open again (after a restart
// every job since was gone), so before each write and on each health check
// qcard compares what the path names (device, inode of the file and its
// -wal) with what it opened; and health writes one row (at most once a
// second) so that a database that answers reads but takes no writes (a
// truncated WAL) is unhealthy too. SQLite files only. About 8 s.
// Run with tests/api/run.sh [build/qcard].
import { describe, it } from 'node:test';
import assert from 'node:assert/strict';
import fs from 'node:fs';
import { startDaemon, client, tmpdir, sleep, PG_URL } from './lib.mjs';

const ZDT = { problem: 'zdt1', robust: { budget: 4000 } };

async function unhealthy(c, state) {
  // The write probe runs at most once a second: give it two.
  let r;
  for (let i = 0; i < 25; i++) {
    r = await c.get('/api/v1/health');
    if (r.status === 503) break;
    await sleep(100);
  }
  assert.equal(r.status, 503, `health still says ${r.text}`);
  assert.match(r.headers.get('content-type'), /^application\/problem\+json/);
  assert.match(r.body.database, state, r.text);
  return r.body;
}

describe('the database file under a running qcard (issue 16, item 3)', { skip: PG_URL ? 'SQLite files only' : false }, () => {
  for (const how of ['rm', 'mv']) {
    it(`${how} q.db q.db-wal q.db-shm: health 503 "replaced", writes 503 database-replaced, an error logged`, async () => {
      const d = await startDaemon({ dir: tmpdir(`dbgone-${how}`) });
      const c = client(d);
      try {
        assert.equal((await c.post('/api/v1/jobs', { json: ZDT })).status, 202);
        assert.equal((await c.get('/api/v1/health')).status, 200);
        for (const ext of ['', '-wal', '-shm']) {
          if (how === 'rm') fs.rmSync(d.db + ext, { force: true });
          else if (fs.existsSync(d.db + ext)) fs.renameSync(d.db + ext, `${d.db}.moved${ext}`);
        }
        const p = await unhealthy(c, /^replaced$/);
        assert.match(p.detail, /deleted or moved away/);
        for (let i = 0; i < 3; i++) {
          const r = await c.post('/api/v1/jobs', { json: ZDT });
          assert.equal(r.status, 503, r.text);
          assert.equal(r.body.type, 'urn:qcar:problem:database-replaced');
        }
        assert.match(d.stderr, /error +health: the database is replaced/);
      } finally {
        assert.equal((await d.stop()).code, 0, d.stderr);
      }
    });
  }

  // Whether the read of health's ping already fails depends on what SQLite
  // has cached; the write probe fails either way.
  it('a WAL truncated under it: health 503 (unwritable, or unreachable when reads fail too)', async () => {
    const d = await startDaemon({ dir: tmpdir('dbwal') });
    const c = client(d);
    try {
      const j = await c.post('/api/v1/jobs', { json: ZDT });
      assert.equal(j.status, 202);
      assert.equal((await c.get('/api/v1/health')).status, 200);
      fs.truncateSync(d.db + '-wal', 0);
      await unhealthy(c, /^(unwritable|unreachable)$/);
      assert.equal((await c.post('/api/v1/jobs', { json: ZDT })).status, 503);
    } finally {
      await d.stop();
    }
  });
});

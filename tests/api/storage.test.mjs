// storage.test.mjs - storage faults: a damaged or foreign database file, a
// read-only database or folder, a locked database, a full disk. At start:
// a clear message and a non-zero exit. While running: 503 problem+json with
// Retry-After for the writes that cannot be stored, reads keep working, and
// nothing accepted before is lost.
//
// Read-only: the tests run as root, whom permissions do not stop, so qcard is
// run as nobody (setpriv) on files it may not write. Full disk: a 3 MiB tmpfs
// (mount works as root here; the test is skipped, and says so, where it does
// not), filled up with a filler file while qcard runs.
// Run with tests/api/run.sh [build/qcard].
import { describe, it } from 'node:test';
import assert from 'node:assert/strict';
import { spawn, spawnSync, execFileSync } from 'node:child_process';
import fs from 'node:fs';
import path from 'node:path';
import { startDaemon, client, waitFor, terminal, tmpdir, sleep, QCARD, ROOT } from './lib.mjs';

const ZDT = { problem: 'zdt1', robust: { budget: 4000 } };

// asNobody: as root, run qcard as nobody so that file permissions apply;
// any other user is subject to them already.
function runQcard(args, { asNobody: wanted = false, timeout = 20000 } = {}) {
  const asNobody = wanted && process.getuid() === 0;
  const base = ['--listen', '127.0.0.1:0', '--schema-dir', path.join(ROOT, 'schema'), '--web', path.join(ROOT, 'web'), ...args];
  const cmd = asNobody ? 'setpriv' : QCARD;
  const argv = asNobody ? ['--reuid=nobody', '--regid=nogroup', '--clear-groups', QCARD, ...base] : base;
  return spawnSync(cmd, argv, { encoding: 'utf8', timeout });
}

// A database with one finished job, made by qcard itself.
async function makeDb(dir) {
  const d = await startDaemon({ dir });
  const c = client(d);
  const r = await c.post('/api/v1/jobs', { json: ZDT });
  await waitFor(c, r.body.id, terminal);
  assert.equal((await d.stop()).code, 0);
  return { db: d.db, id: r.body.id };
}

function isProblem(r, status, type) {
  assert.equal(r.status, status, r.text);
  assert.match(r.headers.get('content-type'), /^application\/problem\+json/);
  const p = JSON.parse(r.text);
  assert.equal(p.status, status);
  if (type) assert.match(p.type, type);
  return p;
}

describe('storage faults at start', () => {
  it('a file that is not a database: a clear message, exit 1', () => {
    const dir = tmpdir('notadb');
    const db = path.join(dir, 'qcar.db');
    fs.writeFileSync(db, Buffer.alloc(8192, 0x5a));
    const r = runQcard(['--db', db]);
    assert.equal(r.status, 1, r.stderr);
    assert.match(r.stderr, /file is not a database.*restore a backup or move it away/);
    assert.equal(r.stdout, '', 'it never listened');
  });

  it('a damaged database (valid header, garbage pages): quick_check fails, exit 1, the file untouched', async () => {
    const dir = tmpdir('damaged');
    const { db } = await makeDb(dir);
    execFileSync('sqlite3', [db, 'PRAGMA wal_checkpoint(TRUNCATE)']);
    const size = fs.statSync(db).size;
    const page = 4096;
    assert.ok(size >= 4 * page);
    const fd = fs.openSync(db, 'r+');
    fs.writeSync(fd, Buffer.alloc(page, 0xa5), 0, page, 2 * page); // page 3: a b-tree page
    fs.closeSync(fd);
    const before = fs.readFileSync(db);
    const r = runQcard(['--db', db]);
    assert.equal(r.status, 1, r.stderr);
    assert.match(r.stderr, /is damaged \(|file is not a database|malformed/);
    assert.match(r.stderr, /restore a backup or move it away/);
    assert.ok(before.equals(fs.readFileSync(db)), 'qcard did not write to the damaged file');
  });

  it('a read-only database file: a clear message, exit 1', async () => {
    const dir = tmpdir('rofile');
    const { db } = await makeDb(dir);
    fs.chmodSync(dir, 0o777); // nobody may create -wal/-shm, but not write the database
    fs.chmodSync(db, 0o444);
    for (const f of [db + '-wal', db + '-shm']) fs.rmSync(f, { force: true });
    const r = runQcard(['--db', db], { asNobody: true });
    assert.equal(r.status, 1, r.stderr);
    assert.match(r.stderr, /read-only|readonly/);
    assert.equal(r.stdout, '');
  });

  it('a folder qcard may not write: a clear message, exit 1', () => {
    const dir = tmpdir('rodir');
    fs.chmodSync(dir, process.getuid() === 0 ? 0o755 : 0o555); // root's: nobody cannot create the database
    const r = runQcard(['--db', path.join(dir, 'qcar.db')], { asNobody: true });
    fs.chmodSync(dir, 0o755);
    assert.equal(r.status, 1, r.stderr);
    assert.match(r.stderr, /unable to open database file.*must be able to write the database/);
  });

  it('a database locked by another process: qcard gives up after its busy timeout, exit 1', async () => {
    const dir = tmpdir('lockstart');
    const { db } = await makeDb(dir);
    const holder = spawn('sqlite3', [db], { stdio: ['pipe', 'pipe', 'pipe'] });
    holder.stdin.write('BEGIN EXCLUSIVE;\nSELECT 1;\n');
    await new Promise((res) => holder.stdout.once('data', res));
    try {
      const t0 = Date.now();
      const r = runQcard(['--db', db]);
      assert.equal(r.status, 1, r.stderr);
      assert.match(r.stderr, /busy|locked/);
      assert.ok(Date.now() - t0 < 15000);
    } finally {
      holder.stdin.end('ROLLBACK;\n.quit\n');
    }
  });
});

describe('storage faults while running', () => {
  it('a locked database: writes answer 503 + Retry-After, reads work, then all recovers', async () => {
    const d = await startDaemon();
    const c = client(d);
    try {
      const first = await c.post('/api/v1/jobs', { json: ZDT });
      assert.equal(first.status, 202);
      await waitFor(c, first.body.id, terminal);
      const holder = spawn('sqlite3', [d.db], { stdio: ['pipe', 'pipe', 'pipe'] });
      holder.stdin.write('BEGIN EXCLUSIVE;\nSELECT 1;\n');
      await new Promise((res) => holder.stdout.once('data', res));
      const t0 = Date.now();
      const r = await c.post('/api/v1/jobs', { json: ZDT });
      const p = isProblem(r, 503, /database-busy/);
      assert.ok(r.headers.get('retry-after'));
      assert.ok(Date.now() - t0 < 5000, 'the answer comes after the 2 s busy timeout, not never');
      assert.match(p.detail, /busy/);
      assert.equal((await c.get(`/api/v1/jobs/${first.body.id}/result`)).status, 200, 'reads work under the lock (WAL)');
      holder.stdin.end('ROLLBACK;\n.quit\n');
      await new Promise((res) => holder.on('exit', res));
      const again = await c.post('/api/v1/jobs', { json: ZDT });
      assert.equal(again.status, 202);
      assert.equal((await waitFor(c, again.body.id, terminal)).status, 'succeeded');
    } finally {
      assert.equal((await d.stop()).code, 0, d.stderr);
    }
  });

  it('a full disk (tmpfs): submissions answer 503 storage-unavailable, nothing accepted is lost, space back -> all works', async (t) => {
    const mnt = tmpdir('tmpfs');
    const m = spawnSync('mount', ['-t', 'tmpfs', '-o', 'size=3m', 'tmpfs', mnt], { encoding: 'utf8' });
    if (m.status !== 0) {
      t.skip(`mount tmpfs is not possible here (${m.stderr.trim()}); full disk not simulated`);
      return;
    }
    let d;
    try {
      d = await startDaemon({ dir: mnt, db: path.join(mnt, 'qcar.db') });
      const c = client(d);
      const ids = [];
      for (let i = 0; i < 3; i++) {
        const r = await c.post('/api/v1/jobs', { json: { ...ZDT, seed: i + 1 } });
        assert.equal(r.status, 202);
        ids.push(r.body.id);
      }
      for (const id of ids) assert.equal((await waitFor(c, id, terminal)).status, 'succeeded');
      // Fill the file system to the last byte.
      const filler = path.join(mnt, 'filler');
      const fd = fs.openSync(filler, 'w');
      const block = Buffer.alloc(64 * 1024, 1);
      for (let b = block; b.length >= 1;) {
        try { fs.writeSync(fd, b); } catch { b = b.subarray(0, b.length >> 1); }
      }
      fs.closeSync(fd);
      // Submissions (with a big name, so the row needs new pages) now fail cleanly.
      let refused = 0;
      for (let i = 0; i < 5; i++) {
        const r = await c.post('/api/v1/jobs', { json: { ...ZDT, name: 'n'.repeat(200), seed: 100 + i } });
        if (r.status === 202) { ids.push(r.body.id); continue; } // fitted into a free page
        const p = isProblem(r, 503, /storage-unavailable/);
        assert.ok(r.headers.get('retry-after'));
        assert.match(p.detail, /full/);
        refused++;
      }
      assert.ok(refused > 0, 'no submission hit the full disk');
      // Reads still work; health says the database takes no writes (issue
      // 16, item 3: it said 200). Its write probe runs once a second.
      for (const id of ids.slice(0, 3)) assert.equal((await c.get(`/api/v1/jobs/${id}/result`)).status, 200);
      await sleep(1100);
      const h = await c.get('/api/v1/health');
      isProblem(h, 503, /unhealthy/);
      assert.equal(h.body.database, 'unwritable', h.text);
      fs.rmSync(filler);
      const r = await c.post('/api/v1/jobs', { json: ZDT });
      assert.equal(r.status, 202, r.text);
      await sleep(1100);
      assert.equal((await c.get('/api/v1/health')).status, 200, 'space back: healthy again');
      ids.push(r.body.id);
      for (const id of ids) assert.equal((await waitFor(c, id, terminal)).status, 'succeeded', id);
      assert.match(d.stderr, /database or disk is full/);
    } finally {
      if (d) assert.equal((await d.stop()).code, 0, d?.stderr);
      spawnSync('umount', [mnt]);
    }
  });
});

describe('a full disk at the result write (issue 16, item 7)', () => {
  // The result write failed once and gave up: the job waited for its lease
  // and was computed again. Now the write is tried again until space is back.
  it('the result write is retried; the job is not computed twice', async (t) => {
    const mnt = tmpdir('tmpfs-result');
    const m = spawnSync('mount', ['-t', 'tmpfs', '-o', 'size=3m', 'tmpfs', mnt], { encoding: 'utf8' });
    if (m.status !== 0) {
      t.skip(`mount tmpfs is not possible here (${m.stderr.trim()}); full disk not simulated`);
      return;
    }
    let d;
    const filler = path.join(mnt, 'filler');
    try {
      d = await startDaemon({ dir: mnt, db: path.join(mnt, 'qcar.db'), args: ['--workers', '1', '--lease-seconds', '3'] });
      const c = client(d);
      // A few seconds of computing, then a 100 KB result (new pages to write).
      const job = { road: { duration: 2 }, robust: { particles: 20, budget: 1000000 },
        deterministic: { particles: 20, budget: 20000 }, monte_carlo: { samples: 2000, bins: 400 } };
      const r = await c.post('/api/v1/jobs', { json: job });
      assert.equal(r.status, 202);
      await waitFor(c, r.body.id, (j) => terminal(j) || (j.status === 'running' && j.progress.simulations > 0), 60000, 20);
      const fd = fs.openSync(filler, 'w');
      const block = Buffer.alloc(64 * 1024, 1);
      for (let b = block; b.length >= 1;) {
        try { fs.writeSync(fd, b); } catch { b = b.subarray(0, b.length >> 1); }
      }
      fs.closeSync(fd);
      const t0 = Date.now();
      while (!/storing the result/.test(d.stderr)) {
        assert.ok(Date.now() - t0 < 60000, `the job never reached its result write:\n${d.stderr}`);
        await sleep(100);
      }
      await sleep(4500); // past the 3 s lease
      fs.rmSync(filler);
      const done = await waitFor(c, r.body.id, terminal, 60000);
      assert.equal(done.status, 'succeeded', JSON.stringify(done.error));
      assert.equal(done.attempts, 1, 'the job was computed again');
      assert.match(d.stderr, /storing the result failed .*trying again/);
    } finally {
      fs.rmSync(filler, { force: true });
      if (d) assert.equal((await d.stop()).code, 0, d?.stderr);
      spawnSync('umount', [mnt]);
    }
  });
});

describe('what is stored', () => {
  it('a job is stored no larger than it came (shortest reals, not 17 digits)', async () => {
    // 50,001 profile points of short decimals: 17-digit re-serialisation
    // made such a job several times larger on disk than its request.
    const z = Array.from({ length: 50001 }, (_, i) => Math.round(1e4 * 0.01 * Math.sin(i / 37)) / 1e4);
    const job = { problem: 'suspension', road: { profile: { dx: 0.002, z } }, robust: { budget: 10000 } };
    const body = JSON.stringify(job);
    const d = await startDaemon();
    const c = client(d);
    const r = await c.post('/api/v1/jobs', { json: job, validate: false });
    assert.equal(r.status, 202, r.text.slice(0, 300));
    await c.post(`/api/v1/jobs/${r.body.id}/cancel`, { validate: false });
    await d.stop();
    if (!d.db.endsWith('.db')) return; // PostgreSQL run: the same writer, read through psql elsewhere
    const sizes = execFileSync('sqlite3', [d.db, `SELECT length(request), length(spec) FROM jobs WHERE id = '${r.body.id}'`])
      .toString().trim().split('|').map(Number);
    assert.ok(sizes[0] <= body.length * 1.01, `request stored as ${sizes[0]} bytes for ${body.length} sent`);
    // The spec is the normalised job (every default) with the same profile.
    assert.ok(sizes[1] <= body.length * 1.1, `spec stored as ${sizes[1]} bytes for ${body.length} sent`);
  });
});

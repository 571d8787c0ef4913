// idempotency.test.mjs - issue 16, item 7: Idempotency-Key on submit. A
// client that lost a 202 (a timeout, a dropped connection) submits again
// with the same key and gets the job it created, not a second one. Runs on
// SQLite and, through tests/pg/run.sh, on PostgreSQL. About 3 s.
// Run with tests/api/run.sh [build/qcard].
import { describe, it } from 'node:test';
import assert from 'node:assert/strict';
import { startDaemon, client } from './lib.mjs';

const ZDT = { problem: 'zdt1', robust: { budget: 4000 } };

describe('Idempotency-Key on POST /api/v1/jobs (issue 16, item 7)', () => {
  it('same key, same job: the same job (202, its Location, Idempotent-Replayed); another job: 422', async () => {
    const d = await startDaemon({ args: ['--workers', '1'] });
    const c = client(d);
    try {
      const key = { 'idempotency-key': `k-${process.pid}-a` };
      const a = await c.post('/api/v1/jobs', { json: ZDT, headers: key });
      assert.equal(a.status, 202, a.text);
      assert.equal(a.headers.get('idempotent-replayed'), null);
      const again = await c.post('/api/v1/jobs', { json: ZDT, headers: key });
      assert.equal(again.status, 202, again.text);
      assert.equal(again.body.id, a.body.id, 'a second job was created');
      assert.equal(again.headers.get('location'), `/api/v1/jobs/${a.body.id}`);
      assert.equal(again.headers.get('idempotent-replayed'), 'true');
      // The same job document by its normalised form: defaults written out
      // (seed 1) and another key order are the same job.
      const same = await c.post('/api/v1/jobs', { json: { robust: { budget: 4000 }, seed: 1, problem: 'zdt1' }, headers: key });
      assert.equal(same.body.id, a.body.id);
      // Another document with the key: refused, nothing created.
      const other = await c.post('/api/v1/jobs', { json: { ...ZDT, seed: 2 }, headers: key });
      assert.equal(other.status, 422, other.text);
      assert.equal(other.body.type, 'urn:qcar:problem:idempotency-key-reused');
      // Another key: another job.
      const b = await c.post('/api/v1/jobs', { json: ZDT, headers: { 'idempotency-key': `k-${process.pid}-b` } });
      assert.equal(b.status, 202);
      assert.notEqual(b.body.id, a.body.id);
      // No key: every submission is a new job, as before.
      const n1 = await c.post('/api/v1/jobs', { json: ZDT });
      const n2 = await c.post('/api/v1/jobs', { json: ZDT });
      assert.notEqual(n1.body.id, n2.body.id);
      const all = (await c.get('/api/v1/jobs?limit=50')).body.items;
      assert.equal(all.length, 4, 'a, b and the two without a key');
    } finally {
      assert.equal((await d.stop()).code, 0, d.stderr);
    }
  });

  it('a malformed key is 400; a deleted job frees its key', async () => {
    const d = await startDaemon({ args: ['--workers', '1'] });
    const c = client(d);
    try {
      for (const bad of ['', 'with space', 'x'.repeat(256), 'é']) {
        const r = await c.call('POST', '/api/v1/jobs', { json: ZDT, headers: { 'idempotency-key': bad }, validate: bad !== 'é' });
        assert.equal(r.status, 400, `${JSON.stringify(bad)}: ${r.text.slice(0, 200)}`);
      }
      const key = { 'idempotency-key': 'x'.repeat(255) };
      const a = await c.post('/api/v1/jobs', { json: ZDT, headers: key });
      assert.equal(a.status, 202, 'a key of 255 characters is taken');
      await c.post(`/api/v1/jobs/${a.body.id}/cancel`);
      assert.equal((await c.del(`/api/v1/jobs/${a.body.id}`)).status, 204);
      const b = await c.post('/api/v1/jobs', { json: ZDT, headers: key });
      assert.equal(b.status, 202);
      assert.notEqual(b.body.id, a.body.id);
      assert.equal(b.headers.get('idempotent-replayed'), null);
    } finally {
      assert.equal((await d.stop()).code, 0, d.stderr);
    }
  });
});

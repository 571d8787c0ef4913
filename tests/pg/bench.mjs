// bench.mjs - jobs per minute with 1, 2 and 3 qcard instances on one
// PostgreSQL database, and the submit-to-claim latency. Not a test: run
// through tests/pg/bench.sh (which starts a throwaway cluster).
//   node bench.mjs [JOBS=60]
import { freshDb, startDaemon, client, waitFor, terminal, tmpdir, sleep } from '../api/lib.mjs';

//   QCAR_BENCH_JOB=medium: a job of about 0.5 s of one core instead of 30 ms.
const JOBS = Number(process.argv[2] ?? 60);
const MEDIUM = process.env.QCAR_BENCH_JOB === 'medium';
const job = (i) => (MEDIUM ? {
  name: `bench-${i}`, seed: 1 + i, road: { duration: 5 },
  robust: { particles: 20, budget: 40000 }, deterministic: { particles: 10, budget: 20000 },
  monte_carlo: { samples: 2000 },
} : {
  name: `bench-${i}`, seed: 1 + i, road: { duration: 1 },
  robust: { particles: 10, budget: 3000 }, deterministic: { particles: 10, budget: 2000 },
  monte_carlo: { samples: 200 },
});
const quantile = (xs, q) => xs.slice().sort((a, b) => a - b)[Math.min(xs.length - 1, Math.floor(q * xs.length))];

for (const n of [1, 2, 3]) {
  const db = freshDb(tmpdir('bench'));
  const ds = await Promise.all(Array.from({ length: n }, (_, k) =>
    startDaemon({ db, logLevel: 'warn', args: ['--workers', '1', '--threads', '1', '--instance', `b${k}`] })));
  const cs = ds.map((d) => client(d));
  // Idle latency first: one job at a time on an idle instance, submit -> started_at.
  const lat = [];
  for (let i = 0; i < 10; i++) {
    const s = await cs[i % n].post('/api/v1/jobs', { json: job(1000 + i) });
    const j = await waitFor(cs[i % n], s.body.id, terminal, 60000, 10);
    lat.push(Date.parse(j.started_at) - Date.parse(j.created_at));
  }
  const t0 = Date.now();
  const ids = [];
  for (let i = 0; i < JOBS; i++) ids.push((await cs[i % n].post('/api/v1/jobs', { json: job(i) })).body.id);
  const per = new Map();
  let last = 0;
  for (const id of ids) {
    const j = await waitFor(cs[0], id, terminal, 600000, 20);
    if (j.status !== 'succeeded') throw new Error(`${id}: ${j.status}`);
    per.set(j.instance, (per.get(j.instance) ?? 0) + 1);
    last = Math.max(last, Date.parse(j.finished_at));
  }
  const secs = (last - t0) / 1000;
  console.log(`instances ${n}: ${JOBS} jobs in ${secs.toFixed(2)} s = ${(JOBS / secs * 60).toFixed(0)} jobs/min; ` +
    `per instance ${JSON.stringify(Object.fromEntries(per))}; submit->claim on an idle instance ` +
    `median ${quantile(lat, 0.5)} ms, max ${Math.max(...lat)} ms`);
  for (const d of ds) await d.stop();
  await sleep(200);
}

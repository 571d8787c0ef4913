#!/usr/bin/env node
// How far to trust the numbers: the measurements behind the README section of
// that name. Not part of the tests (about 3 minutes of CPU on two threads).
//
//   node bench/honesty.mjs build/qcar [fresh|verify|rounds|unscented|verdict|all]
//
// fresh    the paper's case on road seeds 1-4, validated on fresh roads
//          (monte_carlo.roads = "fresh"): Pf(A) on the job's road and on the
//          next road;
// verify   road seeds 1-8 with robust.verify on (the defaults: 8 candidates x
//          5000 samples, one round): A's Pf in an independent 20,000-sample
//          Monte Carlo (`qcar eval` with job seed 1001), next to the Taylor
//          choice's;
// rounds   the same with rounds = 12 (more candidates while none passes);
// unscented  the same as verify with "uq": {"method": "unscented"} (the
//          moments the optimizer sees fixed at the cause, plus the check);
// verdict  the paper's printed ks1 bounds and road seed 8: feasible and the
//          warning codes.
import { execFileSync } from 'node:child_process';

const qcar = process.argv[2];
const what = process.argv[3] || 'all';
if (!qcar) {
  console.error('usage: node bench/honesty.mjs PATH/TO/qcar [fresh|verify|rounds|unscented|verdict|all]');
  process.exit(2);
}

function run(job) {
  const out = execFileSync(qcar, ['run', '-', '--quiet', '--threads', '2'], {
    input: JSON.stringify(job),
    maxBuffer: 1 << 28,
  });
  return JSON.parse(out);
}

function evalMc(job, design, n) {
  const d = Object.entries(design).map(([k, v]) => `${k}=${v}`).join(',');
  const out = execFileSync(qcar, ['eval', '-', '--design', d, '--mc', String(n), '--threads', '2'], {
    input: JSON.stringify(job),
    maxBuffer: 1 << 26,
  });
  return JSON.parse(out).monte_carlo;
}

const pct = (p) => (100 * p).toFixed(2);
// The interval in brackets: Wilson, or on fresh roads the one that counts a
// road's samples as a cluster (p_fail_ci_roads).
const ci = (m) => {
  const c = m.p_fail_ci_roads || m.p_fail_ci;
  return `${pct(m.p_fail)} (${pct(c[0])}-${pct(c[1])})`;
};

if (what === 'fresh' || what === 'all') {
  console.log('fresh roads, K = 1 (one road per job for the optimizers), 10,000 samples:');
  console.log('road seed | Taylor Pf(A) | Pf(A) on the job road | Pf(A) on fresh roads | Pf(B) fresh | Pf(ref) fresh');
  for (let s = 1; s <= 4; s++) {
    const job = { road: { seed: s }, monte_carlo: { roads: 'fresh' } };
    const r = run(job);
    const A = r.designs.robust;
    const onJob = evalMc({ road: { seed: s } }, A.design, 10000);
    console.log(`${s} | ${pct(A.taylor.p_fail)} | ${ci(onJob)} | ${ci(A.monte_carlo)} | ` +
      `${ci(r.designs.deterministic.monte_carlo)} | ${ci(r.designs.reference.monte_carlo)}`);
  }
}

for (const [rounds, uq] of [[1, null], [12, null], [1, 'unscented']]) {
  const mode = uq ? uq : rounds === 1 ? 'verify' : 'rounds';
  if (!(what === 'all' || what === mode))
    continue;
  console.log(`\nverification on (8 candidates x 5000 samples, ${rounds} round(s), job roads` +
    (uq ? `, uq.method ${uq}` : '') + '); independent check: qcar eval with seed 1001, 20,000 samples:');
  console.log('road seed | Taylor choice: Pf indep. | verified A: front index, verify Pf, Pf indep. | ' +
    'passed | bar (<= 11.5 %)');
  for (let s = 1; s <= 8; s++) {
    const job = { road: { seed: s }, robust: { verify: rounds === 1 ? {} : { rounds } } };
    if (uq)
      job.uq = { method: uq };
    const r = run(job);
    const v = r.verification;
    const indep = { road: { seed: s }, seed: 1001 };
    const A = r.designs.robust;
    const a = evalMc(indep, A.design, 20000);
    const t = v.taylor_choice ? evalMc(indep, v.taylor_choice.design, 20000) : null;
    const c = v.choice === null ? null : v.candidates[v.choice];
    console.log(`${s} | ${t ? ci(t) : '-'} | ${A.front_index}, ${c ? ci(c.monte_carlo) : '-'}, ${ci(a)} | ` +
      `${v.any_passed} (${v.candidates.length} verified, ${r.cost.simulations} simulations) | ` +
      `${a.p_fail <= 0.115 ? 'ok' : 'FAILS'}` +
      (r.warnings.length ? `  [${r.warnings.map((w) => w.code).join(', ')}]` : ''));
  }
}

if (what === 'verdict' || what === 'all') {
  console.log('\nverdict:');
  for (const job of [{ bounds: { ks1: [10000, 20000] } }, { road: { seed: 8 } }]) {
    const r = run(job);
    console.log(`${JSON.stringify(job)}: feasible ${r.feasible}; ` +
      r.warnings.map((w) => `${w.code}: ${w.message}`).join(' | '));
  }
}

// client.ts - a client generated from schema/openapi.yaml (openapi-typescript
// writes api.d.ts; openapi-fetch types every call by it), compiled by tsc and
// run against the real daemon by run.sh: submit a job, poll it, read the
// result and the front. A change of the document that breaks what a generated
// client relies on fails the compile or the run.
import createClient from 'openapi-fetch';
import type { paths } from './api.js';

const base = process.argv[2];
if (!base) throw new Error('usage: node client.js BASE_URL');
const client = createClient<paths>({ baseUrl: base });

function check(cond: unknown, what: string): asserts cond {
  if (!cond) throw new Error(`generated client: ${what}`);
}

async function main(): Promise<void> {
  const health = await client.GET('/api/v1/health');
  check(health.response.status === 200, `health answered ${health.response.status}`);

  const sub = await client.POST('/api/v1/jobs', {
    body: { name: 'generated client', problem: 'zdt1', robust: { budget: 2000 } },
  });
  check(sub.response.status === 202 && sub.data, `submit answered ${sub.response.status}`);
  const id: string = sub.data.id;

  let status = sub.data.status;
  for (let i = 0; i < 600 && status !== 'succeeded'; i++) {
    check(status !== 'failed' && status !== 'cancelled', `job ended ${status}`);
    await new Promise((r) => setTimeout(r, 50));
    const j = await client.GET('/api/v1/jobs/{id}', { params: { path: { id } } });
    check(j.data, `poll answered ${j.response.status}`);
    status = j.data.status;
  }
  check(status === 'succeeded', `job still ${status}`);

  const res = await client.GET('/api/v1/jobs/{id}/result', { params: { path: { id } } });
  check(res.data && Array.isArray(res.data.pareto) && res.data.pareto.length > 0, 'result has a front');
  const front = await client.GET('/api/v1/jobs/{id}/pareto', { params: { path: { id } } });
  // /pareto documents JSON and CSV answers: a JSON client gets the JSON one.
  check(front.data && typeof front.data !== 'string', 'pareto answered JSON');
  check(front.data.pareto.length === res.data.pareto.length, 'pareto slice = result front');

  const bad = await client.POST('/api/v1/jobs', { body: { speed: -1 } as never });
  check(bad.response.status === 400 && bad.error, `a bad job answered ${bad.response.status}`);
  console.log(`generated client: job ${id} succeeded, front of ${res.data.pareto.length} points, 400 with ${JSON.stringify(bad.error).length} bytes of problem`);
}

main().catch((e) => {
  console.error(e);
  process.exit(1);
});

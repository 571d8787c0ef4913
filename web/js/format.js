// format.js - how the page writes numbers, times and the front as CSV.

export const isNum = (v) => typeof v === 'number' && Number.isFinite(v);
export const DASH = '—'; // a value the result stores as null (not finite)

// Fixed decimals, as the paper's Table 2 prints them.
export function fixed(v, digits) {
  return isNum(v) ? v.toFixed(digits) : DASH;
}
// A probability in percent with fixed decimals.
export function percent(v, digits = 2) {
  return isNum(v) ? (v * 100).toFixed(digits) : DASH;
}
// A general number: 6 significant digits, no trailing zeros.
export function num(v, sig = 6) {
  if (!isNum(v)) return DASH;
  if (v === 0) return '0';
  const a = Math.abs(v);
  if (a >= 1e-4 && a < 1e9) return String(Number(v.toPrecision(sig)));
  return v.toExponential(Math.max(0, sig - 3));
}
export function expo(v, digits = 3) {
  return isNum(v) ? v.toExponential(digits) : DASH;
}

// A job id is 12 hex digits of its creation time (ms) and 20 random ones: jobs
// submitted together share the head, so the page names a job by its tail.
export const shortId = (id) => (typeof id === 'string' ? id.slice(-8) : '');

const pad = (n, w = 2) => String(n).padStart(w, '0');
// Local time as YYYY-MM-DD HH:MM:SS (the title of the element carries the UTC stamp).
export function localTime(iso) {
  if (!iso) return DASH;
  const d = new Date(iso);
  if (Number.isNaN(d.getTime())) return iso;
  return `${d.getFullYear()}-${pad(d.getMonth() + 1)}-${pad(d.getDate())} ` +
    `${pad(d.getHours())}:${pad(d.getMinutes())}:${pad(d.getSeconds())}`;
}

export function duration(seconds) {
  if (!isNum(seconds)) return DASH;
  if (seconds < 1) return `${(seconds * 1000).toFixed(0)} ms`;
  if (seconds < 120) return `${seconds.toFixed(seconds < 10 ? 2 : 1)} s`;
  const m = Math.floor(seconds / 60);
  if (m < 120) return `${m} min ${Math.round(seconds - 60 * m)} s`;
  return `${Math.floor(m / 60)} h ${m % 60} min`;
}

export const PHASES = {
  robust: 'robust optimisation (MOQPSO on the Taylor moments)',
  deterministic: 'deterministic optimisation (PSO)',
  monte_carlo: 'Monte Carlo validation',
  done: 'done',
};
export function phaseLabel(job) {
  const ph = job.progress?.phase;
  if (job.status === 'queued') return ph ? `queued (resumes in ${PHASES[ph] ?? ph})` : 'waiting in the queue';
  return PHASES[ph] ?? (ph || 'starting');
}

// CSV field: numbers in full (shortest round-trip) precision, null empty.
function cell(v) {
  if (v === null || v === undefined) return '';
  if (typeof v === 'number') return Number.isFinite(v) ? String(v) : '';
  const s = String(v);
  return /[",\n\r]/.test(s) ? `"${s.replace(/"/g, '""')}"` : s;
}

// The Pareto front of a result as CSV, columns named as in the result document.
export function paretoCsv(result) {
  const pareto = result.pareto ?? [];
  const rows = [];
  if (result.job?.problem === 'suspension' || (pareto[0] && pareto[0].design)) {
    const a = result.designs?.robust?.front_index;
    // A job's own objectives (result.objectives): their named columns where
    // the paper's aw_std was.
    const named = Array.isArray(result.objectives) && result.objectives.length === 2
      ? result.objectives.map((o) => o.name) : ['aw_std'];
    rows.push(['index', 'css', 'kss', 'cs1', 'ks1', 'f1', 'f2', ...named, 'ws_mean', 'ws_std',
      'reliability', 'feasible', 'chosen']);
    pareto.forEach((p, i) => rows.push([i, p.design?.css, p.design?.kss, p.design?.cs1, p.design?.ks1,
      p.f1, p.f2, ...named.map((k) => p[k]), p.ws_mean, p.ws_std, p.reliability,
      p.feasible === null || p.feasible === undefined ? '' : String(p.feasible), i === a ? 'A' : '']));
  } else {
    const n = Math.max(0, ...pareto.map((p) => p.x?.length ?? 0));
    rows.push(['index', 'f1', 'f2', ...Array.from({ length: n }, (_, j) => `x${j + 1}`)]);
    pareto.forEach((p, i) => rows.push([i, p.f1, p.f2, ...Array.from({ length: n }, (_, j) => p.x?.[j])]));
  }
  return rows.map((r) => r.map(cell).join(',')).join('\r\n') + '\r\n';
}

// A design's moment block: "taylor" for the paper's uq.method, "uq" for the
// others (issue 25: the result names the block by what it holds).
export const moments = (d) => d?.uq ?? d?.taylor;

// statstables.js - the statistics of the reference, B and A: the paper's
// Table 2 (statsCard: the failure probability, μ and σ of a_w and ws, Monte
// Carlo beside Taylor) and, when the designs carry them (outputs.ride, or a
// constraint on a ride figure: docs/ride.md), the road-holding and ISO 2631-1
// figures' moments (rideStatsCard). With a constraints list the failure
// probability is that of each constraint, with the system probability that
// any fails; without one, the table is the paper's, as it always was.
import { h } from './dom.js';
import { DASH, fixed, isNum, moments, num, percent } from './format.js';
import { constraintLabel, OUTPUTS } from './outputs.js';
import { constraintList, uqName } from './constraints.js';

const ROWS = [['reference', 'Reference values'], ['deterministic', 'Deterministic (B)'], ['robust', 'Robust (A)']];
const pf = (v) => percent(v, 2);
const f4 = (v) => fixed(v, 4);
// The paper's columns: each with its Monte Carlo and Taylor value, the first
// with the Monte Carlo's interval.
const PAPER = [
  { key: 'p_fail', label: ['Failure probability'], unit: '%', fmt: pf, ci: (d) => d?.monte_carlo?.p_fail_ci,
    failures: (d) => d?.monte_carlo?.failures },
  { key: 'aw_mean', label: ['μ(a', h('sub', null, 'w'), ')'], unit: 'm/s²', fmt: f4 },
  { key: 'aw_std', label: ['σ(a', h('sub', null, 'w'), ')'], unit: 'm/s²', fmt: f4 },
  { key: 'ws_mean', label: ['μ(ws)'], unit: 'm', fmt: f4 },
  { key: 'ws_std', label: ['σ(ws)'], unit: 'm', fmt: f4 },
].map((s) => ({ ...s, mc: (d) => d?.monte_carlo?.[s.key], ty: (d) => moments(d)?.[s.key] }));

// With a constraints list: one failure-probability group per constraint and
// one for "any fails" (Monte Carlo only), then the paper's moments.
function columns(result) {
  const cons = constraintList(result);
  if (!cons.length) return PAPER;
  const per = cons.map((c, i) => ({
    key: `c${i}_p_fail`, label: [`P_f #${i + 1}: `, constraintLabel(c)], unit: '%', fmt: pf,
    mc: (d) => d?.constraints?.[i]?.mc_p_fail, ty: (d) => d?.constraints?.[i]?.taylor_p_fail,
    ci: (d) => d?.constraints?.[i]?.mc_p_fail_ci, failures: (d) => d?.constraints?.[i]?.mc_failures,
  }));
  const any = { key: 'any_p_fail', label: ['P_f, any constraint'], unit: '%', fmt: pf, mc: (d) => d?.constraints_any?.mc_p_fail,
    ty: null, ci: (d) => d?.constraints_any?.mc_p_fail_ci, failures: (d) => d?.constraints_any?.mc_failures };
  return [...per, ...(cons.length > 1 ? [any] : []), ...PAPER.slice(1)];
}

export function statsCard(D, spec, result) {
  const cols = columns(result);
  const cons = constraintList(result);
  // The moment column is named by the job's uq.method (Taylor for the paper's).
  const tyName = uqName(spec);
  const head1 = h('tr', null, h('th', { rowspan: 2, scope: 'col', class: 'corner' }, 'solution'),
    cols.map((s) => h('th', { colspan: 1 + (s.ci ? 1 : 0) + (s.ty ? 1 : 0), scope: 'colgroup', class: 'group' }, s.label, ` [${s.unit}]`)));
  const head2 = h('tr', null, cols.map((s) => [
    h('th', { scope: 'col', class: 'src' }, 'MC'),
    s.ci ? h('th', { scope: 'col', class: 'src' }, '95 % interval') : null,
    s.ty ? h('th', { scope: 'col', class: 'src taylor' }, tyName) : null,
  ]));
  const rows = ROWS.map(([key, label]) => {
    const d = D[key];
    const n = d?.monte_carlo?.samples;
    return h('tr', { 'data-row': key }, h('th', { scope: 'row' }, h('span', { class: `swatch sw-${key}` }), label),
      cols.map((s) => {
        const mc = s.mc(d);
        const cells = [h('td', { 'data-stat': s.key, 'data-src': 'mc', title: isNum(mc) ? String(mc) : 'not finite' }, s.fmt(mc))];
        if (s.ci) {
          const [lo, hi] = Array.isArray(s.ci(d)) ? s.ci(d) : [null, null];
          cells.push(h('td', { 'data-stat': `${s.key}_ci`, 'data-src': 'mc', class: 'ci', title: `${s.failures(d) ?? '?'} of ${n ?? '?'} samples fail (Wilson interval)` },
            h('span', { 'data-bound': 'lo' }, percent(lo, 2)), '–', h('span', { 'data-bound': 'hi' }, percent(hi, 2))));
        }
        if (s.ty) {
          const ty = s.ty(d);
          cells.push(h('td', { 'data-stat': s.key, 'data-src': 'taylor', class: 'taylor', title: isNum(ty) ? String(ty) : 'not finite' }, s.fmt(ty)));
        }
        return cells;
      }));
  });
  const n = D.reference?.monte_carlo?.samples;
  const failure = cons.length
    ? `Failure: each constraint's output above its max (P_f #i, with its target 1 − R); "any": a sample in which at least one fails. ${tyName}: the approximation the optimizer used (normal approximation of each constraint).`
    : `${tyName === 'Taylor' ? 'Taylor: the first-order estimate' : `${tyName}: the job's uq approximation (uq.method)`} (failure probability by the normal approximation). Failure: ws_max > ws_crit = ${num(spec.ws_crit)} m; required reliability ${percent(spec.reliability, 2)} %.`;
  return h('section', { class: 'card span-12' },
    h('div', { class: 'card-head' }, h('h3', null, 'Statistics of the solutions')),
    h('p', { class: 'scroll-hint' }, 'The table scrolls sideways.'),
    h('div', { class: 'table-wrap' }, h('table', { class: 'data stats', 'data-testid': 'stats-table' },
      h('thead', null, head1, head2), h('tbody', null, rows))),
    h('p', { class: 'caption' }, `Monte Carlo (MC): ${n ?? '?'} ${spec.monte_carlo?.sampling === 'random' ? 'random' : 'Latin-hypercube'} samples per design, with the 95 % (Wilson) interval of the failure probability; `,
      `${failure} The layout of the paper's Table 2.`));
}

// The ride figures' moments: one row per figure, per design the Monte Carlo
// mean and std beside the uq approximation's. Null (not finite, or not
// computed: no Monte Carlo figures on fresh roads) shows as a dash.
const RIDE = ['dtl', 'dtl_max', 'liftoff', 'vdv', 'crest', 'mtvv'];
const DESIGN_COLS = [['reference', 'Reference'], ['deterministic', 'B'], ['robust', 'A']];
export function rideStatsCard(D, spec) {
  const has = DESIGN_COLS.some(([k]) => isNum(moments(D[k])?.dtl_mean) || isNum(D[k]?.monte_carlo?.dtl_mean));
  if (!has) return null;
  const uq = uqName(spec);
  const fmt = (v) => (isNum(v) && v !== 0 && Math.abs(v) < 1e-3 ? v.toExponential(2) : fixed(v, 4));
  const srcs = [['mc', 'MC', 'mean'], ['mc', 'MC', 'std'], ['taylor', uq, 'mean'], ['taylor', uq, 'std']];
  const head1 = h('tr', null, h('th', { rowspan: 2, scope: 'col', class: 'corner' }, 'figure'),
    DESIGN_COLS.map(([k, l]) => h('th', { colspan: srcs.length, scope: 'colgroup', class: 'group' }, h('span', { class: `swatch sw-${k}` }), l)));
  const head2 = h('tr', null, DESIGN_COLS.map(() => srcs.map(([src, name, st]) =>
    h('th', { scope: 'col', class: `src${src === 'taylor' ? ' taylor' : ''}` }, `${st === 'mean' ? 'μ' : 'σ'} ${name}`))));
  const rows = RIDE.map((f) => h('tr', { 'data-figure': f },
    h('th', { scope: 'row' }, OUTPUTS[f].text, OUTPUTS[f].unit ? h('span', { class: 'unit' }, ` [${OUTPUTS[f].unit}]`) : null),
    DESIGN_COLS.map(([k]) => srcs.map(([src, , st]) => {
      const v = (src === 'mc' ? D[k]?.monte_carlo : moments(D[k]))?.[`${f}_${st}`];
      return h('td', { 'data-design': k, 'data-src': src, 'data-stat': st, title: isNum(v) ? String(v) : 'not finite' }, D[k] ? fmt(v) : DASH);
    }))));
  return h('section', { class: 'card span-12', 'data-testid': 'ride-stats-card' },
    h('div', { class: 'card-head' }, h('h3', null, 'Road holding and ISO 2631-1: statistics')),
    h('p', { class: 'scroll-hint' }, 'The table scrolls sideways.'),
    h('div', { class: 'table-wrap' }, h('table', { class: 'data stats ride-stats', 'data-testid': 'ride-stats-table' },
      h('thead', null, head1, head2), h('tbody', null, rows))),
    h('p', { class: 'caption' }, 'Mean and standard deviation of each figure over the uncertain parameters (docs/ride.md): ',
      `MC from the Monte Carlo's samples, ${uq} from the approximation's points. dtl, dtl_max, liftoff and crest are ratios; `,
      'liftoff is the fraction of the time the wheel is off the road.'));
}

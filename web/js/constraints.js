// constraints.js - a job's chance constraints on the page (issue 20 §2, §4;
// docs/ride.md, Constraints): one reliability panel per entry of the job's
// "constraints" list, each a plot of the failure probability of the
// reference, B and A (the uq approximation the optimizer used, and the Monte
// Carlo with its 95 % interval) against the allowed 1 − R, and a table of the
// same numbers with the constraint's mean and std. A result without
// designs.<d>.constraints (a job without the list) gets no panel: its one
// constraint, ws_max ≤ ws_crit, is the front's reliability panel as before.
import { h } from './dom.js';
import { DASH, fixed, isNum, num, percent } from './format.js';
import { axis, baseLayout, COLORS, NAMES } from './plots.js';
import { constraintLabel, OUTPUTS } from './outputs.js';

export const DESIGNS = [['reference', 'Ref.'], ['deterministic', 'B'], ['robust', 'A']];
const COLOR = { reference: COLORS.reference, deterministic: COLORS.B, robust: COLORS.A };

// The job's constraints as the designs carry them ([] without a list).
export function constraintList(result) {
  const D = result?.designs;
  const c = D?.robust?.constraints ?? D?.reference?.constraints;
  return Array.isArray(c) ? c : [];
}

// What the uq approximation is called on the page.
export const uqName = (spec) => {
  const m = spec?.uq?.method ?? 'taylor';
  return m === 'taylor' ? 'Taylor' : m;
};

const pct = (v) => (isNum(v) ? v * 100 : null);

// The figure of constraint i: failure probability (%) of each design.
export function constraintFigure(result, i, { narrow = false } = {}) {
  const layout = baseLayout(narrow);
  const D = result.designs ?? {};
  const keys = DESIGNS.map(([k]) => k).filter((k) => D[k]?.constraints?.[i]);
  const cons = keys.map((k) => D[k].constraints[i]);
  const x = keys.map((k) => NAMES[k]);
  const uq = uqName(result.job);
  const c0 = cons[0] ?? {};
  const allowed = isNum(c0.reliability) ? (1 - c0.reliability) * 100 : null;
  const hover = cons.map((c, j) => `<b>${NAMES[keys[j]]}</b><br>${constraintLabel(c, { html: true })}<br>` +
    `mean ${num(c.mean, 4)}, σ ${num(c.std, 4)}<br>P<sub>f</sub> ${uq} = ${percent(c.taylor_p_fail, 2)} %<br>` +
    `P<sub>f</sub> Monte Carlo = ${percent(c.mc_p_fail, 2)} %` +
    (Array.isArray(c.mc_p_fail_ci) ? ` (95 %: ${percent(c.mc_p_fail_ci[0], 2)}–${percent(c.mc_p_fail_ci[1], 2)} %)` : ''));
  const data = [
    { type: 'scatter', mode: 'markers', name: `${uq} (what the optimizer saw)`, x, y: cons.map((c) => pct(c.taylor_p_fail)),
      marker: { symbol: 'circle-open', size: narrow ? 10 : 12, color: keys.map((k) => COLOR[k]), line: { width: 2 } },
      hovertext: hover, hovertemplate: '%{hovertext}<extra></extra>', cliponaxis: false },
    { type: 'scatter', mode: 'markers', name: 'Monte Carlo, 95 % interval', x, y: cons.map((c) => pct(c.mc_p_fail)),
      marker: { symbol: 'diamond', size: narrow ? 9 : 10, color: keys.map((k) => COLOR[k]) },
      error_y: { type: 'data', symmetric: false, color: '#444', thickness: 1.5, width: 5,
        array: cons.map((c) => (Array.isArray(c.mc_p_fail_ci) && isNum(c.mc_p_fail) ? (c.mc_p_fail_ci[1] - c.mc_p_fail) * 100 : null)),
        arrayminus: cons.map((c) => (Array.isArray(c.mc_p_fail_ci) && isNum(c.mc_p_fail) ? (c.mc_p_fail - c.mc_p_fail_ci[0]) * 100 : null)) },
      hovertext: hover, hovertemplate: '%{hovertext}<extra></extra>', cliponaxis: false },
  ];
  const ys = [...cons.flatMap((c) => [pct(c.taylor_p_fail), pct(c.mc_p_fail_ci?.[1] ?? c.mc_p_fail)]), allowed].filter(isNum);
  const top = Math.max(1, ...ys);
  layout.xaxis = axis('', { type: 'category', fixedrange: true });
  layout.yaxis = axis('failure probability P<sub>f</sub> (%)', { range: [0, Math.min(100, top * 1.12) + (top >= 95 ? 3 : 0)], rangemode: 'tozero' });
  layout.showlegend = true;
  if (narrow) layout.legend = { ...layout.legend, entrywidth: 0, entrywidthmode: 'pixels' }; // whole names, one a line
  layout.shapes = [];
  layout.annotations = [];
  if (allowed !== null) {
    layout.shapes.push({ type: 'line', xref: 'paper', yref: 'y', x0: 0, x1: 1, y0: allowed, y1: allowed,
      line: { color: '#111', width: 1.5, dash: 'dash' }, name: 'allowed' });
    layout.annotations.push({ xref: 'paper', yref: 'y', x: 1, y: allowed, xanchor: 'right', yanchor: 'bottom', showarrow: false,
      text: `allowed ${num(allowed)} %`, font: { size: narrow ? 10 : 11, color: '#333' }, bgcolor: 'rgba(255,255,255,0.8)' });
  }
  return { data, layout };
}

function verdict(c) {
  if (!isNum(c.mc_p_fail) || !isNum(c.reliability)) return DASH;
  const allowed = 1 - c.reliability;
  if (c.mc_p_fail <= allowed + 1e-12) return 'keeps';
  // Within the Monte Carlo's noise: the interval reaches the target.
  if (Array.isArray(c.mc_p_fail_ci) && c.mc_p_fail_ci[0] <= allowed) return 'misses (in CI)';
  return 'misses';
}

function constraintTable(result, i) {
  const D = result.designs ?? {};
  const uq = uqName(result.job);
  const c0 = DESIGNS.map(([k]) => D[k]?.constraints?.[i]).find(Boolean) ?? {};
  const unit = OUTPUTS[c0.output]?.unit;
  const f = (v) => (isNum(v) && Math.abs(v) > 0 && Math.abs(v) < 1e-3 ? v.toExponential(2) : fixed(v, 4));
  const rows = [
    ['mean', `mean${unit ? ` (${unit})` : ''}`, (c) => f(c.mean)],
    ['std', `σ${unit ? ` (${unit})` : ''}`, (c) => f(c.std)],
    ['taylor_p_fail', `P_f ${uq} (%)`, (c) => percent(c.taylor_p_fail, 2)],
    ['mc_p_fail', 'P_f MC (%)', (c) => percent(c.mc_p_fail, 2)],
    ['mc_p_fail_ci', '95 % interval (%)', (c) => (Array.isArray(c.mc_p_fail_ci)
      ? [h('span', { 'data-bound': 'lo' }, percent(c.mc_p_fail_ci[0], 1)), '–', h('span', { 'data-bound': 'hi' }, percent(c.mc_p_fail_ci[1], 1))] : DASH)],
    ['mc_failures', 'failing samples', (c) => (Number.isInteger(c.mc_failures) ? c.mc_failures.toLocaleString('en-US') : DASH)],
    ['verdict', `P_f ≤ ${num((1 - c0.reliability) * 100)} %?`, verdict],
  ];
  return h('table', { class: 'data constraint-table', 'data-testid': `constraint-table-${i}` },
    h('thead', null, h('tr', null, h('th', { scope: 'col', class: 'corner' }, h('span', { class: 'sr-only' }, 'value')),
      DESIGNS.map(([k, l]) => h('th', { scope: 'col', class: `col-${k}` }, h('span', { class: `swatch sw-${k}` }), l)))),
    h('tbody', null, rows.map(([key, label, fn]) => h('tr', { 'data-stat': key }, h('th', { scope: 'row' }, label),
      DESIGNS.map(([k]) => h('td', { 'data-design': k }, D[k]?.constraints?.[i] ? fn(D[k].constraints[i]) : DASH))))));
}

// The section: one card per constraint, with the system probability below.
export function constraintSections(ctx) {
  const { job, result, suspension, D } = ctx;
  const list = constraintList(result);
  if (!suspension || !D || !list.length) return null;
  const uq = uqName(result.job);
  const n = list.length;
  const span = n === 1 ? 'span-12' : n === 2 || n === 4 ? 'span-6' : 'span-4';
  const cards = list.map((c, i) => {
    const plot = h('div', { class: 'plot plot-small', 'data-testid': `constraint-plot-${i}` });
    ctx.later.push(() => ctx.drawWhenVisible(plot, (narrow) => constraintFigure(result, i, { narrow }), `qcar-${job.id}-constraint-${i + 1}`));
    const o = OUTPUTS[c.output];
    return h('section', { class: `card ${span}`, 'data-testid': `constraint-panel-${i}`, 'data-output': c.output },
      h('div', { class: 'card-head' }, h('h3', null, `#${i + 1} `, h('code', null, constraintLabel(c)),
        ` at R = ${num(c.reliability * 100)} %`)),
      o ? h('p', { class: 'caption first' }, `${c.output}: ${o.what}${o.unit ? ` (${o.unit})` : ''}.`) : null,
      plot,
      h('div', { class: 'table-wrap' }, constraintTable(result, i)));
  });
  const anyRow = DESIGNS.map(([k, l]) => {
    const a = D[k]?.constraints_any;
    if (!a) return null;
    return h('li', { 'data-design': k, 'data-testid': `constraints-any-${k}` }, `${l}: `,
      h('span', { 'data-stat': 'mc_p_fail' }, percent(a.mc_p_fail, 2)), ' %',
      Array.isArray(a.mc_p_fail_ci) ? [' (95 %: ', h('span', { 'data-bound': 'lo' }, percent(a.mc_p_fail_ci[0], 2)), '–',
        h('span', { 'data-bound': 'hi' }, percent(a.mc_p_fail_ci[1], 2)), ' %)'] : null);
  }).filter(Boolean);
  const note = h('section', { class: 'card span-12', 'data-testid': 'constraints-note' },
    h('div', { class: 'card-head' }, h('h3', null, n === 1 ? 'The constraint' : `The ${n} constraints together`)),
    h('p', { class: 'caption first' }, `Each panel above: P(output > max) of the reference, B and A, by the ${uq} approximation the robust optimizer `,
      'worked with (open circles) and by the Monte Carlo (diamonds, with the 95 % interval), against the allowed 1 − R (dashed). ',
      'A design is feasible only when it keeps every constraint.'),
    anyRow.length ? [h('p', { class: 'caption' }, 'Monte Carlo probability that any constraint fails in a sample (the system probability):'),
      h('ul', { class: 'any-list' }, anyRow)] : null);
  return [...cards, note];
}

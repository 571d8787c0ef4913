// scenarios.js - a job's operating scenarios on the page (issue 21 §3):
// per scenario, the reference's, B's and A's a_w and failure probabilities
// (each constraint's, or the paper's ws_max ≤ ws_crit without a list), as a
// table and as grouped bars, with the scenario that binds each design (the
// one closest to, or furthest past, its limit: designs.<d>.binding) marked.
// A result without designs.<d>.scenarios gets nothing from here.
import { h } from './dom.js';
import { DASH, fixed, isNum, num, percent } from './format.js';
import { axis, baseLayout, COLORS, escapeHtml, NAMES } from './plots.js';
import { constraintLabel } from './outputs.js';

const DESIGNS = [['reference', 'Ref.'], ['deterministic', 'B'], ['robust', 'A']];
const COLOR = { reference: COLORS.reference, deterministic: COLORS.B, robust: COLORS.A };

// The scenarios of a result ([] without them), from A's blocks.
export const scenarioList = (result) => {
  const s = result?.designs?.robust?.scenarios ?? result?.designs?.reference?.scenarios;
  return Array.isArray(s) ? s : [];
};

// The failure probabilities shown per scenario: one per constraint of the
// job's list, or the paper's single ws one. Each: label, allowed Pf, and the
// Monte Carlo value of a scenario block.
function failures(result) {
  const cons = result.job?.constraints;
  if (Array.isArray(cons) && cons.length) {
    return cons.map((c, i) => ({ key: `c${i}`, short: `#${i + 1}`, label: constraintLabel(c), html: constraintLabel(c, { html: true }), allowed: 1 - c.reliability,
      mc: (s) => s?.constraints?.[i]?.mc_p_fail, ci: (s) => s?.constraints?.[i]?.mc_p_fail_ci }));
  }
  const rel = result.job?.reliability;
  return [{ key: 'ws', short: 'ws', label: `ws_max ≤ ${num(result.job?.ws_crit)} m`, html: `ws<sub>max</sub> ≤ ${num(result.job?.ws_crit)} m`,
    allowed: isNum(rel) ? 1 - rel : null, mc: (s) => s?.monte_carlo?.p_fail, ci: (s) => s?.monte_carlo?.p_fail_ci }];
}

// What a scenario changes, from the normalised job's entry.
function overrides(spec, name) {
  const s = (spec?.scenarios ?? []).find((x) => x.name === name) ?? {};
  const parts = [];
  if (s.road_class) parts.push(`class ${s.road_class}`);
  if (isNum(s.speed)) parts.push(`${num(s.speed)} m/s`);
  for (const [k, u] of [['ms', 'kg'], ['mc', 'kg'], ['kp1', 'N/m']]) {
    const m = s.uncertain?.[k]?.mean;
    if (isNum(m) && m !== spec?.uncertain?.[k]?.mean) parts.push(`${k} ${num(m)} ${u}`);
  }
  return parts.join(', ') || 'the job\'s settings';
}

// Grouped bars: above a_w (Monte Carlo mean) per scenario, below each
// failure probability with its allowed line; the binding scenario of A marked.
export function scenarioFigure(result, { narrow = false } = {}) {
  const layout = baseLayout(narrow);
  const D = result.designs ?? {};
  const names = scenarioList(result).map((s) => s.name);
  const x = names.map(escapeHtml);
  const F = failures(result);
  const panels = 1 + F.length;
  const gap = 0.07;
  const hgt = (1 - gap * (panels - 1)) / panels;
  const dom = (p) => [1 - (p + 1) * hgt - p * gap, 1 - p * hgt - p * gap].map((v) => Math.max(0, Math.min(1, v)));
  const data = [];
  for (const [k] of DESIGNS) {
    const sc = D[k]?.scenarios;
    if (!Array.isArray(sc)) continue;
    data.push({ type: 'bar', name: NAMES[k], legendgroup: k, x, y: sc.map((s) => s.monte_carlo?.aw_mean ?? null),
      marker: { color: COLOR[k] }, customdata: sc.map((s) => [escapeHtml(s.name), fixed(s.aw, 4)]),
      hovertemplate: `<b>${NAMES[k]}</b>, %{customdata[0]}<br>μ(a<sub>w</sub>) = %{y:.4f} m/s² (MC)<br>a<sub>w</sub> at the mean %{customdata[1]} m/s²<extra></extra>` });
    F.forEach((f, p) => {
      data.push({ type: 'bar', name: NAMES[k], legendgroup: k, showlegend: false, xaxis: `x${p + 2}`, yaxis: `y${p + 2}`, x,
        y: sc.map((s) => (isNum(f.mc(s)) ? f.mc(s) * 100 : null)), marker: { color: COLOR[k] },
        error_y: { type: 'data', symmetric: false, color: '#444', thickness: 1, width: 3,
          array: sc.map((s) => (Array.isArray(f.ci(s)) && isNum(f.mc(s)) ? (f.ci(s)[1] - f.mc(s)) * 100 : null)),
          arrayminus: sc.map((s) => (Array.isArray(f.ci(s)) && isNum(f.mc(s)) ? (f.mc(s) - f.ci(s)[0]) * 100 : null)) },
        customdata: sc.map((s) => escapeHtml(s.name)),
        hovertemplate: `<b>${NAMES[k]}</b>, %{customdata}<br>P<sub>f</sub>(${f.html}) = %{y:.2f} % (MC)<extra></extra>` });
    });
  }
  layout.barmode = 'group';
  layout.bargap = 0.25;
  layout.xaxis = axis('', { anchor: 'y', showticklabels: false, type: 'category' });
  layout.yaxis = axis(narrow ? 'μ(a<sub>w</sub>)' : 'μ(a<sub>w</sub>), MC (m/s²)', { domain: dom(0), rangemode: 'tozero' });
  layout.shapes = [];
  layout.annotations = [];
  F.forEach((f, p) => {
    const last = p === F.length - 1;
    layout[`xaxis${p + 2}`] = axis(last ? 'scenario' : '', { anchor: `y${p + 2}`, matches: 'x', showticklabels: last, type: 'category' });
    layout[`yaxis${p + 2}`] = axis(`P<sub>f</sub> ${narrow ? '' : `(${f.html}) `}(%)`, { domain: dom(p + 1), rangemode: 'tozero' });
    if (narrow) {
      layout.annotations.push({ xref: `x${p + 2} domain`, yref: `y${p + 2} domain`, x: 0.01, y: 0.99, xanchor: 'left', yanchor: 'top',
        showarrow: false, text: f.html, font: { size: 10, color: '#333' }, bgcolor: 'rgba(255,255,255,0.8)' });
    }
    if (isNum(f.allowed)) {
      layout.shapes.push({ type: 'line', xref: `x${p + 2} domain`, yref: `y${p + 2}`, x0: 0, x1: 1, y0: f.allowed * 100, y1: f.allowed * 100,
        line: { color: '#111', width: 1.2, dash: 'dash' } });
    }
  });
  const bind = D.robust?.binding;
  if (bind && names.includes(bind)) {
    layout.annotations.push({ xref: 'x', yref: 'y domain', x: escapeHtml(bind), y: 1, yanchor: 'bottom', showarrow: false,
      text: 'binds A', font: { size: narrow ? 10 : 11, color: COLORS.A }, name: 'binding' });
  }
  if (narrow) layout.legend = { ...layout.legend, entrywidth: 0, entrywidthmode: 'pixels' };
  return { data, layout };
}

function scenarioTable(result, spec) {
  const D = result.designs ?? {};
  const list = scenarioList(result);
  const F = failures(result);
  const cols = [
    { key: 'aw', label: 'a_w', title: 'a_w at the mean parameters (m/s²)', fmt: (s) => fixed(s.aw, 4) },
    { key: 'aw_mean', label: 'μ(a_w) MC', title: 'Monte Carlo mean of a_w (m/s²)', fmt: (s) => fixed(s.monte_carlo?.aw_mean, 4) },
    ...F.map((f) => ({ key: `${f.key}_p_fail`, label: `P_f ${f.short} (%)`, title: `Monte Carlo P(not ${f.label})`, fmt: (s) => percent(f.mc(s), 2) })),
  ];
  const head1 = h('tr', null, h('th', { rowspan: 2, scope: 'col', class: 'corner' }, 'scenario'),
    h('th', { rowspan: 2, scope: 'col' }, 'weight'), h('th', { rowspan: 2, scope: 'col', class: 'corner' }, 'conditions'),
    DESIGNS.map(([k, l]) => h('th', { colspan: cols.length, scope: 'colgroup', class: 'group' }, h('span', { class: `swatch sw-${k}` }), l)));
  const head2 = h('tr', null, DESIGNS.map(() => cols.map((c) => h('th', { scope: 'col', class: 'src', title: c.title }, c.label))));
  const rows = list.map((s0, i) => h('tr', { 'data-scenario': s0.name },
    h('th', { scope: 'row' }, s0.name),
    h('td', { 'data-stat': 'weight' }, fixed(s0.weight, 3)),
    h('td', { class: 'conditions' }, overrides(spec, s0.name)),
    DESIGNS.map(([k]) => {
      const s = D[k]?.scenarios?.[i];
      const binds = D[k]?.binding === s0.name;
      return cols.map((c, j) => h('td', { 'data-design': k, 'data-stat': c.key, class: binds ? 'binding' : null,
        title: binds ? `the scenario that binds ${NAMES[k]}` : null },
      s ? c.fmt(s) : DASH, binds && j === 0 ? h('span', { class: 'bind-mark', 'data-testid': `binding-${k}` }, ' ◆') : null));
    })));
  return h('table', { class: 'data stats scenarios', 'data-testid': 'scenarios-table' },
    h('thead', null, head1, head2), h('tbody', null, rows));
}

export function scenarioSections(ctx) {
  const { job, result, spec, suspension, D } = ctx;
  const list = scenarioList(result);
  if (!suspension || !D || !list.length) return null;
  const plot = h('div', { class: 'plot', 'data-testid': 'scenarios-plot' });
  plot.style.height = `${260 + 170 * failures(result).length}px`;
  ctx.later.push(() => ctx.drawWhenVisible(plot, (narrow) => scenarioFigure(result, { narrow }), `qcar-${job.id}-scenarios`));
  const combine = spec.scenario_combine === 'worst' ? 'the worst scenario\'s value (max)' : 'the weighted sum over the scenarios';
  const bind = D.robust?.binding;
  return h('section', { class: 'card span-12', 'data-testid': 'scenarios-card' },
    h('div', { class: 'card-head' }, h('h3', null, `Operating scenarios (${list.length})`)),
    h('p', { class: 'caption first', 'data-testid': 'binding-note' },
      bind ? ['A\'s reliability is bound by ', h('strong', null, bind), ': the scenario closest to (or furthest past) its limit. '] : null,
      `The objectives are ${combine}; every constraint must hold in every scenario. `,
      'The designs\' other cards show the combined figures; each constraint\'s panel shows its worst scenario.'),
    plot,
    h('p', { class: 'scroll-hint' }, 'The table scrolls sideways.'),
    h('div', { class: 'table-wrap' }, scenarioTable(result, spec)),
    h('p', { class: 'caption' }, `Monte Carlo: ${D.reference?.scenarios?.[0]?.monte_carlo?.samples ?? '?'} samples per design and scenario. `,
      `P_f ${failures(result).map((f) => `${f.short}: ${f.label}`).join('; ')}. `,
      '◆ marks the scenario that binds each design; the bars\' whiskers are the 95 % intervals; dashed: the allowed P_f.'));
}

// plots.js - the Plotly figures: the Pareto front (paper Fig. 2), the Monte
// Carlo histograms with the ws_crit line (Fig. 3) and the convergence.
import { isNum, num, fixed, expo, moments, percent } from './format.js';
import { objectiveAxis, objectiveOfDesign, objectivesOf } from './outputs.js';

export const COLORS = {
  front: '#4c78a8', infeasible: '#9aa3ad', A: '#1f4e9c', B: '#d62728', reference: '#6b6b6b',
  truth: '#8c8c8c', history: '#2a9d8f', E: '#e07b00',
};
export const NAMES = {
  reference: 'Reference', deterministic: 'B (deterministic)', robust: 'A (robust)',
};
const UNITS = { css: 'N·s/m', kss: 'N/m', cs1: 'N·s/m', ks1: 'N/m' };

export const plotConfig = (filename) => ({
  responsive: true,
  displaylogo: false,
  showTips: false,
  modeBarButtonsToRemove: ['lasso2d', 'select2d'],
  toImageButtonOptions: { filename, format: 'png', scale: 2 },
});

export function axis(title, extra = {}) {
  return {
    title: { text: title, standoff: 8 },
    automargin: true, zeroline: false, showline: true, mirror: true, linecolor: '#8a8f98',
    gridcolor: '#e6e8eb', ticks: 'outside', tickcolor: '#8a8f98', exponentformat: 'power', ...extra,
  };
}
export function baseLayout(narrow) {
  return {
    margin: { l: 10, r: 36, t: 8, b: 10, pad: 0 },
    font: { family: 'system-ui, -apple-system, "Segoe UI", Roboto, sans-serif', size: narrow ? 11 : 12, color: '#1f2328' },
    paper_bgcolor: '#ffffff', plot_bgcolor: '#ffffff',
    hovermode: 'closest',
    hoverlabel: { align: 'left', font: { size: narrow ? 11 : 12 } },
    legend: { orientation: 'h', x: 0, xanchor: 'left', y: 1.01, yanchor: 'bottom', font: { size: narrow ? 10.5 : 12 },
      ...(narrow ? { entrywidth: 0.5, entrywidthmode: 'fraction' } : {}) },
    dragmode: 'zoom',
    // The mode bar stands upright in the right margin, clear of the legend above the plot.
    modebar: { orientation: 'v', bgcolor: 'rgba(255,255,255,0.85)', color: '#6b7280', activecolor: '#1f4e9c' },
  };
}

// Hover text of one design with its Taylor moments. m is a front point (f1,
// f2, aw_std, ws_*, reliability) or a design's Taylor block mapped onto it
// (aw_mean, aw_std, ...): μ(a_w) is f1 on the front, aw_mean elsewhere.
// objs: a job's own objectives (outputs.js objectivesOf, custom): their values
// f1, f2 instead of a_w's mean and variance.
export function designText(title, d, m, objs = null) {
  const mean = isNum(m.aw_mean) ? m.aw_mean : m.f1;
  const variance = isNum(m.f2) ? m.f2 : sq(m.aw_std);
  const lines = [`<b>${title}</b>`];
  if (objs?.custom) {
    objs.list.forEach((o, i) => lines.push(`f<sub>${i + 1}</sub> = ${o.html} = ${objValue(i ? m.f2 : m.f1)}${o.unit ? ` ${o.unit}` : ''}`));
  } else {
    lines.push(`μ(a<sub>w</sub>) = ${fixed(mean, 4)} m/s²`,
      `var(a<sub>w</sub>) = ${expo(variance, 3)} (m/s²)²,  σ = ${fixed(m.aw_std, 4)} m/s²`);
  }
  if (d) for (const k of ['css', 'kss', 'cs1', 'ks1']) lines.push(`${k} = ${num(d[k])} ${UNITS[k]}`);
  lines.push(`ws: μ = ${fixed(m.ws_mean, 4)} m, σ = ${fixed(m.ws_std, 4)} m`);
  if (m.reliability !== undefined) lines.push(`reliability = ${percent(m.reliability, 2)} %`);
  if (m.extra) lines.push(...m.extra);
  return lines.join('<br>');
}
const sq = (v) => (isNum(v) ? v * v : null);
// An objective's value in hover text: 4 decimals, or 3 significant digits
// in exponent form for small values (a variance, a lift-off fraction).
export const objValue = (v) => (!isNum(v) ? '—' : v !== 0 && Math.abs(v) < 0.01 ? expo(v, 3) : fixed(v, 4));

// The zdt true fronts (core/zdt.c), for the benchmark view.
const ZDT3_PARTS = [[0, 0.0830015349], [0.182228780, 0.2577623634], [0.4093136748, 0.4538821041],
  [0.6183967944, 0.6525117038], [0.8233317983, 0.8518328654]];
function trueFront(problem) {
  const xs = [];
  const ys = [];
  const seg = (a, b, f, n = 200) => {
    for (let i = 0; i <= n; i++) { const x = a + (b - a) * i / n; xs.push(x); ys.push(f(x)); }
    xs.push(null); ys.push(null);
  };
  const sqrtF = (x) => 1 - Math.sqrt(x);
  const square = (x) => 1 - x * x;
  switch (problem) {
    case 'zdt1': case 'zdt4': seg(0, 1, sqrtF); break;
    case 'zdt2': seg(0, 1, square); break;
    case 'zdt6': seg(0.2807753191, 1, square); break;
    case 'zdt3': for (const [a, b] of ZDT3_PARTS) seg(a, b, (x) => 1 - Math.sqrt(x) - x * Math.sin(10 * Math.PI * x), 60); break;
    default: return null;
  }
  return { x: xs, y: ys };
}

export function paretoFigure(result, { yMode = 'var', narrow = false, highlight = null, evaluated = null } = {}) {
  const layout = baseLayout(narrow);
  const pareto = result.pareto ?? [];
  const problem = result.job?.problem ?? 'suspension';
  const data = [];
  if (problem !== 'suspension') {
    const tf = trueFront(problem);
    if (tf) data.push({ type: 'scatter', mode: 'lines', name: `true front (${problem})`, x: tf.x, y: tf.y,
      line: { color: COLORS.truth, dash: 'dash', width: 1.5 }, hoverinfo: 'skip', connectgaps: false });
    data.push({
      type: 'scatter', mode: 'markers', name: `front (${pareto.length} points)`,
      x: pareto.map((p) => p.f1), y: pareto.map((p) => p.f2),
      marker: { color: COLORS.front, size: narrow ? 6 : 7, line: { color: '#fff', width: 0.5 } },
      hovertext: pareto.map((p, i) => `<b>front point ${i}</b><br>f1 = ${num(p.f1)}<br>f2 = ${num(p.f2)}<br>` +
        `x = [${(p.x ?? []).slice(0, 4).map((v) => num(v, 4)).join(', ')}${(p.x?.length ?? 0) > 4 ? `, … (${p.x.length})` : ''}]`),
      hovertemplate: '%{hovertext}<extra></extra>',
    });
    layout.xaxis = axis('f<sub>1</sub>');
    layout.yaxis = axis('f<sub>2</sub>');
    return { data, layout };
  }

  return suspensionFront(result, { yMode, narrow, highlight, evaluated, layout });
}

// The design of a result's designs (A, B, reference) as a point with its
// Taylor moments and reliability; A takes its front point when it has one.
// With the job's own objectives, f1 and f2 are those objectives' values from
// the design's moments (A on the front: its front point's).
export function designPoint(result, key) {
  const d = result.designs?.[key];
  if (!d) return null;
  const t = moments(d) ?? {};
  const ai = d.front_index;
  const objs = objectivesOf(result);
  const fp = key === 'robust' && Number.isInteger(ai) ? result.pareto?.[ai] : null;
  if (fp) return { ...fp, aw_mean: objs.custom ? undefined : fp.f1, design: d.design, onFront: true };
  const pt = { f1: t.aw_mean, aw_mean: t.aw_mean, f2: sq(t.aw_std), aw_std: t.aw_std, ws_mean: t.ws_mean, ws_std: t.ws_std,
    reliability: isNum(t.p_fail) ? 1 - t.p_fail : null, design: d.design, onFront: false };
  if (objs.custom) {
    pt.f1 = objectiveOfDesign(d, objs.list[0]);
    pt.f2 = objectiveOfDesign(d, objs.list[1]);
    pt.aw_mean = undefined;
  }
  return pt;
}

const pct = (v) => (isNum(v) ? v * 100 : null);
const round = (v) => (Math.abs(v) >= 10 ? Math.round(v) : Number(v.toPrecision(2)));

// The robust front in two panels sharing the f1 axis: above, the objectives
// (Fig. 2 of the paper); below, each design's reliability P(ws_max <= ws_crit)
// (Taylor) against the required one, so that the constraint, the infeasible
// points and B's place (the deterministic optimum, below the line) show.
// highlight: front indices to show at full strength (the others fade), or
// null; evaluated: an evaluation ({design, taylor}) drawn as E.
function suspensionFront(result, { yMode, narrow, highlight, evaluated, layout }) {
  const pareto = result.pareto ?? [];
  const job = result.job ?? {};
  // The panel reads P(ws_max <= ws_crit): a target only when ws_max is
  // constrained (always, without a constraints list).
  const wsFree = Array.isArray(job.constraints) && !job.constraints.some((c) => c.output === 'ws_max');
  const target = isNum(job.reliability) && !wsFree ? job.reliability : null;
  const objs = objectivesOf(result);
  const yOf = objs.custom ? (p) => p.f2 : (p) => (yMode === 'std' ? p.aw_std : (isNum(p.f2) ? p.f2 : sq(p.aw_std)));
  const idx = pareto.map((_, i) => i);
  const feasible = idx.filter((i) => pareto[i].feasible !== false);
  const infeasible = idx.filter((i) => pareto[i].feasible === false);
  const hi = Array.isArray(highlight) ? new Set(highlight) : null;
  const top = [];
  const bottom = [];
  const size = narrow ? 6 : 7;
  const frontTrace = (which, name, group, marker) => {
    const sel = hi ? which.map((i, k) => (hi.has(i) ? k : -1)).filter((k) => k >= 0) : undefined;
    const base = {
      type: 'scatter', mode: 'markers', name, legendgroup: group, customdata: which, marker,
      hovertext: which.map((i) => designText(`front point ${i}${pareto[i].feasible === false ? ' (infeasible)' : ''}`, pareto[i].design,
        { ...pareto[i], extra: [reliabilityVerdict(pareto[i].reliability, target)] }, objs)),
      hovertemplate: '%{hovertext}<extra></extra>',
      selectedpoints: sel, selected: { marker: { opacity: 1 } }, unselected: { marker: { opacity: 0.15 } },
    };
    top.push({ ...base, x: which.map((i) => pareto[i].f1), y: which.map((i) => yOf(pareto[i])) });
    bottom.push({ ...base, showlegend: false, xaxis: 'x2', yaxis: 'y2',
      x: which.map((i) => pareto[i].f1), y: which.map((i) => pct(pareto[i].reliability)) });
  };
  frontTrace(feasible, `robust front (${feasible.length})`, 'front',
    { color: COLORS.front, size, line: { color: '#fff', width: 0.5 } });
  if (infeasible.length) {
    frontTrace(infeasible, `infeasible (${infeasible.length})`, 'infeasible',
      { color: COLORS.infeasible, size: size + 1, symbol: 'circle-open', line: { width: 1.8 } });
  }

  const marked = (key, label, color, symbol, extra) => {
    const pt = designPoint(result, key);
    if (!pt || !isNum(pt.f1) || !isNum(yOf(pt))) return null;
    const d = result.designs[key];
    const lines = [...extra(d, pt), reliabilityVerdict(pt.reliability, target)];
    const hover = designText(NAMES[key], d.design, { ...pt, extra: lines }, objs);
    const visible = key === 'reference' ? 'legendonly' : true;
    const marker = { color, symbol, size: narrow ? 11 : 13, line: { color: '#fff', width: 1 } };
    top.push({
      type: 'scatter', mode: key === 'reference' ? 'markers' : 'markers+text', name: NAMES[key], legendgroup: key,
      x: [pt.f1], y: [yOf(pt)], text: [label], textposition: key === 'robust' ? 'top right' : 'bottom right',
      textfont: { color, size: narrow ? 13 : 15, family: 'system-ui, sans-serif' }, marker,
      hovertext: [hover], hovertemplate: '%{hovertext}<extra></extra>', cliponaxis: false, visible,
    });
    if (isNum(pt.reliability)) {
      bottom.push({ type: 'scatter', mode: 'markers', name: NAMES[key], legendgroup: key, showlegend: false, xaxis: 'x2', yaxis: 'y2',
        x: [pt.f1], y: [pct(pt.reliability)], marker: { ...marker, size: narrow ? 9 : 11 },
        hovertext: [hover], hovertemplate: '%{hovertext}<extra></extra>', cliponaxis: false, visible });
    }
    return pt;
  };
  marked('robust', 'A', COLORS.A, 'diamond', (d, pt) => [`utility = ${num(d.utility, 4)}`,
    pt.onFront ? `front point ${d.front_index}` : 'not on the front: Taylor moments']);
  const bPt = marked('deterministic', 'B', COLORS.B, 'square', () => ['deterministic PSO optimum (a<sub>w</sub> at the mean parameters),',
    'plotted at its Taylor moments']);
  marked('reference', 'ref', COLORS.reference, 'x', () => ['the nominal design, at its Taylor moments']);

  let ePt = null;
  if (moments(evaluated) && isNum(moments(evaluated).aw_mean)) {
    const t = moments(evaluated);
    ePt = { f1: t.aw_mean, aw_mean: t.aw_mean, f2: sq(t.aw_std), aw_std: t.aw_std, ws_mean: t.ws_mean, ws_std: t.ws_std,
      reliability: isNum(t.p_fail) ? 1 - t.p_fail : null };
    if (objs.custom) {
      ePt.f1 = objectiveOfDesign(evaluated, objs.list[0]);
      ePt.f2 = objectiveOfDesign(evaluated, objs.list[1]);
      ePt.aw_mean = undefined;
    }
    const hover = designText('E (evaluated design)', evaluated.design, { ...ePt, extra: [reliabilityVerdict(ePt.reliability, target)] }, objs);
    const marker = { color: COLORS.E, symbol: 'star', size: narrow ? 13 : 15, line: { color: '#fff', width: 1 } };
    top.push({ type: 'scatter', mode: 'markers+text', name: 'E (evaluated)', legendgroup: 'E', x: [ePt.f1], y: [yOf(ePt)],
      text: ['E'], textposition: 'top left', textfont: { color: COLORS.E, size: narrow ? 13 : 15 }, marker,
      hovertext: [hover], hovertemplate: '%{hovertext}<extra></extra>', cliponaxis: false });
    if (isNum(ePt.reliability)) {
      bottom.push({ type: 'scatter', mode: 'markers', name: 'E (evaluated)', legendgroup: 'E', showlegend: false, xaxis: 'x2', yaxis: 'y2',
        x: [ePt.f1], y: [pct(ePt.reliability)], marker: { ...marker, size: narrow ? 11 : 13 },
        hovertext: [hover], hovertemplate: '%{hovertext}<extra></extra>', cliponaxis: false });
    }
  }

  // Headroom above the highest point for the note on B (below): an invisible
  // point, so that autorange (and a legend click on the reference) still works.
  const shownY = top.filter((t) => t.visible !== 'legendonly').flatMap((t) => t.y).filter(isNum);
  const shownX = top.filter((t) => t.visible !== 'legendonly').flatMap((t) => t.x).filter(isNum);
  if (shownY.length && bPt) {
    const y0 = Math.min(...shownY);
    const y1 = Math.max(...shownY);
    const span = y1 - y0 || Math.abs(y1) * 0.1 || 1;
    top.push({ type: 'scatter', mode: 'markers', name: 'headroom', x: [Math.min(...shownX)], y: [y1 + span * (narrow ? 0.6 : 0.42)],
      marker: { opacity: 0, size: 1 }, hoverinfo: 'skip', showlegend: false });
  }

  // The two panels: objectives above, reliability below; one zoom for both.
  const split = narrow ? 0.36 : 0.32;
  layout.xaxis = axis('', { anchor: 'y', showticklabels: false, domain: [0, 1] });
  layout.yaxis = axis(objs.custom ? objectiveAxis(objs.list[1], 1)
    : yMode === 'std' ? 'σ of a<sub>w</sub> (m/s²)' : 'f<sub>2</sub> = variance of a<sub>w</sub> ((m/s²)²)',
  { domain: [split + 0.06, 1] });
  layout.xaxis2 = axis(objs.custom ? objectiveAxis(objs.list[0], 0) : 'f<sub>1</sub> = mean of a<sub>w</sub> (m/s²)',
    { anchor: 'y2', matches: 'x', domain: [0, 1] });
  const rels = [...bottom.flatMap((t) => t.y), target !== null ? target * 100 : null].filter(isNum);
  const rlo = Math.min(...rels);
  const rhi = Math.max(100, ...rels);
  const pad = Math.max(2, (rhi - rlo) * 0.12);
  layout.yaxis2 = axis(narrow ? 'reliability (%)' : `reliability<br>P(ws ≤ ${wsFree ? num(job.ws_crit) + ' m' : 'ws<sub>crit</sub>'}) (%)`,
    { domain: [0, split], range: [Math.max(-2, rlo - pad), rhi + pad], anchor: 'x2' });
  if (narrow) layout.legend = { ...layout.legend, entrywidth: 0, entrywidthmode: 'pixels' };
  layout.shapes = [];
  layout.annotations = [];
  if (target !== null) {
    layout.shapes.push({ type: 'line', xref: 'x2 domain', yref: 'y2', x0: 0, x1: 1, y0: target * 100, y1: target * 100,
      line: { color: '#111', width: 1.5, dash: 'dash' } });
    layout.annotations.push({ xref: 'x2 domain', yref: 'y2', x: 0.005, y: target * 100, xanchor: 'left', yanchor: 'top',
      text: `required ${num(target * 100)} %: below is infeasible`, showarrow: false,
      font: { size: narrow ? 10 : 11, color: '#333' }, bgcolor: 'rgba(255,255,255,0.8)' });
  }
  // B explained on the plot: drawn left of (or below) the front, yet not
  // better. The note sits in the top panel's upper-right corner, the region
  // every front point dominates, so it covers none of them.
  if (bPt && isNum(bPt.reliability)) {
    const pf = (1 - bPt.reliability) * 100;
    const allowed = target !== null ? (1 - target) * 100 : null;
    const bad = allowed !== null && pf > allowed + 1e-9;
    const sq = `<span style="color:${COLORS.B}">■ B</span>`;
    const text = bad
      ? (narrow ? `${sq}: P<sub>f</sub> ≈ ${round(pf)} % — violates<br>the reliability target (P<sub>f</sub> ≤ ${num(allowed)} %);<br>deterministic optimum, not on the front`
        : `${sq}: P<sub>f</sub> ≈ ${round(pf)} % — violates the reliability target (P<sub>f</sub> ≤ ${num(allowed)} %).<br>` +
          (objs.custom ? 'The deterministic optimum (lowest a<sub>w</sub> at the mean), at its moments:<br>it breaks the constraint, so it is not on the front.'
            : 'The deterministic optimum, at its Taylor moments:<br>its lower a<sub>w</sub> breaks the constraint, so it is not on the front.'))
      : `${sq}: P<sub>f</sub> ≈ ${round(pf)} %, within the target${narrow ? '' : '<br>(the deterministic optimum, at its Taylor moments)'}`;
    layout.annotations.push({
      xref: 'x domain', yref: 'y domain', x: 0.995, y: 0.99, xanchor: 'right', yanchor: 'top', align: 'right', showarrow: false, text,
      font: { size: narrow ? 10 : 11.5, color: bad ? '#7a1a12' : '#1f2328' },
      bgcolor: 'rgba(255,255,255,0.88)', bordercolor: bad ? '#e0a19b' : '#c9ced6', borderwidth: 1, borderpad: 4,
      name: 'B-note',
    });
  }
  return { data: [...top, ...bottom], layout };
}

function reliabilityVerdict(rel, target) {
  if (!isNum(rel) || target === null) return 'reliability target: —';
  return rel >= target ? `meets the reliability target (≥ ${num(target * 100)} %)`
    : `<b>violates</b> the reliability target (≥ ${num(target * 100)} %)`;
}

// Pre-binned histogram of key ('aw', 'ws', or a ride figure: dtl, dtl_max,
// liftoff, vdv, crest, mtvv) for the three designs, on their shared edges.
// wsCrit: the ws_crit line of the paper's constraint; limits: the max lines
// of a job's constraints on this output [{x, text}] (instead of wsCrit).
const HIST_AXES = {
  aw: ['a<sub>w</sub>, weighted RMS seat acceleration (m/s²)', 'm/s²'],
  ws: ['ws<sub>max</sub>, maximum working space (m)', 'm'],
  dtl: ['dtl, dynamic tyre load RMS(F<sub>d</sub>)/F<sub>s</sub>', ''],
  dtl_max: ['dtl<sub>max</sub>, peak dynamic tyre load max|F<sub>d</sub>|/F<sub>s</sub>', ''],
  liftoff: ['lift-off, fraction of the time off the road', ''],
  vdv: ['VDV, vibration dose value (m/s<sup>1.75</sup>)', 'm/s^1.75'],
  crest: ['crest factor of the weighted acceleration', ''],
  mtvv: ['MTVV, maximum transient vibration value (m/s²)', 'm/s²'],
};
export function histogramFigure(designs, key, { wsCrit, limits = null, narrow = false } = {}) {
  const layout = baseLayout(narrow);
  const [title, unit] = HIST_AXES[key] ?? [key, ''];
  const edge = key === 'aw' || key === 'ws' ? (v) => fixed(v, 4) : (v) => num(v, 4);
  const data = [];
  let lo = Infinity;
  let hi = -Infinity;
  const series = [['reference', COLORS.reference], ['deterministic', COLORS.B], ['robust', COLORS.A]];
  for (const [name, color] of series) {
    const hist = designs?.[name]?.histograms?.[key];
    if (!hist || !Array.isArray(hist.edges) || !Array.isArray(hist.counts)) continue;
    const e = hist.edges;
    const x = [];
    const w = [];
    const y = [];
    const cd = [];
    hist.counts.forEach((c, i) => {
      if (!isNum(e[i]) || !isNum(e[i + 1])) return;
      x.push((e[i] + e[i + 1]) / 2);
      w.push(e[i + 1] - e[i]);
      y.push(c);
      cd.push([edge(e[i]), edge(e[i + 1])]);
      if (c > 0) { lo = Math.min(lo, e[i]); hi = Math.max(hi, e[i + 1]); }
    });
    const n = designs[name].monte_carlo?.samples;
    data.push({
      type: 'bar', name: NAMES[name], x, y, width: w, customdata: cd,
      marker: { color: color, opacity: 0.42, line: { color, width: 1.2 } },
      hovertemplate: `<b>${NAMES[name]}</b><br>%{customdata[0]} – %{customdata[1]}${unit ? ` ${unit}` : ''}<br>%{y} of ${n ?? '?'} samples<extra></extra>`,
    });
  }
  layout.barmode = 'overlay';
  layout.bargap = 0;
  layout.xaxis = axis(title);
  layout.yaxis = axis('samples per bin', { rangemode: 'tozero' });
  const lines = limits ?? (key === 'ws' && isNum(wsCrit) ? [{ x: wsCrit, text: `ws<sub>crit</sub> = ${num(wsCrit)} m` }] : []);
  layout.shapes = [];
  layout.annotations = [];
  const shown = lines.filter((l) => isNum(l.x));
  for (const l of shown) { lo = Math.min(lo, l.x); hi = Math.max(hi, l.x); }
  shown.forEach((l, j) => {
    // A constraint's label goes left of its line in the right part of the
    // plot (it would run off the plot there); ws_crit's stays as it was.
    const left = limits && hi > lo && (l.x - lo) / (hi - lo) > 0.6;
    layout.shapes.push({ type: 'line', xref: 'x', yref: 'paper', x0: l.x, x1: l.x, y0: 0, y1: 1,
      line: { color: '#111', width: 2, dash: 'dash' } });
    layout.annotations.push({ x: l.x, xref: 'x', y: 0.98 - 0.09 * j, yref: 'paper', xanchor: left ? 'right' : 'left', yanchor: 'top',
      xshift: left ? -4 : 4, text: l.text, showarrow: false, font: { size: narrow ? 11 : 12 }, bgcolor: 'rgba(255,255,255,0.8)' });
  });
  if (!layout.shapes.length) { delete layout.shapes; delete layout.annotations; }
  if (Number.isFinite(lo) && Number.isFinite(hi) && hi > lo) {
    const pad = (hi - lo) * 0.03;
    layout.xaxis.range = [lo - pad, hi + pad];
  }
  return { data, layout };
}

// The convergence of the robust optimizer. Suspension: each iteration's
// hypervolume is on one fixed scale (the ranges of the first archive that held
// a feasible point), which is not the scale of the indicator under the front
// (the final front's own ranges); the curve is therefore drawn as a share of
// its last value, so that one absolute hypervolume is on the page. zdt: both
// are the raw objectives against (1, 1): drawn as they are, with the true
// front's hypervolume.
const TRUE_HV = { zdt1: 2 / 3, zdt2: 1 / 3, zdt3: 1.0444, zdt4: 2 / 3, zdt6: 0.3260 };
export function convergenceFigure(result, { narrow = false } = {}) {
  const layout = baseLayout(narrow);
  const hist = result.history ?? [];
  const problem = result.job?.problem ?? 'suspension';
  const zdt = problem !== 'suspension';
  const last = hist.length ? hist[hist.length - 1].hypervolume : null;
  const relative = !zdt && isNum(last) && last > 0;
  layout.showlegend = false;
  const y = hist.map((r) => (relative && isNum(r.hypervolume) ? (r.hypervolume / last) * 100 : r.hypervolume));
  const data = [{
    type: 'scatter', mode: hist.length > 60 ? 'lines' : 'lines+markers', name: 'hypervolume',
    x: hist.map((r) => r.simulations), y,
    line: { color: COLORS.history, width: 2 }, marker: { size: 5 },
    customdata: hist.map((r) => [r.iteration, r.front_size]),
    hovertemplate: 'iteration %{customdata[0]}<br>%{x:,} ' + (zdt ? 'evaluations' : 'simulations') +
      (relative ? '<br>hypervolume %{y:.1f} % of the last iteration\'s' : '<br>hypervolume %{y:.4f}') +
      '<br>front size %{customdata[1]}<extra></extra>',
  }];
  layout.xaxis = axis(zdt ? 'evaluations' : 'simulations (model runs)', { exponentformat: 'none', separatethousands: true });
  if (relative) {
    layout.yaxis = axis('hypervolume (% of last)', { ticksuffix: ' %', rangemode: 'tozero' });
  } else {
    layout.yaxis = axis('hypervolume');
    const hv = TRUE_HV[problem];
    if (zdt && isNum(hv)) {
      layout.shapes = [{ type: 'line', xref: 'paper', yref: 'y', x0: 0, x1: 1, y0: hv, y1: hv, line: { color: COLORS.truth, width: 1.5, dash: 'dash' } }];
      layout.annotations = [{ xref: 'paper', yref: 'y', x: 1, y: hv, xanchor: 'right', yanchor: 'bottom', showarrow: false,
        text: `true front ${num(hv, 4)}`, font: { size: narrow ? 10 : 11, color: '#555' } }];
      layout.yaxis.range = [0, Math.max(hv, ...y.filter(isNum)) * 1.08];
    }
  }
  return { data, layout };
}

// Parallel coordinates of the front's designs, drawn as SVG scatter traces
// (Plotly's own parcoords is WebGL: heavy to start, and it has no hover): one
// vertical axis per variable, each scaled to the front's range, one line per
// design, a marker where it crosses each axis (hover it for the design). A is
// the dark line, infeasible designs grey. Brushing is Plotly's box select on
// the markers (dragmode 'select'): the designs with a marker inside are kept.
// highlight: design indices to draw bold (the others fade), or null;
// selections: the select boxes to keep across a redraw.
export const PARCOORDS_DIMS = [
  { key: 'css', label: 'c<sub>ss</sub>', unit: 'N·s/m', get: (p) => p.design?.css, fmt: (v) => Math.round(v).toLocaleString('en-US') },
  { key: 'kss', label: 'k<sub>ss</sub>', unit: 'N/m', get: (p) => p.design?.kss, fmt: (v) => Math.round(v).toLocaleString('en-US') },
  { key: 'cs1', label: 'c<sub>s1</sub>', unit: 'N·s/m', get: (p) => p.design?.cs1, fmt: (v) => Math.round(v).toLocaleString('en-US') },
  { key: 'ks1', label: 'k<sub>s1</sub>', unit: 'N/m', get: (p) => p.design?.ks1, fmt: (v) => Math.round(v).toLocaleString('en-US') },
  { key: 'f1', label: 'f<sub>1</sub> = μ(a<sub>w</sub>)', short: 'μ(a<sub>w</sub>)', unit: 'm/s²', get: (p) => p.f1, fmt: (v) => v.toFixed(4) },
  { key: 'f2', label: 'f<sub>2</sub> = var(a<sub>w</sub>)', short: 'var(a<sub>w</sub>)', unit: '(m/s²)²', get: (p) => p.f2, fmt: (v) => v.toExponential(2) },
  { key: 'ws_mean', label: 'μ(ws)', unit: 'm', get: (p) => p.ws_mean, fmt: (v) => v.toFixed(4) },
  { key: 'reliability', label: 'reliability', short: 'reliab.', unit: '%', get: (p) => pct(p.reliability), fmt: (v) => v.toFixed(1) },
];
// The dimensions of a result's parallel coordinates: f1 and f2 named by the
// job's objectives.
export function parcoordsDims(result) {
  const objs = objectivesOf(result);
  if (!objs.custom) return PARCOORDS_DIMS;
  return PARCOORDS_DIMS.map((d) => {
    const i = d.key === 'f1' ? 0 : d.key === 'f2' ? 1 : -1;
    if (i < 0) return d;
    const o = objs.list[i];
    return { ...d, label: `f<sub>${i + 1}</sub> = ${o.html}`, short: o.html, unit: o.unit || '1',
      fmt: (v) => (v !== 0 && Math.abs(v) < 0.01 ? v.toExponential(2) : v.toFixed(4)) };
  });
}
export function parcoordsFigure(result, { narrow = false, highlight = null, selections = null } = {}) {
  const pareto = result.pareto ?? [];
  const PARCOORDS_DIMS = parcoordsDims(result);
  const objs = objectivesOf(result);
  const ai = result.designs?.robust?.front_index;
  const layout = baseLayout(narrow);
  const n = PARCOORDS_DIMS.length;
  const scales = PARCOORDS_DIMS.map((d) => {
    const vals = pareto.map(d.get).filter(isNum);
    let lo = Math.min(...vals);
    let hi = Math.max(...vals);
    if (!vals.length) { lo = 0; hi = 1; } else if (!(hi > lo)) { const w = Math.abs(lo) * 0.01 || 1; lo -= w; hi += w; }
    return { lo, hi };
  });
  const y = (k, v) => (isNum(v) ? (v - scales[k].lo) / (scales[k].hi - scales[k].lo) : null);
  const picked = Array.isArray(highlight) ? new Set(highlight) : null;
  const group = (i) => (i === ai ? 'A' : picked?.has(i) ? 'picked' : pareto[i].feasible === false ? 'infeasible' : 'front');
  const style = {
    front: { color: picked ? 'rgba(111,159,214,0.28)' : '#6f9fd6', width: 1.2 },
    infeasible: { color: picked ? 'rgba(154,163,173,0.3)' : '#a4abb4', width: 1.2, dash: 'dot' },
    picked: { color: '#2f6db5', width: 2.2 },
    A: { color: COLORS.A, width: 2.6 },
  };
  const data = [];
  for (const g of ['front', 'infeasible', 'picked', 'A']) {
    const xs = [];
    const ys = [];
    pareto.forEach((p, i) => {
      if (group(i) !== g) return;
      PARCOORDS_DIMS.forEach((d, k) => { xs.push(k); ys.push(y(k, d.get(p))); });
      xs.push(null); ys.push(null);
    });
    if (xs.length) data.push({ type: 'scatter', mode: 'lines', name: `lines ${g}`, x: xs, y: ys, line: style[g], hoverinfo: 'skip', showlegend: false });
  }
  // The markers: what hover and box select act on.
  const mx = [];
  const my = [];
  const cd = [];
  const text = [];
  const color = [];
  pareto.forEach((p, i) => {
    const hover = designText(`front point ${i}${i === ai ? ' (A)' : ''}${p.feasible === false ? ' (infeasible)' : ''}`, p.design, p, objs);
    PARCOORDS_DIMS.forEach((d, k) => {
      mx.push(k); my.push(y(k, d.get(p))); cd.push([i, k]); text.push(hover);
      color.push(i === ai ? COLORS.A : p.feasible === false ? COLORS.infeasible : COLORS.front);
    });
  });
  const sel = picked ? cd.map(([i], j) => (picked.has(i) ? j : -1)).filter((j) => j >= 0) : undefined;
  data.push({
    type: 'scatter', mode: 'markers', name: 'designs', x: mx, y: my, customdata: cd, hovertext: text,
    hovertemplate: '%{hovertext}<extra></extra>', showlegend: false, cliponaxis: false,
    marker: { color, size: narrow ? 5 : 6, line: { color: '#fff', width: 0.5 } },
    selectedpoints: sel, selected: { marker: { opacity: 1 } }, unselected: { marker: { opacity: 0.25 } },
  });
  layout.showlegend = false;
  layout.dragmode = 'select';
  layout.margin = { l: narrow ? 36 : 64, r: narrow ? 22 : 24, t: narrow ? 40 : 46, b: 10, pad: 0 };
  layout.xaxis = { range: [-0.35, n - 0.65], visible: false, fixedrange: true };
  layout.yaxis = { range: [-0.05, 1.05], visible: false, fixedrange: true };
  layout.shapes = PARCOORDS_DIMS.map((_, k) => ({ type: 'line', xref: 'x', yref: 'y', x0: k, x1: k, y0: 0, y1: 1, layer: 'below',
    line: { color: '#8a8f98', width: 1 } }));
  const font = { size: narrow ? 9 : 10.5, color: '#4a5260' };
  const ticks = narrow ? [0, 1] : [0, 0.5, 1];
  layout.annotations = PARCOORDS_DIMS.flatMap((d, k) => [
    { xref: 'x', yref: 'paper', x: k, y: 1, yanchor: 'bottom', yshift: narrow ? 4 : 8, showarrow: false,
      text: narrow ? `${d.short ?? d.label}<br><span style="font-size:8.5px">${d.unit}</span>` : `${d.label}<br>(${d.unit})`,
      xanchor: 'center', font: { size: narrow ? 9.5 : 12, color: '#1f2328' } },
    ...ticks.map((t) => ({ xref: 'x', yref: 'y', x: k, y: t, xanchor: 'right', xshift: -3, showarrow: false, font,
      text: d.fmt(scales[k].lo + t * (scales[k].hi - scales[k].lo)), bgcolor: 'rgba(255,255,255,0.7)' })),
  ]);
  if (selections) layout.selections = selections;
  return { data, layout };
}

// Several jobs' fronts, each in its colour, with their A (diamond) and B
// (square). entries: [{ label, color, result }].
export function compareFigure(entries, { yMode = 'var', narrow = false } = {}) {
  const layout = baseLayout(narrow);
  const data = [];
  const suspension = entries.every((e) => (e.result.job?.problem ?? 'suspension') === 'suspension');
  // The jobs' objectives (robust.objectives): the axes are theirs when all
  // share them, f1 and f2 when they differ, a_w's mean and variance (or σ)
  // for the paper's.
  const objsOf = entries.map((e) => objectivesOf(e.result));
  const sig = (o) => o.list.map((x) => `${x.output}_${x.stat}`).join();
  const custom = objsOf.some((o) => o.custom);
  const shared = objsOf.every((o) => sig(o) === sig(objsOf[0]));
  const yOf = (p) => (custom ? p.f2 : yMode === 'std' ? p.aw_std : (isNum(p.f2) ? p.f2 : sq(p.aw_std)));
  for (const [ei, e] of entries.entries()) {
    const pareto = e.result.pareto ?? [];
    if (!suspension) {
      data.push({ type: 'scatter', mode: 'markers', name: escapeHtml(e.label), legendgroup: e.label,
        x: pareto.map((p) => p.f1), y: pareto.map((p) => p.f2), marker: { color: e.color, size: 6 },
        hovertext: pareto.map((p, i) => `<b>${escapeHtml(e.label)}</b><br>front point ${i}<br>f1 = ${num(p.f1)}<br>f2 = ${num(p.f2)}`),
        hovertemplate: '%{hovertext}<extra></extra>' });
      continue;
    }
    const feas = pareto.map((p, i) => i).filter((i) => pareto[i].feasible !== false);
    data.push({
      type: 'scatter', mode: 'lines+markers', name: escapeHtml(e.label), legendgroup: e.label,
      x: feas.map((i) => pareto[i].f1), y: feas.map((i) => yOf(pareto[i])),
      line: { color: e.color, width: 1, dash: 'dot' }, marker: { color: e.color, size: narrow ? 5 : 6 },
      hovertext: feas.map((i) => designText(`${escapeHtml(e.label)}: front point ${i}`, pareto[i].design, pareto[i], objsOf[ei])),
      hovertemplate: '%{hovertext}<extra></extra>',
    });
    for (const [key, letter, symbol] of [['robust', 'A', 'diamond'], ['deterministic', 'B', 'square']]) {
      const pt = designPoint(e.result, key);
      if (!pt || !isNum(pt.f1) || !isNum(yOf(pt))) continue;
      data.push({
        type: 'scatter', mode: 'markers', name: `${escapeHtml(e.label)}: ${letter}`, legendgroup: e.label, showlegend: false,
        x: [pt.f1], y: [yOf(pt)], marker: { color: e.color, symbol, size: narrow ? 10 : 12, line: { color: '#fff', width: 1 } },
        hovertext: [designText(`${escapeHtml(e.label)}: ${NAMES[key]}`, pt.design, pt, objsOf[ei])],
        hovertemplate: '%{hovertext}<extra></extra>', cliponaxis: false,
      });
    }
  }
  if (narrow) layout.legend = { ...layout.legend, entrywidth: 0, entrywidthmode: 'pixels' }; // whole job names
  if (suspension) {
    // Legend keys for the symbols, in neutral grey.
    for (const [name, symbol] of [['◆ A (robust)', 'diamond'], ['■ B (deterministic)', 'square']]) {
      data.push({ type: 'scatter', mode: 'markers', name: name.slice(2), x: [null], y: [null], hoverinfo: 'skip',
        marker: { color: '#6b7280', symbol, size: 10 } });
    }
    if (custom && shared) {
      layout.xaxis = axis(objectiveAxis(objsOf[0].list[0], 0));
      layout.yaxis = axis(objectiveAxis(objsOf[0].list[1], 1));
    } else if (custom) {
      layout.xaxis = axis('f<sub>1</sub> (the jobs\' objectives differ)');
      layout.yaxis = axis('f<sub>2</sub> (the jobs\' objectives differ)');
    } else {
      layout.xaxis = axis('f<sub>1</sub> = mean of a<sub>w</sub> (m/s²)');
      layout.yaxis = axis(yMode === 'std' ? 'σ of a<sub>w</sub> (m/s²)' : 'f<sub>2</sub> = variance of a<sub>w</sub> ((m/s²)²)');
    }
  } else {
    layout.xaxis = axis('f<sub>1</sub>');
    layout.yaxis = axis('f<sub>2</sub>');
  }
  return { data, layout };
}

// A and B against the one setting that differs between the compared jobs:
// above μ(a_w), below the failure probability (Monte Carlo, with the allowed
// one). rows: [{ x, label, color, result }] sorted by x; unit of the setting.
export function sweepFigure(rows, { key, unit = '', narrow = false } = {}) {
  const layout = baseLayout(narrow);
  const data = [];
  const series = [['robust', 'A (robust)', COLORS.A, 'diamond'], ['deterministic', 'B (deterministic)', COLORS.B, 'square']];
  for (const [dk, name, color, symbol] of series) {
    const pts = rows.filter((r) => r.result.designs?.[dk]);
    const mc = (r) => r.result.designs[dk].monte_carlo ?? {};
    const hover = pts.map((r) => `<b>${escapeHtml(r.label)}: ${name}</b><br>${escapeHtml(key)} = ${num(r.x)} ${unit}<br>` +
      `μ(a<sub>w</sub>) = ${fixed(mc(r).aw_mean, 4)} m/s² (MC)<br>P<sub>f</sub> = ${percent(mc(r).p_fail, 2)} % (MC)`);
    data.push({ type: 'scatter', mode: 'lines+markers', name, legendgroup: dk, x: pts.map((r) => r.x), y: pts.map((r) => mc(r).aw_mean),
      line: { color, width: 1.5 }, marker: { color, symbol, size: 9 }, hovertext: hover, hovertemplate: '%{hovertext}<extra></extra>' });
    data.push({ type: 'scatter', mode: 'lines+markers', name, legendgroup: dk, showlegend: false, xaxis: 'x2', yaxis: 'y2',
      x: pts.map((r) => r.x), y: pts.map((r) => pct(mc(r).p_fail)),
      line: { color, width: 1.5 }, marker: { color, symbol, size: 9 }, hovertext: hover, hovertemplate: '%{hovertext}<extra></extra>' });
  }
  data.push({ type: 'scatter', mode: 'lines', name: 'allowed P<sub>f</sub>', xaxis: 'x2', yaxis: 'y2',
    x: rows.map((r) => r.x), y: rows.map((r) => (isNum(r.result.job?.reliability) ? (1 - r.result.job.reliability) * 100 : null)),
    line: { color: '#111', width: 1.5, dash: 'dash' }, hovertemplate: 'allowed P<sub>f</sub> %{y:.1f} %<extra></extra>' });
  const title = `${key}${unit ? ` (${unit})` : ''}`;
  if (narrow) layout.legend = { ...layout.legend, entrywidth: 0, entrywidthmode: 'pixels' };
  layout.xaxis = axis('', { anchor: 'y', showticklabels: false });
  layout.yaxis = axis(narrow ? 'μ(a<sub>w</sub>) (m/s²)' : 'μ(a<sub>w</sub>), MC (m/s²)', { domain: [0.54, 1] });
  layout.xaxis2 = axis(escapeHtml(title), { anchor: 'y2', matches: 'x' });
  layout.yaxis2 = axis(narrow ? 'P<sub>f</sub> (%)' : 'P<sub>f</sub>, MC (%)', { domain: [0, 0.42], rangemode: 'tozero', anchor: 'x2' });
  return { data, layout };
}

// Job names go into Plotly's hover and legend text, which reads HTML.
export function escapeHtml(s) {
  return String(s).replace(/[&<>"']/g, (c) => ({ '&': '&amp;', '<': '&lt;', '>': '&gt;', '"': '&quot;', "'": '&#39;' }[c]));
}

// plots.js - the Plotly figures: the Pareto front (paper Fig. 2), the Monte
// Carlo histograms with the ws_crit line (Fig. 3) and the convergence.
import { isNum, num, fixed, expo, percent } from './format.js';

export const COLORS = {
  front: '#4c78a8', infeasible: '#9aa3ad', A: '#1f4e9c', B: '#d62728', reference: '#6b6b6b',
  truth: '#8c8c8c', history: '#2a9d8f',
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

function axis(title, extra = {}) {
  return {
    title: { text: title, standoff: 8 },
    automargin: true, zeroline: false, showline: true, mirror: true, linecolor: '#8a8f98',
    gridcolor: '#e6e8eb', ticks: 'outside', tickcolor: '#8a8f98', exponentformat: 'power', ...extra,
  };
}
function baseLayout(narrow) {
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

// Hover text of one design with its Taylor moments.
function designText(title, d, m) {
  const lines = [`<b>${title}</b>`,
    `μ(a<sub>w</sub>) = ${fixed(m.aw_mean, 4)} m/s²`,
    `var(a<sub>w</sub>) = ${expo(m.f2, 3)} (m/s²)²,  σ = ${fixed(m.aw_std, 4)} m/s²`];
  if (d) for (const k of ['css', 'kss', 'cs1', 'ks1']) lines.push(`${k} = ${num(d[k])} ${UNITS[k]}`);
  lines.push(`ws: μ = ${fixed(m.ws_mean, 4)} m, σ = ${fixed(m.ws_std, 4)} m`);
  if (m.reliability !== undefined) lines.push(`reliability = ${percent(m.reliability, 2)} %`);
  if (m.extra) lines.push(...m.extra);
  return lines.join('<br>');
}
const sq = (v) => (isNum(v) ? v * v : null);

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

export function paretoFigure(result, { yMode = 'var', narrow = false } = {}) {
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

  const yOf = (p) => (yMode === 'std' ? p.aw_std : p.f2);
  const yOfTaylor = (t) => (yMode === 'std' ? t.aw_std : sq(t.aw_std));
  const idx = pareto.map((_, i) => i);
  const feasible = idx.filter((i) => pareto[i].feasible !== false);
  const infeasible = idx.filter((i) => pareto[i].feasible === false);
  const frontTrace = (which, name, marker) => ({
    type: 'scatter', mode: 'markers', name,
    x: which.map((i) => pareto[i].f1), y: which.map((i) => yOf(pareto[i])),
    customdata: which, marker,
    hovertext: which.map((i) => designText(`front point ${i}${pareto[i].feasible === false ? ' (infeasible)' : ''}`, pareto[i].design, pareto[i])),
    hovertemplate: '%{hovertext}<extra></extra>',
  });
  data.push(frontTrace(feasible, `robust front (${feasible.length})`,
    { color: COLORS.front, size: narrow ? 6 : 7, line: { color: '#fff', width: 0.5 } }));
  if (infeasible.length) {
    data.push(frontTrace(infeasible, `infeasible (${infeasible.length})`,
      { color: 'rgba(0,0,0,0)', size: narrow ? 6 : 7, line: { color: COLORS.infeasible, width: 1.2 } }));
  }
  const D = result.designs;
  const marked = (key, label, color, symbol, point) => {
    const d = D?.[key];
    if (!d) return;
    const t = d.taylor ?? {};
    const m = point ?? { f1: t.aw_mean, aw_mean: t.aw_mean, f2: sq(t.aw_std), aw_std: t.aw_std, ws_mean: t.ws_mean, ws_std: t.ws_std,
      reliability: isNum(t.p_fail) ? 1 - t.p_fail : null };
    const x = point ? point.f1 : t.aw_mean;
    const y = point ? yOf(point) : yOfTaylor(t);
    if (!isNum(x) || !isNum(y)) return;
    const extra = key === 'robust' ? [`utility = ${num(d.utility, 4)}`, point ? `front index ${d.front_index}` : 'not on the front: Taylor moments']
      : key === 'deterministic' ? ['deterministic PSO optimum, at its Taylor moments'] : ['the nominal design, at its Taylor moments'];
    data.push({
      type: 'scatter', mode: key === 'reference' ? 'markers' : 'markers+text', name: NAMES[key],
      x: [x], y: [y], text: [label], textposition: key === 'robust' ? 'top right' : 'bottom right',
      textfont: { color, size: narrow ? 13 : 15, family: 'system-ui, sans-serif' },
      marker: { color, symbol, size: narrow ? 11 : 13, line: { color: '#fff', width: 1 } },
      hovertext: [designText(NAMES[key], d.design, { ...m, aw_mean: m.aw_mean ?? m.f1, extra })],
      hovertemplate: '%{hovertext}<extra></extra>', cliponaxis: false,
      visible: key === 'reference' ? 'legendonly' : true,
    });
  };
  const ai = D?.robust?.front_index;
  const aPoint = Number.isInteger(ai) && pareto[ai] ? { ...pareto[ai], aw_mean: pareto[ai].f1 } : null;
  marked('robust', 'A', COLORS.A, 'diamond', aPoint);
  marked('deterministic', 'B', COLORS.B, 'square', null);
  marked('reference', 'ref', COLORS.reference, 'x', null);
  layout.xaxis = axis('f<sub>1</sub> = mean of a<sub>w</sub> (m/s²)');
  layout.yaxis = axis(yMode === 'std' ? 'σ of a<sub>w</sub> (m/s²)' : 'f<sub>2</sub> = variance of a<sub>w</sub> ((m/s²)²)');
  return { data, layout };
}

// Pre-binned histogram of key ('aw' or 'ws') for the three designs, on their shared edges.
export function histogramFigure(designs, key, { wsCrit, narrow = false } = {}) {
  const layout = baseLayout(narrow);
  const unit = key === 'aw' ? 'm/s²' : 'm';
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
      cd.push([fixed(e[i], 4), fixed(e[i + 1], 4)]);
      if (c > 0) { lo = Math.min(lo, e[i]); hi = Math.max(hi, e[i + 1]); }
    });
    const n = designs[name].monte_carlo?.samples;
    data.push({
      type: 'bar', name: NAMES[name], x, y, width: w, customdata: cd,
      marker: { color: color, opacity: 0.42, line: { color, width: 1.2 } },
      hovertemplate: `<b>${NAMES[name]}</b><br>%{customdata[0]} – %{customdata[1]} ${unit}<br>%{y} of ${n ?? '?'} samples<extra></extra>`,
    });
  }
  layout.barmode = 'overlay';
  layout.bargap = 0;
  layout.xaxis = axis(key === 'aw' ? 'a<sub>w</sub>, weighted RMS seat acceleration (m/s²)' : 'ws<sub>max</sub>, maximum working space (m)');
  layout.yaxis = axis('samples per bin', { rangemode: 'tozero' });
  if (key === 'ws' && isNum(wsCrit)) {
    lo = Math.min(lo, wsCrit);
    hi = Math.max(hi, wsCrit);
    layout.shapes = [{ type: 'line', xref: 'x', yref: 'paper', x0: wsCrit, x1: wsCrit, y0: 0, y1: 1,
      line: { color: '#111', width: 2, dash: 'dash' } }];
    layout.annotations = [{ x: wsCrit, xref: 'x', y: 0.98, yref: 'paper', xanchor: 'left', yanchor: 'top', xshift: 4,
      text: `ws<sub>crit</sub> = ${num(wsCrit)} m`, showarrow: false, font: { size: narrow ? 11 : 12 },
      bgcolor: 'rgba(255,255,255,0.8)' }];
  }
  if (Number.isFinite(lo) && Number.isFinite(hi) && hi > lo) {
    const pad = (hi - lo) * 0.03;
    layout.xaxis.range = [lo - pad, hi + pad];
  }
  return { data, layout };
}

export function convergenceFigure(result, { narrow = false } = {}) {
  const layout = baseLayout(narrow);
  const hist = result.history ?? [];
  const zdt = result.job?.problem !== 'suspension';
  layout.showlegend = false;
  const data = [{
    type: 'scatter', mode: hist.length > 60 ? 'lines' : 'lines+markers', name: 'hypervolume',
    x: hist.map((r) => r.simulations), y: hist.map((r) => r.hypervolume),
    line: { color: COLORS.history, width: 2 }, marker: { size: 5 },
    customdata: hist.map((r) => [r.iteration, r.front_size]),
    hovertemplate: 'iteration %{customdata[0]}<br>%{x:,} ' + (zdt ? 'evaluations' : 'simulations') +
      '<br>hypervolume %{y:.4f}<br>front size %{customdata[1]}<extra></extra>',
  }];
  layout.xaxis = axis(zdt ? 'evaluations' : 'simulations (model runs)', { exponentformat: 'none', separatethousands: true });
  layout.yaxis = axis('hypervolume');
  return { data, layout };
}

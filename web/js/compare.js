// compare.js - several jobs side by side (#/compare?ids=a,b,...): their fronts
// with A and B overlaid, A and B against the setting that differs between the
// jobs (a ws_crit or speed sweep), and their statistics in one table. The job
// list's checkboxes and its Compare button lead here.
import { api, ApiError, needsToken } from './api.js';
import { h } from './dom.js';
import { DASH, fixed, isNum, moments, num, percent, shortId } from './format.js';
import { statusBadge } from './joblist.js';
import { compareFigure, plotConfig, sweepFigure } from './plots.js';
import { loadPlotly } from './plotly.js';
import { objectivesOf } from './outputs.js';
import { tokenMessage, tokenPrompt } from './token.js';

const NARROW = '(max-width: 700px)';
const MAX = 12;
const PALETTE = ['#1f77b4', '#ff7f0e', '#2ca02c', '#9467bd', '#8c564b', '#e377c2', '#17becf', '#bcbd22', '#7f7f7f', '#d62728', '#393b79', '#637939'];
const UNITS = { speed: 'm/s', ws_crit: 'm', 'road.duration': 's', 'model.dt': 's', 'model.m1': 'kg', 'model.cp1': 'N·s/m' };
const SKIP = new Set(['name', 'conventions']);

// Every leaf of a normalised job as "a.b.c" -> JSON text (arrays stay whole).
function flatten(spec, prefix = '', out = new Map()) {
  for (const [k, v] of Object.entries(spec ?? {})) {
    if (!prefix && SKIP.has(k)) continue;
    const key = prefix ? `${prefix}.${k}` : k;
    if (v && typeof v === 'object' && !Array.isArray(v)) flatten(v, key, out);
    else out.set(key, v);
  }
  return out;
}
// The settings whose values differ between the jobs, in the specs' order.
export function differingSettings(specs) {
  const flats = specs.map((s) => flatten(s));
  const keys = [...new Set(flats.flatMap((f) => [...f.keys()]))];
  return keys.filter((k) => new Set(flats.map((f) => JSON.stringify(f.get(k) ?? null))).size > 1);
}
const valueText = (v) => (v === null || v === undefined ? DASH : Array.isArray(v) ? `[${v.map((x) => num(x)).join(', ')}]`
  : typeof v === 'number' ? num(v) : String(v));
const getPath = (spec, key) => key.split('.').reduce((o, k) => (o == null ? undefined : o[k]), spec);

export function renderCompare(main, params) {
  const ids = [...new Set((params.get('ids') ?? '').split(',').map((s) => s.trim()).filter((s) => /^[0-9a-f]{32}$/.test(s)))].slice(0, MAX);
  const st = { stopped: false, plots: new Map(), yMode: 'var', sweepKey: null };
  const mq = window.matchMedia(NARROW);
  const note = h('p', { class: 'list-status', role: 'status' });
  const tokenBox = h('div', { class: 'token-box', hidden: true });
  const jobsBox = h('div', { class: 'compare-jobs' });
  const info = h('p', { class: 'caption', 'data-testid': 'compare-note' });
  const body = h('div', { class: 'grid' });
  const root = h('section', { class: 'compare-view', 'data-testid': 'compare-view', 'data-ids': ids.join(',') },
    h('nav', { class: 'crumbs' }, h('a', { href: '#/' }, '← All jobs')),
    h('section', { class: 'card job-head' },
      h('div', { class: 'job-head-line' }, h('h2', null, `Compare ${ids.length} job${ids.length === 1 ? '' : 's'}`)),
      jobsBox, info, note, tokenBox),
    body);
  main.append(root);
  document.title = `qcar — compare ${ids.length} jobs`;
  if (!ids.length) {
    note.textContent = 'No jobs to compare: tick two or more succeeded jobs in the list and press Compare.';
    return () => {};
  }

  let plotly = null;
  function draw(el, make, filename) {
    st.plots.set(el, { make, filename });
    if (!plotly) return;
    const fig = make(mq.matches);
    plotly.react(el, fig.data, fig.layout, plotConfig(filename));
  }
  const redrawAll = () => { for (const [el, p] of st.plots) draw(el, p.make, p.filename); };
  // Crossing the breakpoint draws each plot anew (Plotly.react from the
  // other layout can leave a legend where the old margin had been).
  const onBreakpoint = () => {
    if (plotly) for (const el of st.plots.keys()) if (el._fullLayout) plotly.purge(el);
    redrawAll();
  };
  mq.addEventListener('change', onBreakpoint);
  const plotlyReady = loadPlotly().then((P) => { if (!st.stopped) { plotly = P; redrawAll(); } },
    (e) => { note.textContent = e.message; });

  async function load() {
    const loaded = await Promise.all(ids.map(async (id, i) => {
      const color = PALETTE[i % PALETTE.length];
      try {
        const job = await api.getJob(id);
        const result = job.status === 'succeeded' ? await api.result(id) : null;
        return { id, job, result, color, label: `${job.name || 'unnamed job'} #${shortId(id)}` };
      } catch (e) {
        return { id, error: e, color, label: `#${shortId(id)}` };
      }
    }));
    if (st.stopped) return;
    const denied = loaded.find((x) => needsToken(x.error));
    if (denied) {
      tokenBox.replaceChildren(tokenPrompt(tokenMessage(denied.error), () => { tokenBox.hidden = true; load(); }));
      tokenBox.hidden = false;
      return;
    }
    render(loaded);
  }

  function render(all) {
    const ok = all.filter((x) => x.result);
    const suspension = ok.filter((x) => x.result.job?.problem === 'suspension');
    const bench = ok.filter((x) => x.result.job?.problem !== 'suspension');
    const shown = suspension.length ? suspension : bench;
    const diff = differingSettings(ok.map((x) => x.result.job));
    jobsBox.replaceChildren(jobsTable(all, diff));
    const notes = [];
    for (const x of all) {
      if (x.error) notes.push(`#${shortId(x.id)}: ${x.error instanceof ApiError && x.error.status === 404 ? 'no such job' : x.error.message}`);
      else if (!x.result) notes.push(`${x.label} is ${x.job.status}: nothing to compare yet`);
    }
    if (suspension.length && bench.length) notes.push(`benchmark jobs (${bench.map((x) => x.label).join(', ')}) are left out: their fronts are not comparable with the suspension's`);
    info.textContent = notes.length ? `${notes.join('; ')}.` : '';
    info.hidden = !notes.length;
    if (!shown.length) { body.replaceChildren(); return; }

    const susp = shown === suspension;
    const fPlot = h('div', { class: 'plot plot-main', 'data-testid': 'compare-plot' });
    // a_w's variance/σ switch: not for jobs with their own objectives.
    const toggle = susp && !shown.some((x) => objectivesOf(x.result).custom) ? h('div', { class: 'seg', role: 'group', 'aria-label': 'vertical axis' },
      [['var', 'variance'], ['std', 'σ']].map(([m, l]) => h('button', {
        type: 'button', class: m === st.yMode ? 'on' : '', 'data-ymode': m, 'aria-pressed': String(m === st.yMode),
        onclick: (ev) => {
          st.yMode = m;
          for (const b of ev.currentTarget.parentNode.children) {
            b.classList.toggle('on', b.dataset.ymode === m);
            b.setAttribute('aria-pressed', String(b.dataset.ymode === m));
          }
          draw(fPlot, makeFront, 'qcar-compare-fronts');
        },
      }, l))) : null;
    const makeFront = (narrow) => compareFigure(shown.map((x) => ({ label: x.label, color: x.color, result: x.result })), { yMode: st.yMode, narrow });
    const cards = [h('section', { class: 'card span-12' },
      h('div', { class: 'card-head' }, h('h3', null, susp ? 'Robust fronts, A and B' : 'Fronts'), toggle), fPlot,
      h('p', { class: 'caption' }, susp
        ? 'Each job\'s feasible front (Taylor moments of a_w) in its colour, its A as a diamond and its B as a square (B at its Taylor moments). Click a job in the legend to hide it; hover a point for its design.'
        : 'Each benchmark job\'s front in its colour.'))];

    // A and B against one differing numeric setting.
    const numeric = diff.filter((k) => shown.every((x) => isNum(getPath(x.result.job, k))));
    if (susp && numeric.length && shown.length >= 2) {
      if (!numeric.includes(st.sweepKey)) st.sweepKey = numeric.find((k) => k !== 'seed' && k !== 'road.seed') ?? numeric[0];
      const sPlot = h('div', { class: 'plot plot-sweep', 'data-testid': 'compare-sweep' });
      const pick = h('select', { 'aria-label': 'setting on the horizontal axis', 'data-testid': 'sweep-key' },
        numeric.map((k) => h('option', { value: k, selected: k === st.sweepKey }, k)));
      const makeSweep = (narrow) => {
        const rows = shown.map((x) => ({ x: getPath(x.result.job, st.sweepKey), label: x.label, color: x.color, result: x.result }))
          .sort((a, b) => a.x - b.x);
        return sweepFigure(rows, { key: st.sweepKey, unit: UNITS[st.sweepKey] ?? '', narrow });
      };
      pick.addEventListener('change', () => { st.sweepKey = pick.value; draw(sPlot, makeSweep, 'qcar-compare-sweep'); });
      cards.push(h('section', { class: 'card span-12' },
        h('div', { class: 'card-head' }, h('h3', null, 'A and B against the setting that differs'), pick), sPlot,
        h('p', { class: 'caption' }, 'Monte Carlo mean of a_w (above) and failure probability (below, with the allowed one dashed) of each job\'s A and B, against the setting chosen.')));
      st.later = () => draw(sPlot, makeSweep, 'qcar-compare-sweep');
    } else st.later = null;
    if (susp) cards.push(statsTable(shown, diff));
    body.replaceChildren(...cards);
    draw(fPlot, makeFront, 'qcar-compare-fronts');
    st.later?.();
    plotlyReady.then(() => { if (!st.stopped) root.dataset.rendered = plotly ? 'true' : 'no-plotly'; });
  }

  load();
  return () => {
    st.stopped = true;
    mq.removeEventListener('change', onBreakpoint);
    if (plotly) for (const el of st.plots.keys()) plotly.purge(el);
  };
}

// The jobs compared: colour, name and id, status, and what differs between them.
function jobsTable(all, diff) {
  const keys = diff.slice(0, 6);
  return h('div', { class: 'table-wrap' }, h('table', { class: 'data compare-jobs', 'data-testid': 'compare-jobs' },
    h('thead', null, h('tr', null, h('th', { scope: 'col', class: 'corner' }, 'job'), h('th', { scope: 'col' }, 'status'),
      keys.map((k) => h('th', { scope: 'col', 'data-key': k }, k, UNITS[k] ? ` (${UNITS[k]})` : '')))),
    h('tbody', null, all.map((x) => h('tr', { 'data-id': x.id },
      h('th', { scope: 'row' }, h('span', { class: 'swatch', style: { background: x.color } }),
        h('a', { href: `#/jobs/${x.id}`, title: x.id }, x.label),
        warningMark(x.result)),
      h('td', null, x.job ? statusBadge(x.job.status) : 'not found'),
      keys.map((k) => h('td', { 'data-key': k }, x.result ? valueText(getPath(x.result.job, k)) : DASH)))))),
  diff.length > keys.length ? h('p', { class: 'caption' }, `Also different: ${diff.slice(keys.length).join(', ')}.`) : null,
  !diff.length && all.length > 1 ? h('p', { class: 'caption' }, 'The jobs\' settings are the same (their names aside).') : null);
}

function warningMark(result) {
  const w = Array.isArray(result?.warnings) ? result.warnings : [];
  if (!w.length && result?.feasible !== false) return null;
  const text = [result.feasible === false ? 'no design meets the reliability target' : null, ...w.map((x) => x.message)].filter(Boolean).join('; ');
  return h('span', { class: 'warn-mark', 'data-testid': 'compare-warning', title: text }, ' ⚠ ', h('span', { class: 'sr-only' }, text));
}

// Rows of A and B of every job: the Monte Carlo statistics with the Taylor failure probability.
function statsTable(shown, diff) {
  const keys = diff.slice(0, 3);
  const cols = [
    ['p_fail', ['P', h('sub', null, 'f'), ' MC (%)'], (d) => percent(d.monte_carlo?.p_fail, 2)],
    ['p_fail_ci', '95 % interval', (d) => (d.monte_carlo?.p_fail_ci ? `${percent(d.monte_carlo.p_fail_ci[0], 2)}–${percent(d.monte_carlo.p_fail_ci[1], 2)}` : DASH)],
    ['p_fail_taylor', ['P', h('sub', null, 'f'), ' Taylor (%)'], (d) => percent(moments(d)?.p_fail, 2)],
    ['aw_mean', ['μ(a', h('sub', null, 'w'), ') (m/s²)'], (d) => fixed(d.monte_carlo?.aw_mean, 4)],
    ['aw_std', ['σ(a', h('sub', null, 'w'), ') (m/s²)'], (d) => fixed(d.monte_carlo?.aw_std, 4)],
    ['ws_mean', 'μ(ws) (m)', (d) => fixed(d.monte_carlo?.ws_mean, 4)],
    ['ws_std', 'σ(ws) (m)', (d) => fixed(d.monte_carlo?.ws_std, 4)],
    ['aw_change', ['μ(a', h('sub', null, 'w'), ') vs reference'], (d, D) => {
      const r = D.reference?.monte_carlo?.aw_mean;
      const v = d.monte_carlo?.aw_mean;
      return isNum(r) && isNum(v) ? `${((v / r - 1) * 100).toFixed(2)} %` : DASH;
    }],
  ];
  const rows = shown.flatMap((x) => [['robust', 'A'], ['deterministic', 'B']].map(([k, letter], j) => {
    const D = x.result.designs ?? {};
    const d = D[k];
    return h('tr', { 'data-id': x.id, 'data-design': k },
      j === 0 ? h('th', { scope: 'row', rowspan: 2, class: 'job-cell' }, h('span', { class: 'swatch', style: { background: x.color } }), x.label) : null,
      j === 0 ? keys.map((key) => h('td', { rowspan: 2, 'data-key': key }, valueText(getPath(x.result.job, key)))) : null,
      h('td', { class: 'design-cell' }, letter),
      cols.map(([c, , f]) => h('td', { 'data-stat': c }, d ? f(d, D) : DASH)));
  }));
  const n = [...new Set(shown.map((x) => x.result.designs?.reference?.monte_carlo?.samples))];
  return h('section', { class: 'card span-12' },
    h('div', { class: 'card-head' }, h('h3', null, 'Statistics of A and B')),
    h('p', { class: 'scroll-hint' }, 'The table scrolls sideways.'),
    h('div', { class: 'table-wrap' }, h('table', { class: 'data compare-stats', 'data-testid': 'compare-table' },
      h('thead', null, h('tr', null, h('th', { scope: 'col', class: 'corner' }, 'job'),
        keys.map((k) => h('th', { scope: 'col', 'data-key': k }, k, UNITS[k] ? ` (${UNITS[k]})` : '')),
        h('th', { scope: 'col' }, 'design'), cols.map(([c, l]) => h('th', { scope: 'col', 'data-stat': c }, l)))),
      h('tbody', null, rows))),
    h('p', { class: 'caption' }, `Monte Carlo (MC) with ${n.map((v) => v ?? '?').join(' / ')} samples per design; Taylor: the first-order estimate. `,
      'μ(a_w) vs reference: the change against each job\'s own nominal design.'));
}

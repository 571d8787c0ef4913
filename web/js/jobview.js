// jobview.js - one job (#/jobs/{id}): status and progress while it runs, its
// error when it fails, and once it succeeded the Pareto front, the Monte Carlo
// histograms, the statistics table (the paper's Table 2), the convergence,
// the settings, the cost and the downloads.
import { api, ApiError, TERMINAL } from './api.js';
import { h, dl } from './dom.js';
import { DASH, duration, fixed, isNum, localTime, num, paretoCsv, percent, phaseLabel } from './format.js';
import { progressBar, setProgress, statusBadge } from './joblist.js';
import { convergenceFigure, histogramFigure, paretoFigure, plotConfig } from './plots.js';
import { loadPlotly } from './plotly.js';

const NARROW = '(max-width: 700px)';
const ROWS = [['reference', 'Reference values'], ['deterministic', 'Deterministic (B)'], ['robust', 'Robust (A)']];
const STATS = [
  { key: 'p_fail', label: 'Failure probability', unit: '%', fmt: (v) => percent(v, 2), ci: true },
  { key: 'aw_mean', label: 'μ(a_w)', unit: 'm/s²', fmt: (v) => fixed(v, 4) },
  { key: 'aw_std', label: 'σ(a_w)', unit: 'm/s²', fmt: (v) => fixed(v, 4) },
  { key: 'ws_mean', label: 'μ(ws)', unit: 'm', fmt: (v) => fixed(v, 4) },
  { key: 'ws_std', label: 'σ(ws)', unit: 'm', fmt: (v) => fixed(v, 4) },
];
const VARS = [['css', 'N·s/m'], ['kss', 'N/m'], ['cs1', 'N·s/m'], ['ks1', 'N/m']];

const sub = (base, s) => [base, h('sub', null, s)];
const labelNode = (label) => {
  const m = /^(.*)\((a_w|ws)\)$/.exec(label);
  if (!m) return label;
  return m[2] === 'a_w' ? [m[1], '(', sub('a', 'w'), ')'] : label;
};

export function renderJob(main, id) {
  const st = { stopped: false, timer: null, plots: new Map(), urls: [], result: null, job: null, shownSpec: false, plotlyAsked: null };
  const mq = window.matchMedia(NARROW);

  const title = h('h2', { class: 'job-title', 'data-testid': 'job-name' }, 'Job ', h('code', null, id.slice(0, 8)));
  const badge = statusBadge('loading');
  const meta = h('div', { class: 'job-meta-block' });
  const phase = h('div', { class: 'phase', 'data-testid': 'job-phase' });
  const bar = progressBar({ status: 'queued', progress: { fraction: 0 } }, 'job-progress');
  const counts = h('div', { class: 'progress-counts', 'data-testid': 'job-progress-counts' });
  const progressPanel = h('div', { class: 'progress-panel', 'data-testid': 'job-progress-panel', hidden: true }, phase, bar, counts);
  const errorPanel = h('div', { class: 'error-panel', 'data-testid': 'job-error', role: 'alert', hidden: true });
  const note = h('p', { class: 'list-status', role: 'status' });
  const cancel = h('button', { type: 'button', class: 'small secondary', 'data-action': 'cancel', disabled: true }, 'Cancel');
  const del = h('button', { type: 'button', class: 'small danger', 'data-action': 'delete', disabled: true }, 'Delete');
  const jsonLink = h('a', { class: 'button small secondary disabled', 'data-testid': 'download-json', 'aria-disabled': 'true' }, 'Result JSON');
  const csvLink = h('a', { class: 'button small secondary disabled', 'data-testid': 'download-csv', 'aria-disabled': 'true' }, 'Front CSV');
  const head = h('section', { class: 'card job-head' },
    h('div', { class: 'job-head-line' }, title, badge),
    meta, progressPanel, errorPanel,
    h('div', { class: 'job-actions' }, cancel, del, h('span', { class: 'spacer' }), jsonLink, csvLink), note);
  const body = h('div', { class: 'job-body' });
  const root = h('section', { class: 'job-view', 'data-testid': 'job-view', 'data-id': id },
    h('nav', { class: 'crumbs' }, h('a', { href: '#/' }, '← All jobs')), head, body);
  main.append(root);

  // ---- plots ----------------------------------------------------------------
  // Each plot remembers how to make its figure, so that crossing the narrow
  // breakpoint redraws it with the narrow layout.
  let plotly = null;
  let plotlyError = null;
  function draw(el, make, filename) {
    st.plots.set(el, { make, filename });
    if (plotlyError) {
      el.replaceChildren(h('p', { class: 'error plot-message' }, plotlyError));
      return;
    }
    if (!plotly) {
      if (!el.firstChild) el.append(h('p', { class: 'muted plot-message' }, 'Loading Plotly.js…'));
      return;
    }
    el.querySelector(':scope > .plot-message')?.remove();
    const fig = make(mq.matches);
    plotly.react(el, fig.data, fig.layout, plotConfig(filename));
  }
  const redrawAll = () => { for (const [el, p] of st.plots) draw(el, p.make, p.filename); };
  mq.addEventListener('change', redrawAll);
  function needPlotly() {
    return loadPlotly().then((P) => { if (!st.stopped) { plotly = P; redrawAll(); } },
      (e) => { plotlyError = e.message; redrawAll(); });
  }

  // ---- head -----------------------------------------------------------------
  function updateHead(job) {
    st.job = job;
    root.dataset.status = job.status;
    title.replaceChildren(job.name || '(unnamed job)');
    document.title = `qcar — ${job.name || job.id}`;
    badge.className = `badge status-${job.status}`;
    badge.textContent = job.status === 'running' && job.cancel_requested ? 'cancelling' : job.status;
    const t = (iso) => (iso ? h('time', { datetime: iso, title: `${iso} (UTC)` }, localTime(iso)) : DASH);
    meta.replaceChildren(dl([
      ['id', h('code', { 'data-testid': 'job-id' }, job.id)],
      ['problem', job.spec?.problem ?? DASH],
      ['created', t(job.created_at)],
      ['started', t(job.started_at)],
      ['finished', t(job.finished_at)],
      ['compute time', duration(job.run_seconds)],
      job.attempts > 1 ? ['attempts', String(job.attempts)] : null,
    ], { class: 'meta' }));
    const live = !TERMINAL.has(job.status);
    progressPanel.hidden = !live;
    if (live) {
      const p = job.progress ?? {};
      phase.replaceChildren(h('strong', null, job.status === 'queued' ? 'Queued' : 'Running'), ': ', phaseLabel(job),
        job.cancel_requested ? ' (cancel requested)' : '');
      phase.dataset.phase = p.phase ?? '';
      setProgress(bar, job);
      counts.textContent = `${((p.fraction ?? 0) * 100).toFixed(1)} % · ${(p.simulations ?? 0).toLocaleString('en-US')} of ` +
        `${isNum(p.budget) ? p.budget.toLocaleString('en-US') : '?'} simulations`;
      counts.dataset.fraction = String(p.fraction ?? 0);
    }
    if (job.status === 'failed' || job.status === 'cancelled') {
      errorPanel.hidden = false;
      errorPanel.className = `error-panel ${job.status}`;
      const e = job.error;
      errorPanel.replaceChildren(h('strong', null, job.status === 'failed' ? 'The job failed' : 'The job was cancelled'),
        ...(e ? [': ', h('code', { 'data-testid': 'job-error-code' }, e.code), ' ',
          h('span', { 'data-testid': 'job-error-message' }, e.message)] : ['.']));
    } else errorPanel.hidden = true;
    cancel.disabled = !live || job.cancel_requested;
    del.disabled = live;
    if (job.status === 'succeeded') {
      jsonLink.href = api.resultUrl(job.id);
      jsonLink.download = `qcar-${job.id}-result.json`;
      jsonLink.classList.remove('disabled');
      jsonLink.removeAttribute('aria-disabled');
    }
    if (!st.shownSpec && !st.result && job.spec) {
      st.shownSpec = true;
      body.replaceChildren(settingsCard(job.spec, null, job));
    }
  }

  cancel.addEventListener('click', async () => {
    cancel.disabled = true;
    try { await api.cancel(id); } catch (e) { note.textContent = `Cancel: ${e.message}`; }
    poll();
  });
  let armed = null;
  del.addEventListener('click', async () => {
    if (!armed) {
      del.textContent = 'Really delete?';
      del.classList.add('armed');
      armed = setTimeout(() => { armed = null; del.textContent = 'Delete'; del.classList.remove('armed'); }, 4000);
      return;
    }
    clearTimeout(armed);
    armed = null;
    try { await api.remove(id); location.hash = '#/'; } catch (e) { note.textContent = `Delete: ${e.message}`; }
  });

  // ---- polling ----------------------------------------------------------------
  let polling = false;
  async function poll() {
    if (st.stopped || polling) return;
    polling = true;
    clearTimeout(st.timer);
    let next = 1000;
    try {
      const job = await api.getJob(id);
      if (st.stopped) return;
      updateHead(job);
      note.textContent = '';
      // Plotly.js only once there is something to plot: its start blocks the
      // page for a moment, which would freeze a running job's progress.
      if (!st.plotlyAsked && job.status === 'succeeded') st.plotlyAsked = needPlotly();
      if (job.status === 'succeeded' && !st.result) {
        const result = await api.result(id);
        if (st.stopped) return;
        st.result = result;
        renderResult(job, result);
      }
      if (TERMINAL.has(job.status)) next = 0;
    } catch (e) {
      if (e instanceof ApiError && e.status === 404) {
        root.dataset.status = 'missing';
        badge.className = 'badge status-failed';
        badge.textContent = 'not found';
        note.textContent = `There is no job ${id} (deleted, or never submitted).`;
        next = 0;
      } else {
        note.textContent = `Cannot reach the job: ${e.message} (retrying)`;
        next = 3000;
      }
    } finally {
      polling = false;
    }
    if (next && !st.stopped) st.timer = setTimeout(poll, next);
  }

  // ---- the result -------------------------------------------------------------
  function renderResult(job, result) {
    const spec = result.job ?? job.spec;
    const suspension = spec.problem === 'suspension';
    const D = result.designs;
    const cards = [];
    const side = []; // the column beside the front: the designs, the convergence
    const later = []; // plots drawn once their cards are in the page

    const csv = new Blob([paretoCsv(result)], { type: 'text/csv' });
    const url = URL.createObjectURL(csv);
    st.urls.push(url);
    csvLink.href = url;
    csvLink.download = `qcar-${job.id}-pareto.csv`;
    csvLink.classList.remove('disabled');
    csvLink.removeAttribute('aria-disabled');

    // Pareto front
    const pPlot = h('div', { class: 'plot plot-main', 'data-testid': 'pareto-plot' });
    let yMode = 'var';
    const toggle = suspension ? h('div', { class: 'seg', role: 'group', 'aria-label': 'vertical axis' },
      [['var', 'variance'], ['std', 'σ']].map(([m, l]) => h('button', {
        type: 'button', class: m === yMode ? 'on' : '', 'data-ymode': m, 'aria-pressed': String(m === yMode),
        onclick: (ev) => {
          yMode = m;
          for (const b of ev.currentTarget.parentNode.children) {
            b.classList.toggle('on', b.dataset.ymode === m);
            b.setAttribute('aria-pressed', String(b.dataset.ymode === m));
          }
          draw(pPlot, (narrow) => paretoFigure(result, { yMode, narrow }), `qcar-${job.id}-pareto`);
        },
      }, l))) : null;
    const ind = result.indicators ?? {};
    const indicators = dl([
      ['front size', String(ind.front_size ?? DASH)],
      ['hypervolume', h('span', { 'data-testid': 'hypervolume' }, fixed(ind.hypervolume, 4))],
      ['reference point', Array.isArray(ind.hypervolume_reference) ? `(${ind.hypervolume_reference.map((v) => num(v)).join(', ')})` : DASH],
      'igd' in ind ? ['IGD', h('span', { 'data-testid': 'igd' }, fixed(ind.igd, 4))] : null,
    ], { class: 'meta inline', 'data-testid': 'indicators' });
    cards.push(h('section', { class: 'card span-7' },
      h('div', { class: 'card-head' }, h('h3', null, suspension ? 'Robust Pareto front' : `Front of ${spec.problem}`), toggle),
      pPlot,
      h('p', { class: 'caption' }, suspension
        ? ['Taylor moments of a', h('sub', null, 'w'), ' for each design on the final archive; A is chosen by the utility ',
          `(weights ${spec.utility_weights?.join(', ')}), B is the deterministic optimum at its Taylor moments (not on the front). `,
          'Drag to zoom, double-click to reset; hover a point for its design.']
        : ['A benchmark of the optimizer alone: no designs and no Monte Carlo. The dashed line is the true front.']),
      indicators));

    if (suspension && D) {
      side.push(designsCard(D));
      const hAw = h('div', { class: 'plot', 'data-testid': 'hist-aw' });
      const hWs = h('div', { class: 'plot', 'data-testid': 'hist-ws' });
      const n = D.reference?.monte_carlo?.samples;
      cards.push(h('section', { class: 'card span-6' },
        h('div', { class: 'card-head' }, h('h3', null, 'Monte Carlo: a', h('sub', null, 'w'))), hAw,
        h('p', { class: 'caption' }, `${n ?? '?'} ${spec.monte_carlo?.sampling ?? ''} samples per design, on shared bins.`)));
      cards.push(h('section', { class: 'card span-6' },
        h('div', { class: 'card-head' }, h('h3', null, 'Monte Carlo: working space')), hWs,
        h('p', { class: 'caption' }, `The dashed line is ws_crit = ${num(spec.ws_crit)} m: samples right of it fail.`)));
      cards.push(statsCard(D, spec));
      later.push(() => draw(hAw, (narrow) => histogramFigure(D, 'aw', { narrow }), `qcar-${job.id}-hist-aw`));
      later.push(() => draw(hWs, (narrow) => histogramFigure(D, 'ws', { wsCrit: spec.ws_crit, narrow }), `qcar-${job.id}-hist-ws`));
    } else if (suspension) {
      side.push(h('section', { class: 'card' }, h('h3', null, 'Designs'),
        h('p', { class: 'muted' }, 'This run produced no designs (no Monte Carlo validation to show).')));
    }

    if (Array.isArray(result.history) && result.history.length) {
      const cPlot = h('div', { class: 'plot plot-small', 'data-testid': 'convergence-plot' });
      side.push(h('section', { class: 'card' },
        h('div', { class: 'card-head' }, h('h3', null, 'Convergence')), cPlot,
        h('p', { class: 'caption' }, suspension
          ? 'Hypervolume of the feasible archive per MOQPSO iteration, scaled by the first feasible archive\'s ranges, against (1.1, 1.1); the hypervolume under the front scales by the final front\'s own ranges.'
          : 'Hypervolume of the archive per iteration, against (1, 1).')));
      later.push(() => draw(cPlot, (narrow) => convergenceFigure(result, { narrow }), `qcar-${job.id}-convergence`));
    }
    cards.push(settingsCard(spec, result, job));

    if (side.length) cards.splice(1, 0, h('div', { class: 'stack span-5' }, side));
    body.replaceChildren(h('div', { class: 'grid' }, cards));
    draw(pPlot, (narrow) => paretoFigure(result, { yMode, narrow }), `qcar-${job.id}-pareto`);
    for (const f of later) f();
    st.plotlyAsked.then(() => { if (!st.stopped) root.dataset.rendered = plotly ? 'true' : 'no-plotly'; });
  }

  poll();
  return () => {
    st.stopped = true;
    clearTimeout(st.timer);
    mq.removeEventListener('change', redrawAll);
    if (plotly) for (const el of st.plots.keys()) plotly.purge(el);
    for (const u of st.urls) URL.revokeObjectURL(u);
  };
}

// ---- cards ----------------------------------------------------------------------

function designsCard(D) {
  const cols = [['reference', 'Reference'], ['deterministic', 'B'], ['robust', 'A']];
  const ref = D.reference?.monte_carlo?.aw_mean;
  const rows = [
    ...VARS.map(([k, u]) => [h('span', null, h('span', { class: 'var' }, k), ` (${u})`), (d) => num(d.design?.[k]), k]),
    [['a', h('sub', null, 'w'), ' at the mean (m/s²)'], (d) => fixed(d.aw, 4), 'aw'],
    [['ws', h('sub', null, 'max'), ' at the mean (m)'], (d) => fixed(d.ws_max, 4), 'ws_max'],
    [['μ(a', h('sub', null, 'w'), ') against the reference'], (d, key) => key === 'reference' || !isNum(ref) || !isNum(d.monte_carlo?.aw_mean) ? DASH
      : `${((d.monte_carlo.aw_mean / ref - 1) * 100).toFixed(2)} %`, 'aw_change'],
  ];
  const table = h('table', { class: 'data designs', 'data-testid': 'designs-table' },
    h('thead', null, h('tr', null, h('th', { scope: 'col', class: 'corner' }, h('span', { class: 'sr-only' }, 'design')),
      cols.map(([k, l]) => h('th', { scope: 'col', class: `col-${k}` }, h('span', { class: `swatch sw-${k}` }), l)))),
    h('tbody', null, rows.map(([label, f, key]) => h('tr', { 'data-var': key }, h('th', { scope: 'row' }, label),
      cols.map(([k]) => h('td', { 'data-design': k }, D[k] ? f(D[k], k) : DASH))))));
  const A = D.robust ?? {};
  const B = D.deterministic ?? {};
  return h('section', { class: 'card' },
    h('div', { class: 'card-head' }, h('h3', null, 'Designs')),
    h('div', { class: 'table-wrap' }, table),
    h('p', { class: 'caption' },
      `A: utility ${num(A.utility, 4)}, ${Number.isInteger(A.front_index) ? `front point ${A.front_index}` : 'not on the front'}. `,
      `B: ${B.iterations ?? '?'} PSO iterations, ${B.converged ? 'stopped by its tolerance' : 'budget spent'}.`));
}

function statsCard(D, spec) {
  const head1 = h('tr', null, h('th', { rowspan: 2, scope: 'col', class: 'corner' }, 'solution'),
    STATS.map((s) => h('th', { colspan: s.ci ? 3 : 2, scope: 'colgroup', class: 'group' }, labelNode(s.label), ` [${s.unit}]`)));
  const head2 = h('tr', null, STATS.map((s) => [
    h('th', { scope: 'col', class: 'src' }, 'MC'),
    s.ci ? h('th', { scope: 'col', class: 'src' }, '95 % interval') : null,
    h('th', { scope: 'col', class: 'src taylor' }, 'Taylor'),
  ]));
  const rows = ROWS.map(([key, label]) => {
    const d = D[key];
    const mc = d?.monte_carlo ?? {};
    const ty = d?.taylor ?? {};
    return h('tr', { 'data-row': key }, h('th', { scope: 'row' }, h('span', { class: `swatch sw-${key}` }), label),
      STATS.map((s) => {
        const cells = [h('td', { 'data-stat': s.key, 'data-src': 'mc', title: isNum(mc[s.key]) ? String(mc[s.key]) : 'not finite' },
          s.fmt(mc[s.key]))];
        if (s.ci) {
          const [lo, hi] = Array.isArray(mc.p_fail_ci) ? mc.p_fail_ci : [null, null];
          cells.push(h('td', { 'data-stat': 'p_fail_ci', 'data-src': 'mc', class: 'ci', title: `${mc.failures ?? '?'} of ${mc.samples ?? '?'} samples fail (Wilson interval)` },
            h('span', { 'data-bound': 'lo' }, percent(lo, 2)), '–', h('span', { 'data-bound': 'hi' }, percent(hi, 2))));
        }
        cells.push(h('td', { 'data-stat': s.key, 'data-src': 'taylor', class: 'taylor', title: isNum(ty[s.key]) ? String(ty[s.key]) : 'not finite' },
          s.fmt(ty[s.key])));
        return cells;
      }));
  });
  const n = D.reference?.monte_carlo?.samples;
  return h('section', { class: 'card span-12' },
    h('div', { class: 'card-head' }, h('h3', null, 'Statistics of the solutions')),
    h('p', { class: 'scroll-hint' }, 'The table scrolls sideways.'),
    h('div', { class: 'table-wrap' }, h('table', { class: 'data stats', 'data-testid': 'stats-table' },
      h('thead', null, head1, head2), h('tbody', null, rows))),
    h('p', { class: 'caption' }, `Monte Carlo (MC): ${n ?? '?'} ${spec.monte_carlo?.sampling === 'random' ? 'random' : 'Latin-hypercube'} samples per design, with the 95 % (Wilson) interval of the failure probability; `,
      `Taylor: the first-order estimate (failure probability by the normal approximation). Failure: ws_max > ws_crit = ${num(spec.ws_crit)} m; required reliability ${percent(spec.reliability, 2)} %. The layout of the paper's Table 2.`));
}

function settingsCard(spec, result, job) {
  const pair = (a) => (Array.isArray(a) ? `[${a.map((v) => num(v)).join(', ')}]` : DASH);
  const susp = spec.problem === 'suspension';
  const rows = susp ? [
    ['problem', 'suspension (the paper\'s quarter car)'],
    ...VARS.map(([k, u]) => [`bounds ${k}`, `${pair(spec.bounds?.[k])} ${u}`]),
    ['nominal', VARS.map(([k]) => `${k} ${num(spec.nominal?.[k])}`).join(', ')],
    ['cv', num(spec.cv)],
    ['road', `class ${spec.road_class}, ${num(spec.speed)} m/s, ${num(spec.road?.duration)} s, road seed ${spec.road?.seed}, amplitude ${spec.road?.amplitude}`],
    ['ws_crit', `${num(spec.ws_crit)} m (${spec.ws_reference})`],
    ['reliability', num(spec.reliability)],
    ['weighting', spec.weighting],
    ['seed', String(spec.seed)],
    ['robust (MOQPSO)', `${spec.robust?.particles} particles, budget ${spec.robust?.budget?.toLocaleString('en-US')} simulations`],
    ['deterministic (PSO)', `${spec.deterministic?.particles} particles, budget ${spec.deterministic?.budget?.toLocaleString('en-US')} simulations`],
    ['Monte Carlo', `${spec.monte_carlo?.samples?.toLocaleString('en-US')} samples (${spec.monte_carlo?.sampling}), ${spec.monte_carlo?.bins} bins`],
    ['utility', `weights ${pair(spec.utility_weights)}, normalisation ${spec.utility_normalisation ?? 'none'}`],
  ] : [
    ['problem', `${spec.problem} (benchmark)`],
    ['dimensions', String(spec.dimensions ?? DASH)],
    ['seed', String(spec.seed)],
    ['optimizer (MOQPSO)', `${spec.robust?.particles} particles, budget ${spec.robust?.budget?.toLocaleString('en-US')} evaluations, archive ${spec.robust?.archive}`],
  ];
  const cost = result?.cost;
  const costRows = [
    cost ? [susp ? 'simulations' : 'evaluations', h('span', { 'data-testid': 'cost-simulations' }, cost.simulations.toLocaleString('en-US'))] : null,
    cost ? ['wall time', duration(cost.wall_seconds)] : null,
    cost ? ['threads', String(cost.threads)] : null,
    ['compute time', duration(job?.run_seconds)],
  ];
  const conv = spec.conventions ?? {};
  return h('section', { class: 'card span-12', 'data-testid': 'settings-card' },
    h('div', { class: 'card-head' }, h('h3', null, 'Settings and cost')),
    h('div', { class: 'settings-cols' },
      h('div', null, dl(rows, { class: 'meta', 'data-testid': 'job-settings' })),
      h('div', null, h('h4', { class: 'first' }, 'Cost'), dl(costRows, { class: 'meta', 'data-testid': 'job-cost' }))),
    Object.keys(conv).length ? h('details', null, h('summary', null, 'Conventions in force'),
      h('ul', { class: 'conventions' }, Object.entries(conv).map(([k, v]) =>
        h('li', null, h('code', null, k), ': ', v?.note ?? JSON.stringify(v?.value))))) : null,
    h('details', null, h('summary', null, 'The normalised job (JSON)'),
      h('pre', { class: 'json' }, JSON.stringify(spec, null, 2))));
}


// jobview.js - one job (#/jobs/{id}): status and progress while it runs, its
// error when it fails, and once it succeeded the result, section by section
// (SECTIONS below): the Pareto front with its reliability panel, the designs
// and the convergence, the front's designs in parallel coordinates, the Monte
// Carlo histograms, the statistics table (the paper's Table 2), a panel that
// evaluates one design against the job's settings, the settings and the cost.
// A suspension job's view also shows how its designs behave (dynamics.js):
// what the spread of a_w and ws comes from (importance-plot: each uncertain
// variable's share of the variances, first order or Monte Carlo), the
// frequency responses of the reference, A and B (frf-plot: seat acceleration
// per metre of road, raw and W_k-weighted, and the working space, on log axes
// with the road's input band) beside their modes (modes-table), the time
// histories of a design on the job's road (time-plot: A first, a selector or a
// click on the front for another) and the road itself (road-plot: profile,
// and PSD against the ISO 8608 class band). Those come from POST
// /api/v1/evaluate, requested when the view opens.
// The result's warnings (an infeasible problem) show in the head.
import { api, ApiError, getToken, needsToken, TERMINAL } from './api.js';
import { h, dl } from './dom.js';
import { DASH, duration, fixed, isNum, localTime, moments, num, paretoCsv, percent, phaseLabel, shortId } from './format.js';
import { progressBar, setProgress, statusBadge } from './joblist.js';
import {
  convergenceFigure, histogramFigure, NAMES, paretoFigure, parcoordsFigure, plotConfig,
} from './plots.js';
import { loadPlotly } from './plotly.js';
import { dynamicsContext, frfSections, importanceSection, timeSections } from './dynamics.js';
import { tokenMessage, tokenPrompt } from './token.js';
import { constraintList, constraintSections } from './constraints.js';
import { constraintLabel, objectivesOf, OUTPUTS } from './outputs.js';
import { rideStatsCard, statsCard } from './statstables.js';
import { scenarioSections } from './scenarios.js';

const NARROW = '(max-width: 700px)';
const VARS = [['css', 'N·s/m'], ['kss', 'N/m'], ['cs1', 'N·s/m'], ['ks1', 'N/m']];
// POST /api/v1/evaluate's caps (schema/openapi.yaml): Monte Carlo samples, and
// simulated time steps ((1 + 15 with Taylor + mc) x the job's steps).
const EVAL_MAX_MC = 2000;
const EVAL_MAX_WORK = 1.2e7;

// The sections of a succeeded job's view, in page order. Each takes the view's
// context and returns grid items (or nothing when the result has no data for
// it); plots are drawn through ctx.draw once the items are in the page.
// The dynamics sections (importance, frf with modes, time with road) are in
// dynamics.js; frf and time read their data from POST /api/v1/evaluate
// (ctx.dyn), the importance from the result.
const SECTIONS = [
  { id: 'front', build: frontSection },
  { id: 'parcoords', build: parcoordsSection },
  { id: 'constraints', build: constraintSections },
  { id: 'scenarios', build: scenarioSections },
  { id: 'histograms', build: histogramSections },
  { id: 'statistics', build: (ctx) => (ctx.suspension && ctx.D ? [statsCard(ctx.D, ctx.spec, ctx.result), rideStatsCard(ctx.D, ctx.spec)] : null) },
  { id: 'importance', build: importanceSection },
  { id: 'frf', build: frfSections },
  { id: 'time', build: timeSections },
  { id: 'evaluate', build: evaluateSection },
  { id: 'settings', build: (ctx) => settingsCard(ctx.spec, ctx.result, ctx.job) },
];

export function renderJob(main, id) {
  const st = { stopped: false, timer: null, plots: new Map(), urls: [], result: null, job: null, spec: null, shownSpec: false, plotlyAsked: null };
  const mq = window.matchMedia(NARROW);

  const title = h('h2', { class: 'job-title', 'data-testid': 'job-name' }, 'Job ', h('code', { title: id }, `#${shortId(id)}`));
  const badge = statusBadge('loading');
  const meta = h('div', { class: 'job-meta-block' });
  const phase = h('div', { class: 'phase', 'data-testid': 'job-phase' });
  const bar = progressBar({ status: 'queued', progress: { fraction: 0 } }, 'job-progress');
  const counts = h('div', { class: 'progress-counts', 'data-testid': 'job-progress-counts' });
  // The fraction is simulations over the budget, and the budget is an upper
  // bound: a phase that stops early (the deterministic PSO on its tolerance)
  // leaves the rest of its share unspent, and the bar jumps to the next phase.
  const budgetNote = 'The budget is an upper bound: each phase may stop before it has spent its share ' +
    '(the deterministic PSO stops once it meets its tolerance), so the bar can jump ahead when a phase ends early.';
  bar.title = budgetNote;
  const progressNote = h('p', { class: 'progress-note', 'data-testid': 'progress-note' }, budgetNote);
  const progressPanel = h('div', { class: 'progress-panel', 'data-testid': 'job-progress-panel', hidden: true }, phase, bar, counts, progressNote);
  const errorPanel = h('div', { class: 'error-panel', 'data-testid': 'job-error', role: 'alert', hidden: true });
  const warnPanel = h('div', { class: 'warn-panel', 'data-testid': 'warnings', role: 'alert', hidden: true });
  const note = h('p', { class: 'list-status', role: 'status' });
  const tokenBox = h('div', { class: 'token-box', hidden: true });
  const cancel = h('button', { type: 'button', class: 'small secondary', 'data-action': 'cancel', disabled: true }, 'Cancel');
  const del = h('button', { type: 'button', class: 'small danger', 'data-action': 'delete', disabled: true }, 'Delete');
  const clone = h('a', { class: 'button small secondary disabled', 'data-testid': 'clone-button', 'aria-disabled': 'true',
    title: 'a new job with these settings, in the form, to change and submit' }, 'Clone');
  const jsonLink = h('a', { class: 'button small secondary disabled', 'data-testid': 'download-json', 'aria-disabled': 'true' }, 'Result JSON');
  const csvLink = h('a', { class: 'button small secondary disabled', 'data-testid': 'download-csv', 'aria-disabled': 'true' }, 'Front CSV');
  const head = h('section', { class: 'card job-head' },
    h('div', { class: 'job-head-line' }, title, badge),
    meta, progressPanel, errorPanel, warnPanel,
    h('div', { class: 'job-actions' }, cancel, del, clone, h('span', { class: 'spacer' }), jsonLink, csvLink), note, tokenBox);
  const body = h('div', { class: 'job-body' });
  // A child of a study links back to it (docs/studies.md).
  const studyLink = h('a', { 'data-testid': 'job-study-link' });
  const studyCrumb = h('span', { hidden: true }, ' · ', studyLink);
  const root = h('section', { class: 'job-view', 'data-testid': 'job-view', 'data-id': id },
    h('nav', { class: 'crumbs' }, h('a', { href: '#/' }, '← All jobs'), studyCrumb), head, body);
  main.append(root);

  // ---- plots ----------------------------------------------------------------
  // Each plot remembers how to make its figure, so that crossing the narrow
  // breakpoint (or a change of what it shows) redraws it.
  let plotly = null;
  let plotlyError = null;
  function draw(el, make, filename, onDrawn) {
    const known = st.plots.get(el);
    st.plots.set(el, { make, filename, onDrawn: onDrawn ?? known?.onDrawn, bound: known?.bound });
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
    const p = plotly.react(el, fig.data, fig.layout, plotConfig(filename));
    const entry = st.plots.get(el);
    if (entry.onDrawn && !entry.bound) {
      entry.bound = true;
      Promise.resolve(p).then(() => { if (!st.stopped) entry.onDrawn(el); });
    }
  }
  const redrawAll = () => { for (const [el, p] of st.plots) draw(el, p.make, p.filename); };
  // Crossing the breakpoint draws each plot anew: Plotly.react from the
  // narrow layout kept the wide legend where the narrow one's margin had
  // been, over the top panel. Purging drops the plot's event handlers, so
  // they are bound again.
  const onBreakpoint = () => {
    if (plotly) for (const [el, p] of st.plots) if (el._fullLayout) { plotly.purge(el); p.bound = false; }
    redrawAll();
  };
  mq.addEventListener('change', onBreakpoint);
  // The plots below the first screen are drawn once they come into the window
  // (Plotly's drawing blocks the page for a moment each).
  const observers = [];
  function drawWhenVisible(el, make, filename, onDrawn) {
    if (!('IntersectionObserver' in window)) { draw(el, make, filename, onDrawn); return; }
    if (!el.firstChild) el.append(h('p', { class: 'muted plot-message' }, 'Drawn when scrolled into view…'));
    const io = new IntersectionObserver((entries) => {
      if (!entries.some((e) => e.isIntersecting)) return;
      io.disconnect();
      draw(el, make, filename, onDrawn);
    });
    io.observe(el);
    observers.push(io);
  }
  function needPlotly() {
    return loadPlotly().then((P) => { if (!st.stopped) { plotly = P; redrawAll(); } },
      (e) => { plotlyError = e.message; redrawAll(); });
  }

  // ---- head -----------------------------------------------------------------
  function updateHead(job) {
    st.job = job;
    if (job.study) {
      studyCrumb.hidden = false;
      studyLink.href = `#/studies/${job.study}`;
      studyLink.textContent = `child ${job.study_index} of its study`;
    }
    root.dataset.status = job.status;
    title.replaceChildren(job.name || 'unnamed job', ' ', h('code', { class: 'job-id', title: job.id }, `#${shortId(job.id)}`));
    document.title = `qcar — ${job.name || `job #${shortId(job.id)}`}`;
    badge.className = `badge status-${job.status}`;
    badge.textContent = job.status === 'running' && job.cancel_requested ? 'cancelling' : job.status;
    const t = (iso) => (iso ? h('time', { datetime: iso, title: `${iso} (UTC)` }, localTime(iso)) : DASH);
    meta.replaceChildren(dl([
      ['id', h('code', { 'data-testid': 'job-id' }, job.id)],
      ['problem', st.spec?.problem ?? DASH],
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
    if (st.spec) {
      clone.href = `#/?clone=${job.id}`;
      clone.classList.remove('disabled');
      clone.removeAttribute('aria-disabled');
    }
    if (job.status === 'succeeded' && !jsonLink.href) {
      jsonLink.download = `qcar-${job.id}-result.json`;
      setResultLink(job.id);
    }
    // The settings card's compute time follows the job (the card is drawn once).
    const runTime = body.querySelector('[data-testid=cost-run-time]');
    if (runTime) runTime.textContent = duration(job.run_seconds);
    if (!st.shownSpec && !st.result && st.spec) {
      st.shownSpec = true;
      body.replaceChildren(settingsCard(st.spec, null, job));
    }
  }
  // The result JSON: the API's address; with a token (--token-read) a plain
  // link would go without it, so the page fetches the bytes itself.
  async function setResultLink(jobId) {
    if (getToken()) {
      try {
        const text = await api.resultText(jobId);
        const url = URL.createObjectURL(new Blob([text], { type: 'application/json' }));
        st.urls.push(url);
        jsonLink.href = url;
      } catch { return; }
    } else jsonLink.href = api.resultUrl(jobId);
    jsonLink.classList.remove('disabled');
    jsonLink.removeAttribute('aria-disabled');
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
      // The light resource each time; the spec (?view=full) once.
      const [job, full] = await Promise.all([api.getJob(id), st.spec ? null : api.getJobFull(id)]);
      if (st.stopped) return;
      if (full?.spec) st.spec = full.spec;
      tokenBox.hidden = true;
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
      } else if (needsToken(e)) {
        note.textContent = '';
        tokenBox.replaceChildren(tokenPrompt(tokenMessage(e), () => { tokenBox.hidden = true; poll(); }));
        tokenBox.hidden = false;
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
    const spec = result.job ?? st.spec;
    const csv = new Blob([paretoCsv(result)], { type: 'text/csv' });
    const url = URL.createObjectURL(csv);
    st.urls.push(url);
    csvLink.href = url;
    csvLink.download = `qcar-${job.id}-pareto.csv`;
    csvLink.classList.remove('disabled');
    csvLink.removeAttribute('aria-disabled');
    showWarnings(warnPanel, result);

    const ctx = {
      job, result, spec, suspension: spec.problem === 'suspension', D: result.designs, id: job.id,
      draw, drawWhenVisible, later: [], isStopped: () => st.stopped,
      // What the front plot shows besides the result: the brushed designs of
      // the parallel coordinates, an evaluated design.
      front: { yMode: 'var', highlight: null, evaluated: null, el: null, redraw: () => {}, onPick: null },
    };
    if (ctx.suspension && ctx.D) ctx.dyn = dynamicsContext(ctx);
    const items = [];
    for (const s of SECTIONS) {
      const out = s.build(ctx);
      for (const el of [out].flat()) if (el) { el.dataset.section = s.id; items.push(el); }
    }
    body.replaceChildren(h('div', { class: 'grid' }, items));
    for (const f of ctx.later) f();
    st.plotlyAsked.then(() => { if (!st.stopped) root.dataset.rendered = plotly ? 'true' : 'no-plotly'; });
  }

  poll();
  return () => {
    st.stopped = true;
    clearTimeout(st.timer);
    mq.removeEventListener('change', onBreakpoint);
    for (const io of observers) io.disconnect();
    if (plotly) for (const el of st.plots.keys()) plotly.purge(el);
    for (const u of st.urls) URL.revokeObjectURL(u);
  };
}

// ---- the head's warnings ------------------------------------------------------------
// The result document's top-level "feasible" and "warnings" [{code, message}]
// (absent in older results: nothing shown).
export function showWarnings(panel, result) {
  const warnings = Array.isArray(result.warnings) ? result.warnings : [];
  const infeasible = result.feasible === false;
  panel.hidden = !warnings.length && !infeasible;
  if (panel.hidden) return;
  panel.dataset.feasible = String(result.feasible ?? '');
  panel.replaceChildren(
    h('strong', { class: 'warn-title' }, infeasible
      ? '⚠ No design meets the reliability target: this result is not a feasible solution.'
      : `⚠ ${warnings.length === 1 ? 'A warning' : `${warnings.length} warnings`} about this result`),
    warnings.length ? h('ul', { class: 'warn-list' }, warnings.map((w) => h('li', { 'data-code': w.code ?? '' },
      w.code ? [h('code', null, w.code), ': '] : null, w.message ?? ''))) : null);
}

// ---- sections -----------------------------------------------------------------------

// The Pareto front (with the reliability panel), beside it the designs and the convergence.
function frontSection(ctx) {
  const { job, result, spec, suspension, D } = ctx;
  const pPlot = h('div', { class: 'plot plot-main', 'data-testid': 'pareto-plot' });
  const F = ctx.front;
  F.el = pPlot;
  // A click on a front point (or on A, B, the reference) shows its time histories.
  const keyOf = Object.fromEntries(Object.entries(NAMES).map(([k, v]) => [v, k]));
  const onDrawn = (gd) => gd.on('plotly_click', (ev) => {
    const p = ev?.points?.[0];
    if (!p || !F.onPick) return;
    if (Number.isInteger(p.customdata)) F.onPick(p.customdata);
    else if (keyOf[p.data?.name]) F.onPick(keyOf[p.data.name]);
  });
  F.redraw = () => ctx.draw(pPlot, (narrow) => paretoFigure(result, { yMode: F.yMode, narrow, highlight: F.highlight, evaluated: F.evaluated }),
    `qcar-${job.id}-pareto`, suspension ? onDrawn : undefined);
  // The job's own objectives (robust.objectives): the axes are theirs, and
  // the variance/σ switch (a_w's) has no meaning.
  const objs = objectivesOf(result);
  const toggle = suspension && !objs.custom ? h('div', { class: 'seg', role: 'group', 'aria-label': 'vertical axis' },
    [['var', 'variance'], ['std', 'σ']].map(([m, l]) => h('button', {
      type: 'button', class: m === F.yMode ? 'on' : '', 'data-ymode': m, 'aria-pressed': String(m === F.yMode),
      onclick: (ev) => {
        F.yMode = m;
        for (const b of ev.currentTarget.parentNode.children) {
          b.classList.toggle('on', b.dataset.ymode === m);
          b.setAttribute('aria-pressed', String(b.dataset.ymode === m));
        }
        F.redraw();
      },
    }, l))) : null;
  const ind = result.indicators ?? {};
  const indicators = dl([
    ['front size', String(ind.front_size ?? DASH)],
    [suspension ? 'hypervolume (own scale)' : 'hypervolume', h('span', { 'data-testid': 'hypervolume' }, fixed(ind.hypervolume, 4))],
    ['reference point', Array.isArray(ind.hypervolume_reference) ? `(${ind.hypervolume_reference.map((v) => num(v)).join(', ')})` : DASH],
    'igd' in ind ? ['IGD', h('span', { 'data-testid': 'igd' }, fixed(ind.igd, 4))] : null,
  ], { class: 'meta inline', 'data-testid': 'indicators' });
  const rel = percent(spec.reliability, 0);
  const items = [h('section', { class: 'card span-7' },
    h('div', { class: 'card-head' }, h('h3', null, suspension ? 'Robust Pareto front' : `Front of ${spec.problem}`), toggle),
    pPlot,
    h('p', { class: 'caption' }, suspension
      ? [objs.custom ? h('span', { 'data-testid': 'objectives-caption' }, `Above: the job's two objectives, f1 = ${objs.list[0].text}${objs.list[0].unit ? ` (${objs.list[0].unit})` : ''} and `,
        `f2 = ${objs.list[1].text}${objs.list[1].unit ? ` (${objs.list[1].unit})` : ''}, of each design on the final archive, by the job's uq approximation. Below: each design's reliability `)
        : ['Above: the Taylor moments of a', h('sub', null, 'w'), ' of each design on the final archive. Below: each design\'s reliability '],
        `P(ws_max ≤ ${num(spec.ws_crit)} m) against the required ${rel} % (dashed); hollow points miss it. `,
        `A is chosen on the front by the utility (weights ${spec.utility_weights?.join(', ')}). `,
        objs.custom ? 'B, the deterministic optimum, is plotted at its moments: it is no point of the robust front. '
          : ['B, the deterministic optimum, is plotted at its Taylor moments: its lower a', h('sub', null, 'w'),
            ' is bought by breaking the reliability constraint, so it is no point of the robust front. '],
        'Drag to zoom, double-click to reset; hover a point for its design.']
      : ['A benchmark of the optimizer alone: no designs and no Monte Carlo. The dashed line is the true front.']),
    indicators,
    h('p', { class: 'caption', 'data-testid': 'hypervolume-scale' }, suspension
      ? 'Hypervolume (own scale): of the final feasible front with each objective scaled to [0, 1] over that front, against the reference point; the convergence plot uses another scale and shows its curve relative to the last iteration.'
      : 'Hypervolume: of the raw objectives against the reference point, the scale of the convergence plot too.'))];
  ctx.later.push(F.redraw);

  const side = [];
  if (suspension && D) side.push(designsCard(D));
  else if (suspension) {
    side.push(h('section', { class: 'card' }, h('h3', null, 'Designs'),
      h('p', { class: 'muted' }, 'This run produced no designs (no Monte Carlo validation to show).')));
  }
  if (Array.isArray(result.history) && result.history.length) {
    const cPlot = h('div', { class: 'plot plot-small', 'data-testid': 'convergence-plot' });
    side.push(h('section', { class: 'card' },
      h('div', { class: 'card-head' }, h('h3', null, 'Convergence')), cPlot,
      h('p', { class: 'caption' }, suspension
        ? ['Hypervolume of the feasible archive at each MOQPSO iteration, as a share of the last iteration\'s: every iteration on one ',
          'fixed scale (the ranges of the first feasible archive), against (1.1, 1.1). It is not comparable with the ',
          h('em', null, 'hypervolume'), ' under the front, which scales the final front by its own ranges.']
        : 'Hypervolume of the archive per iteration: raw objectives against (1, 1), the scale of the indicator under the front; the dashed line is the true front\'s.')));
    ctx.later.push(() => ctx.drawWhenVisible(cPlot, (narrow) => convergenceFigure(result, { narrow }), `qcar-${job.id}-convergence`));
  }
  if (side.length) items.push(h('div', { class: 'stack span-5' }, side));
  return items;
}

// The front's designs in parallel coordinates; a box dragged over the markers
// keeps the designs inside it, highlighted on the front plot too.
function parcoordsSection(ctx) {
  const { job, result, suspension } = ctx;
  const pareto = result.pareto ?? [];
  if (!suspension || pareto.length < 2) return null;
  const plot = h('div', { class: 'plot plot-parcoords', 'data-testid': 'front-parcoords' });
  const status = h('span', { class: 'muted', 'data-testid': 'parcoords-status', role: 'status' });
  const clear = h('button', { type: 'button', class: 'small secondary', 'data-testid': 'parcoords-clear', disabled: true }, 'Clear the selection');
  const F = ctx.front;
  let picked = null;
  let boxes = null;
  const showStatus = () => {
    status.textContent = picked ? `${picked.length} of ${pareto.length} designs selected, highlighted on the front` :
      `${pareto.length} designs; drag a box over the markers to select some`;
    plot.dataset.selected = picked ? picked.join(',') : '';
    clear.disabled = !picked;
  };
  showStatus();
  const make = (narrow) => parcoordsFigure(result, { narrow, highlight: picked, selections: boxes });
  const filename = `qcar-${job.id}-parcoords`;
  const apply = (sel, keep) => {
    picked = sel;
    boxes = keep;
    showStatus();
    ctx.draw(plot, make, filename);
    F.highlight = sel;
    F.redraw();
  };
  const onDrawn = (gd) => {
    gd.on('plotly_selected', (ev) => {
      if (!ev) return; // a click, no box
      const sel = [...new Set((ev.points ?? []).filter((p) => p.data?.name === 'designs').map((p) => p.customdata[0]))].sort((x, y) => x - y);
      if (picked && sel.join() === picked.join()) return; // our own redraw
      apply(sel, gd.layout.selections ? structuredClone(gd.layout.selections) : null);
    });
    gd.on('plotly_deselect', () => { if (picked) apply(null, null); });
  };
  clear.addEventListener('click', () => apply(null, null));
  ctx.later.push(() => ctx.drawWhenVisible(plot, make, filename, onDrawn));
  return h('section', { class: 'card span-12' },
    h('div', { class: 'card-head' }, h('h3', null, 'The front\'s designs'), clear),
    plot,
    h('p', { class: 'caption' }, 'One line per design on the front, across its four design variables, its Taylor objectives, its mean working space ',
      'and its reliability, each axis scaled to the front\'s range. A is the dark line, infeasible designs dotted grey. ',
      'Drag a box over markers to select those designs (shift-drag adds a box, double-click clears): they stay bright on the front plot. ',
      'Hover a marker for its design.'),
    h('p', { class: 'caption' }, status));
}

// The histograms of a_w and ws_max for the three designs, and of every other
// output the job constrains (constraints.js), each with its constraints' max.
function histogramSections(ctx) {
  const { job, spec, suspension, D, result } = ctx;
  if (!suspension || !D) return null;
  const cons = constraintList(result);
  const limitsOf = (output) => cons.map((c, i) => [c, i]).filter(([c]) => c.output === output)
    .map(([c, i]) => ({ x: c.max, text: `${cons.length > 1 ? `#${i + 1}: ` : ''}max ${num(c.max)}${OUTPUTS[output]?.unit ? ` ${OUTPUTS[output].unit}` : ''}` }));
  const hAw = h('div', { class: 'plot', 'data-testid': 'hist-aw' });
  const hWs = h('div', { class: 'plot', 'data-testid': 'hist-ws' });
  const n = D.reference?.monte_carlo?.samples;
  const awLimits = cons.length ? limitsOf('aw') : null;
  const wsLimits = cons.length ? limitsOf('ws_max') : null;
  ctx.later.push(() => ctx.drawWhenVisible(hAw, (narrow) => histogramFigure(D, 'aw', { narrow, limits: awLimits }), `qcar-${job.id}-hist-aw`));
  ctx.later.push(() => ctx.drawWhenVisible(hWs, (narrow) => histogramFigure(D, 'ws', { wsCrit: spec.ws_crit, narrow, limits: wsLimits }), `qcar-${job.id}-hist-ws`));
  const limitCaption = (list) => (list.length ? `The dashed line${list.length > 1 ? 's are the constraints' : ' is the constraint\'s'} max: samples right of it fail.`
    : 'The job does not constrain this output.');
  const items = [
    h('section', { class: 'card span-6' },
      h('div', { class: 'card-head' }, h('h3', null, 'Monte Carlo: a', h('sub', null, 'w'))), hAw,
      h('p', { class: 'caption' }, `${n ?? '?'} ${spec.monte_carlo?.sampling ?? ''} samples per design, on shared bins.`,
        awLimits?.length ? ` ${limitCaption(awLimits)}` : '')),
    h('section', { class: 'card span-6' },
      h('div', { class: 'card-head' }, h('h3', null, 'Monte Carlo: working space')), hWs,
      h('p', { class: 'caption' }, wsLimits ? limitCaption(wsLimits) : `The dashed line is ws_crit = ${num(spec.ws_crit)} m: samples right of it fail.`)),
  ];
  const others = [...new Set(cons.map((c) => c.output))].filter((o) => o !== 'aw' && o !== 'ws_max');
  for (const o of others) {
    const el = h('div', { class: 'plot', 'data-testid': `hist-${o}` });
    const lim = limitsOf(o);
    const has = ['reference', 'deterministic', 'robust'].some((k) => Array.isArray(D[k]?.histograms?.[o]?.counts));
    if (has) ctx.later.push(() => ctx.drawWhenVisible(el, (narrow) => histogramFigure(D, o, { narrow, limits: lim }), `qcar-${job.id}-hist-${o}`));
    else el.append(h('p', { class: 'muted plot-message' }, 'The result has no Monte Carlo histogram of this output.'));
    items.push(h('section', { class: 'card span-6', 'data-hist': o },
      h('div', { class: 'card-head' }, h('h3', null, `Monte Carlo: ${OUTPUTS[o]?.text ?? o}`)), el,
      h('p', { class: 'caption' }, `${o}: ${OUTPUTS[o]?.what ?? o}. ${limitCaption(lim)}`)));
  }
  return items;
}

// One design against the job's settings (POST /api/v1/evaluate), beside A, B
// and the reference; the design is drawn on the front as E.
function evaluateSection(ctx) {
  const { result, spec, suspension, D } = ctx;
  if (!suspension || !D) return null;
  const steps = Math.max(1, Math.round((spec.road?.duration ?? 5) / (spec.model?.dt ?? 0.001)));
  const maxMc = (taylor) => Math.max(0, Math.min(EVAL_MAX_MC, Math.floor(EVAL_MAX_WORK / steps) - 1 - (taylor ? 15 : 0)));
  const inputs = {};
  const errs = {};
  const errBox = (key) => (errs[key] = h('div', { class: 'field-error', 'data-error-for': `/${key}`, role: 'alert', hidden: true }));
  const fields = VARS.map(([k, u]) => {
    inputs[k] = h('input', { id: `ev-${k}`, type: 'text', inputmode: 'decimal', autocomplete: 'off', 'data-testid': `evaluate-${k}` });
    return h('div', { class: 'field' }, h('label', { for: `ev-${k}` }, k, h('span', { class: 'unit' }, ` (${u})`)), inputs[k], errBox(`design/${k}`));
  });
  const taylor = h('input', { id: 'ev-taylor', type: 'checkbox', checked: true, 'data-testid': 'evaluate-taylor' });
  const mc = h('input', { id: 'ev-mc', type: 'text', inputmode: 'numeric', autocomplete: 'off', 'data-testid': 'evaluate-mc' });
  const mcHint = h('div', { class: 'hint' });
  const setMcHint = () => { mcHint.textContent = `0 to ${maxMc(taylor.checked)} here (this job's road: ${steps.toLocaleString('en-US')} time steps)`; };
  taylor.addEventListener('change', setMcHint);
  setMcHint();
  mc.value = String(Math.min(spec.monte_carlo?.samples ?? 500, maxMc(true)));
  // In full precision: the same design gives the same numbers as the job's.
  const fill = (key) => { for (const [k] of VARS) inputs[k].value = isNum(D[key]?.design?.[k]) ? String(D[key].design[k]) : ''; };
  fill('robust');
  const go = h('button', { type: 'submit', class: 'primary', 'data-testid': 'evaluate-button' }, 'Evaluate');
  const status = h('p', { class: 'form-status', role: 'status', 'data-testid': 'evaluate-status' });
  const out = h('div', { class: 'table-wrap', 'data-testid': 'evaluate-output' });
  const form = h('form', { class: 'evaluate-form', novalidate: true },
    h('div', { class: 'eval-grid' }, fields,
      h('div', { class: 'field' }, h('label', { for: 'ev-mc' }, 'Monte Carlo samples'), mc, errBox('mc'), mcHint),
      h('div', { class: 'field check' }, h('label', { for: 'ev-taylor' }, taylor, ' Taylor moments (15 more simulations)'), errBox('taylor'))),
    h('div', { class: 'form-actions' }, go,
      h('span', { class: 'muted start-from' }, 'start from:'),
      [['robust', 'A'], ['deterministic', 'B'], ['reference', 'reference']].map(([k, l]) =>
        h('button', { type: 'button', class: 'small secondary', 'data-fill': k, onclick: () => fill(k) }, l))),
    errBox(''), status);
  out.append(evalTable(result, null));

  form.addEventListener('submit', async (ev) => {
    ev.preventDefault();
    for (const b of Object.values(errs)) { b.hidden = true; b.textContent = ''; }
    for (const c of [...Object.values(inputs), mc]) c.removeAttribute('aria-invalid');
    const design = {};
    for (const [k] of VARS) {
      const t = inputs[k].value.trim();
      design[k] = /^[+-]?(\d+\.?\d*|\.\d+)([eE][+-]?\d+)?$/.test(t) ? Number(t) : t; // the API names what is wrong
    }
    const m = mc.value.trim() === '' ? 0 : /^\d+$/.test(mc.value.trim()) ? Number(mc.value.trim()) : mc.value.trim();
    const req = { job: spec, design, taylor: taylor.checked, mc: m };
    go.disabled = true;
    status.className = 'form-status';
    status.textContent = 'Evaluating…';
    try {
      const e = await api.evaluate(req);
      if (ctx.isStopped()) return;
      out.replaceChildren(evalTable(result, e, m));
      status.className = 'form-status ok';
      status.textContent = `Evaluated: ${1 + (req.taylor ? 15 : 0) + (Number(m) || 0)} simulations. ` +
        (moments(e) ? 'E is drawn on the front plot at its Taylor moments.' : 'Without Taylor moments E is not drawn on the front.');
      ctx.front.evaluated = e;
      ctx.front.redraw();
    } catch (e) {
      status.className = 'form-status bad';
      if (e instanceof ApiError && e.errors.length) {
        for (const er of e.errors) {
          const key = (er.path ?? '').replace(/^\//, '');
          const box = errs[key] ?? errs[''];
          box.hidden = false;
          box.append(h('div', { class: 'error-line', 'data-path': er.path }, errs[key] ? er.message : `${er.path || '(the request)'}: ${er.message}`));
          const ctl = key === 'mc' ? mc : inputs[key.replace(/^design\//, '')];
          ctl?.setAttribute('aria-invalid', 'true');
        }
        status.textContent = 'Not evaluated: see the marked fields.';
      } else if (needsToken(e)) {
        status.textContent = `Not evaluated: ${e.status === 403 ? 'the read token cannot evaluate (a write); use the write token' : 'this qcard needs the API token (New job → Advanced → API token)'}.`;
      } else if (e instanceof ApiError && e.status === 503) {
        status.textContent = 'Not evaluated: another evaluation is running on the server; try again in a second.';
      } else status.textContent = `Not evaluated: ${e.message}`;
    } finally {
      go.disabled = false;
    }
  });
  return h('section', { class: 'card span-12', 'data-testid': 'evaluate-panel' },
    h('div', { class: 'card-head' }, h('h3', null, 'Evaluate a design')),
    h('p', { class: 'caption first' }, 'One design on this job\'s road and settings (POST /api/v1/evaluate, synchronous, small budgets), ',
      'beside the job\'s own designs. The Monte Carlo uses the job\'s sampling and seed: the same design and sample count give the job\'s numbers.'),
    form, out);
}

// The evaluated design E (or an empty column) beside A, B and the reference,
// in three groups: at the mean parameters, Taylor, Monte Carlo.
function evalTable(result, e, mcAsked) {
  const D = result.designs;
  const cols = [['E', 'E', e, 'the design evaluated here'], ['robust', 'A', D.robust], ['deterministic', 'B', D.deterministic],
    ['reference', 'Ref.', D.reference, 'the reference (nominal) design']];
  const target = result.job?.reliability;
  const f4 = (v) => fixed(v, 4);
  const aw = (s) => [s, '(a', h('sub', null, 'w'), ')'];
  const groups = [
    ['At the mean parameters', [
      ['aw', ['a', h('sub', null, 'w'), ' (m/s²)'], (d) => f4(d.aw)],
      ['ws_max', ['ws', h('sub', null, 'max'), ' (m)'], (d) => f4(d.ws_max)],
    ]],
    ['Taylor (first order)', [
      ['taylor.aw_mean', [aw('μ'), ' (m/s²)'], (d) => f4(moments(d)?.aw_mean)],
      ['taylor.aw_std', [aw('σ'), ' (m/s²)'], (d) => f4(moments(d)?.aw_std)],
      ['taylor.ws_mean', 'μ(ws) (m)', (d) => f4(moments(d)?.ws_mean)],
      ['taylor.ws_std', 'σ(ws) (m)', (d) => f4(moments(d)?.ws_std)],
      ['taylor.p_fail', ['P', h('sub', null, 'f'), ' (%)'], (d) => percent(moments(d)?.p_fail, 2)],
      ['verdict', `reliability ≥ ${percent(target, 0)} %`, (d) => (!isNum(moments(d)?.p_fail) || !isNum(target) ? DASH
        : 1 - moments(d).p_fail >= target ? 'meets it' : 'violates it')],
    ]],
    // Road holding and the rest of ISO 2631-1 (docs/ride.md): always in an
    // evaluation; the job's own designs have them with outputs.ride.
    ['Road holding and ISO 2631-1, at the mean parameters', [
      ['dtl', ['dynamic tyre load RMS(F', h('sub', null, 'd'), ')/F', h('sub', null, 's')], (d) => f4(d.dtl)],
      ['dtl_max', ['max |F', h('sub', null, 'd'), '|/F', h('sub', null, 's')], (d) => f4(d.dtl_max)],
      ['liftoff', 'wheel off the road (% of the time)', (d) => percent(d.liftoff, 2)],
      ['vdv', 'VDV (m/s^1.75)', (d) => fixed(d.vdv, 3)],
      ['crest', 'crest factor', (d) => fixed(d.crest, 2)],
      ['mtvv', 'MTVV (m/s²)', (d) => f4(d.mtvv)],
      ['iso2631.comfort', ['comfort (Annex C) for a', h('sub', null, 'w')], (d) => (d.iso2631 ? d.iso2631.comfort.join(' / ') || DASH : DASH)],
      ['iso2631.health', 'health caution zone (Annex B, 8 h)', (d) => (d.iso2631?.health?.reading
        ? `${d.iso2631.health.reading} ${fixed(d.iso2631.health.zone[0], 2)}–${fixed(d.iso2631.health.zone[1], 2)}` : DASH)],
    ]],
    ['Monte Carlo', [
      ['monte_carlo.samples', 'samples', (d) => (d.monte_carlo ? d.monte_carlo.samples.toLocaleString('en-US') : DASH)],
      ['monte_carlo.aw_mean', [aw('μ'), ' (m/s²)'], (d) => f4(d.monte_carlo?.aw_mean)],
      ['monte_carlo.aw_std', [aw('σ'), ' (m/s²)'], (d) => f4(d.monte_carlo?.aw_std)],
      ['monte_carlo.ws_mean', 'μ(ws) (m)', (d) => f4(d.monte_carlo?.ws_mean)],
      ['monte_carlo.ws_std', 'σ(ws) (m)', (d) => f4(d.monte_carlo?.ws_std)],
      ['monte_carlo.p_fail', ['P', h('sub', null, 'f'), ' (%)'], (d) => percent(d.monte_carlo?.p_fail, 2)],
      ['monte_carlo.p_fail_ci', '95 % interval', (d) => (d.monte_carlo?.p_fail_ci
        ? `${percent(d.monte_carlo.p_fail_ci[0], 1)}–${percent(d.monte_carlo.p_fail_ci[1], 1)}` : DASH)],
    ]],
  ];
  return h('table', { class: 'data eval', 'data-testid': 'evaluate-result', 'data-evaluated': e ? 'true' : 'false', 'data-mc': String(mcAsked ?? '') },
    h('thead', null, h('tr', null, h('th', { class: 'corner', scope: 'col' }, h('span', { class: 'sr-only' }, 'value')),
      cols.map(([k, l, , t]) => h('th', { scope: 'col', class: `col-${k}`, title: t }, k === 'E' ? null : h('span', { class: `swatch sw-${k}` }), l)))),
    groups.map(([name, rows]) => h('tbody', null,
      h('tr', { class: 'group-row' }, h('th', { scope: 'rowgroup', colspan: cols.length + 1 }, name)),
      rows.map(([key, label, f]) => h('tr', { 'data-stat': key }, h('th', { scope: 'row' }, label),
        cols.map(([k, , d]) => h('td', { 'data-design': k }, d ? f(d) : k === 'E' ? '·' : DASH)))))),
    h('caption', null, e ? `E: css ${num(e.design?.css)}, kss ${num(e.design?.kss)}, cs1 ${num(e.design?.cs1)}, ks1 ${num(e.design?.ks1)}; A, B and Ref. as the job computed them.`
      : 'E: fill in a design and press Evaluate. A, B and Ref.: as the job computed them.'));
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
    // With outputs.ride (docs/ride.md): what the comfort cost the road holding.
    ...(D.robust?.iso2631 ? [
      [['dynamic tyre load RMS(F', h('sub', null, 'd'), ')/F', h('sub', null, 's')], (d) => fixed(d.dtl, 4), 'dtl'],
      ['wheel off the road (% of the time)', (d) => percent(d.liftoff, 2), 'liftoff'],
      [['peak tyre load max|F', h('sub', null, 'd'), '|/F', h('sub', null, 's')], (d) => fixed(d.dtl_max, 4), 'dtl_max'],
      ['VDV (m/s^1.75)', (d) => fixed(d.vdv, 3), 'vdv'],
      ['MTVV (m/s²)', (d) => fixed(d.mtvv, 4), 'mtvv'],
      ['crest factor', (d) => fixed(d.crest, 2), 'crest'],
      [['comfort (ISO 2631-1 C) for a', h('sub', null, 'w')], (d) => d.iso2631?.comfort?.join(' / ') || DASH, 'comfort'],
      [`health (ISO 2631-1 B, ${num(D.robust.iso2631.health?.exposure_hours ?? 8)} h)`, healthText, 'health'],
    ] : []),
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

// The Annex B reading of a design: "within 0.43–0.86 m/s²".
const healthText = (d) => (d.iso2631?.health?.reading
  ? `${d.iso2631.health.reading} ${fixed(d.iso2631.health.zone[0], 2)}–${fixed(d.iso2631.health.zone[1], 2)} m/s²` : DASH);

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
    // The newer fields, each only when the job has it (older jobs' cards unchanged).
    spec.preset ? ['preset', h('span', { 'data-testid': 'settings-preset' }, spec.preset)] : null,
    Array.isArray(spec.constraints) ? ['constraints', h('span', { 'data-testid': 'settings-constraints' },
      spec.constraints.map((c) => `${constraintLabel(c)} at ${num(c.reliability)}`).join('; '))] : null,
    Array.isArray(spec.robust?.objectives) ? ['objectives', h('span', { 'data-testid': 'settings-objectives' },
      spec.robust.objectives.map((o) => `${o.stat} of ${o.output}`).join(', '))] : null,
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
    ['compute time', h('span', { 'data-testid': 'cost-run-time' }, duration(job?.run_seconds))],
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


// joblist.js - the job list: newest first (the API's order), a page at a time
// following the API's next_cursor, live status and progress, a link to each
// job's view, cancel and delete, and a selection of jobs to compare.
import { api, needsToken, TERMINAL } from './api.js';
import { h } from './dom.js';
import { DASH, duration, fixed, isNum, localTime, percent, phaseLabel, shortId } from './format.js';
import { tokenMessage, tokenPrompt } from './token.js';

const STATUSES = ['', 'queued', 'running', 'succeeded', 'failed', 'cancelled'];
export const PAGE = 50;
const MAX_COMPARE = 12;

export function progressBar(job, testid = 'job-progress') {
  const bar = h('div', { class: 'bar' });
  const el = h('div', { class: 'progress', role: 'progressbar', 'aria-valuemin': '0', 'aria-valuemax': '100', 'data-testid': testid }, bar);
  setProgress(el, job);
  return el;
}
export function setProgress(el, job) {
  const f = Math.max(0, Math.min(1, job.progress?.fraction ?? 0));
  const pct = job.status === 'succeeded' ? 100 : f * 100;
  el.firstChild.style.width = `${pct.toFixed(1)}%`;
  el.setAttribute('aria-valuenow', pct.toFixed(1));
  el.setAttribute('aria-label', `progress ${pct.toFixed(0)} %`);
  el.dataset.status = job.status;
}

export function statusBadge(status) {
  return h('span', { class: `badge status-${status}`, 'data-testid': 'job-status' }, status);
}

// pageSize: jobs per request (1-500, the API's limit); "Show older jobs" asks
// for one more page, from the next_cursor of the last one. onMessage also
// hears what an action (cancel, delete) answered.
export function mountJobList(container, { onMessage, pageSize = PAGE } = {}) {
  const list = h('div', { class: 'job-list', 'data-testid': 'job-list', 'aria-live': 'polite' });
  const empty = h('p', { class: 'muted empty', hidden: true }, 'No jobs yet. Submit one with the form.');
  const note = h('p', { class: 'list-status', role: 'status' }); // the list's own state (cleared by the next refresh)
  const message = h('p', { class: 'list-status', role: 'status', 'data-testid': 'list-message' }); // what an action answered
  let messageTimer = null;
  const say = (text) => {
    message.textContent = text;
    clearTimeout(messageTimer);
    messageTimer = setTimeout(() => { message.textContent = ''; }, 15000);
    onMessage?.(text);
  };
  const tokenBox = h('div', { class: 'token-box', hidden: true });
  const more = h('button', { type: 'button', class: 'secondary', hidden: true, 'data-testid': 'list-more' }, 'Show older jobs');
  const count = h('span', { class: 'muted list-count', 'data-testid': 'list-count' });
  const filter = h('select', { 'aria-label': 'show jobs with status' },
    STATUSES.map((s) => h('option', { value: s }, s || 'all statuses')));
  const compare = h('button', { type: 'button', class: 'small', 'data-testid': 'compare-button', disabled: true,
    title: 'tick two or more succeeded jobs' }, 'Compare');
  container.append(
    h('div', { class: 'card-head' }, h('h2', null, 'Jobs'), h('div', { class: 'list-tools' }, compare, filter)),
    note, message, tokenBox, list, empty, h('div', { class: 'list-foot' }, more, count));

  const items = new Map(); // id -> { el, update }
  const selected = new Set();
  let pages = 1;
  let timer = null;
  let stopped = false;
  let inflight = null;
  let again = false;

  // The first `pages` pages, each from the cursor the one before it returned.
  async function fetchPages() {
    const jobs = [];
    let cursor;
    for (let i = 0; i < pages; i++) {
      const page = await api.listJobs({ limit: pageSize, status: filter.value, cursor });
      jobs.push(...page.items);
      cursor = page.next_cursor;
      if (!cursor) break;
    }
    return { jobs, more: Boolean(cursor) };
  }

  async function refresh() {
    if (inflight) { again = true; return inflight; }
    clearTimeout(timer);
    let blocked = false;
    inflight = (async () => {
      let active = false;
      try {
        const { jobs, more: older } = await fetchPages();
        render(jobs);
        more.hidden = !older;
        count.textContent = jobs.length ? `${jobs.length} job${jobs.length === 1 ? '' : 's'} shown${older ? ', older ones below' : ''}` : '';
        active = jobs.some((j) => !TERMINAL.has(j.status));
        note.textContent = '';
        tokenBox.hidden = true;
      } catch (e) {
        if (needsToken(e)) {
          blocked = true; // no polling until a token is given
          note.textContent = '';
          if (tokenBox.hidden) {
            tokenBox.replaceChildren(tokenPrompt(tokenMessage(e))); // setToken's event refreshes
            tokenBox.hidden = false;
          } else tokenBox.querySelector('.token-message').textContent = tokenMessage(e);
        } else note.textContent = `Cannot list the jobs: ${e.message}`;
      }
      return active;
    })();
    const active = await inflight;
    inflight = null;
    if (stopped) return;
    if (again) { again = false; refresh(); return; }
    if (blocked) return;
    timer = setTimeout(refresh, active ? 1000 : document.hidden ? 10000 : 3000);
  }

  function render(jobs) {
    const seen = new Set();
    const order = [];
    for (const job of jobs) {
      seen.add(job.id);
      let it = items.get(job.id);
      if (!it) { it = makeItem(job); items.set(job.id, it); }
      it.update(job);
      order.push(it.el);
    }
    for (const [id, it] of items) if (!seen.has(id)) { it.el.remove(); items.delete(id); selected.delete(id); }
    // Reorder only when needed (moving a node would blur its focused button).
    const now = [...list.children];
    if (now.length !== order.length || now.some((el, i) => el !== order[i])) list.replaceChildren(...order);
    empty.hidden = jobs.length > 0;
    updateCompare();
  }

  function updateCompare() {
    compare.disabled = selected.size < 2;
    compare.textContent = selected.size ? `Compare (${selected.size})` : 'Compare';
  }
  compare.addEventListener('click', () => {
    const ids = [...items.keys()].filter((id) => selected.has(id)); // the list's order, newest first
    if (ids.length >= 2) location.hash = `#/compare?ids=${ids.join(',')}`;
  });

  function makeItem(job) {
    const pick = h('input', { type: 'checkbox', class: 'job-select', 'data-testid': 'job-select' });
    const link = h('a', { class: 'job-name', href: `#/jobs/${job.id}`, 'data-testid': 'job-link' });
    const sid = h('code', { class: 'job-id', 'data-testid': 'job-short-id', title: job.id }, `#${shortId(job.id)}`);
    const badge = statusBadge(job.status);
    const created = h('time', { class: 'job-created', 'data-testid': 'job-created' });
    const phase = h('span', { class: 'job-phase', 'data-testid': 'job-phase' });
    const bar = progressBar(job);
    const pct = h('span', { class: 'pct', 'data-testid': 'job-percent' });
    const cancel = h('button', { type: 'button', class: 'small secondary', 'data-action': 'cancel' }, 'Cancel');
    const del = h('button', { type: 'button', class: 'small danger', 'data-action': 'delete' }, 'Delete');
    // The outcome of a succeeded suspension job (the resource's "outcome":
    // Monte Carlo P_f of A, mean a_w of A and B), and the run time.
    const cell = (testid, label, title) => {
      const v = h('span', { class: 'val', 'data-testid': testid }, DASH);
      return [h('div', { class: 'oc', title }, h('span', { class: 'lab' }, label), v), v];
    };
    const [pfBox, pfA] = cell('job-pf-a', ['P', h('sub', null, 'f'), '(A)'], 'failure probability of A, Monte Carlo (%)');
    const [awABox, awA] = cell('job-aw-a', ['μ(a', h('sub', null, 'w'), ') A'], 'mean weighted RMS seat acceleration of A, Monte Carlo (m/s²)');
    const [awBBox, awB] = cell('job-aw-b', ['μ(a', h('sub', null, 'w'), ') B'], 'mean weighted RMS seat acceleration of B, Monte Carlo (m/s²)');
    const [runBox, runT] = cell('job-run-time', 'run time', 'compute time of the job');
    const outcome = h('div', { class: 'job-outcome', 'data-testid': 'job-outcome' }, pfBox, awABox, awBBox, runBox);
    const el = h('article', { class: 'job', 'data-testid': 'job-row', 'data-id': job.id },
      h('div', { class: 'job-line' }, pick, h('span', { class: 'job-label' }, link, sid), badge,
        h('div', { class: 'job-actions' }, cancel, del)),
      h('div', { class: 'job-meta' }, created, ' · ', phase),
      h('div', { class: 'job-progress-line' }, bar, pct),
      outcome);
    let current = job;
    let armed = null;
    pick.addEventListener('change', () => {
      if (pick.checked && selected.size >= MAX_COMPARE) {
        pick.checked = false;
        say(`At most ${MAX_COMPARE} jobs can be compared at once.`);
        return;
      }
      if (pick.checked) selected.add(current.id); else selected.delete(current.id);
      updateCompare();
    });
    cancel.addEventListener('click', async () => {
      cancel.disabled = true;
      try { await api.cancel(current.id); } catch (e) { say(`Cancel ${current.name || `#${shortId(current.id)}`}: ${e.message}`); }
      refresh();
    });
    del.addEventListener('click', async () => {
      if (!armed) { // first click arms, a second within 4 s deletes
        del.textContent = 'Really delete?';
        del.classList.add('armed');
        armed = setTimeout(() => { armed = null; del.textContent = 'Delete'; del.classList.remove('armed'); }, 4000);
        return;
      }
      clearTimeout(armed);
      armed = null;
      del.disabled = true;
      try { await api.remove(current.id); } catch (e) { say(`Delete ${current.name || `#${shortId(current.id)}`}: ${e.message}`); }
      refresh();
    });
    function update(j) {
      current = j;
      el.dataset.status = j.status;
      const name = j.name || 'unnamed job';
      link.textContent = name;
      link.classList.toggle('unnamed', !j.name);
      link.title = `open job ${j.id}`;
      pick.setAttribute('aria-label', `compare ${name} #${shortId(j.id)}`);
      pick.disabled = j.status !== 'succeeded';
      if (pick.disabled && pick.checked) { pick.checked = false; selected.delete(j.id); }
      badge.className = `badge status-${j.status}`;
      badge.textContent = j.status === 'running' && j.cancel_requested ? 'cancelling' : j.status;
      created.textContent = localTime(j.created_at);
      created.dateTime = j.created_at;
      created.title = `created ${j.created_at} (UTC)`;
      phase.textContent = j.status === 'running' || j.status === 'queued' ? phaseLabel(j)
        : j.status === 'failed' ? (j.error ? `${j.error.code}: ${j.error.message}` : 'failed')
          : j.status === 'succeeded' ? `${j.progress.simulations.toLocaleString('en-US')} ${j.progress.simulations === 1 ? 'simulation' : 'simulations'}` : j.status;
      phase.title = phase.textContent;
      setProgress(bar, j);
      const oc = j.outcome && typeof j.outcome === 'object' ? j.outcome : null;
      pfA.textContent = oc && isNum(oc.p_fail_a) ? `${percent(oc.p_fail_a, 2)} %` : DASH;
      awA.textContent = oc && isNum(oc.aw_mean_a) ? `${fixed(oc.aw_mean_a, 4)} m/s²` : DASH;
      awB.textContent = oc && isNum(oc.aw_mean_b) ? `${fixed(oc.aw_mean_b, 4)} m/s²` : DASH;
      runT.textContent = isNum(j.run_seconds) && (j.run_seconds > 0 || TERMINAL.has(j.status)) ? duration(j.run_seconds) : DASH;
      outcome.dataset.outcome = oc ? 'yes' : 'no';
      pct.textContent = j.status === 'succeeded' ? '100 %' : `${((j.progress?.fraction ?? 0) * 100).toFixed(0)} %`;
      cancel.disabled = TERMINAL.has(j.status) || j.cancel_requested;
      del.disabled = !TERMINAL.has(j.status);
    }
    return { el, update };
  }

  // A token given here or in the form's field: list again if it was refused.
  const onToken = () => { if (!tokenBox.hidden) refresh(); };
  window.addEventListener('qcar-token', onToken);
  filter.addEventListener('change', () => { pages = 1; refresh(); });
  more.addEventListener('click', () => { pages += 1; refresh(); });
  refresh();
  return {
    refresh,
    stop() { stopped = true; clearTimeout(timer); clearTimeout(messageTimer); window.removeEventListener('qcar-token', onToken); },
  };
}

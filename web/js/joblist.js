// joblist.js - the job list: newest first (the API's order), live status and
// progress, a link to each job's view, cancel and delete.
import { api, TERMINAL } from './api.js';
import { h } from './dom.js';
import { localTime, phaseLabel } from './format.js';

const STATUSES = ['', 'queued', 'running', 'succeeded', 'failed', 'cancelled'];
const PAGE = 50;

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

export function mountJobList(container, { onMessage } = {}) {
  const list = h('div', { class: 'job-list', 'data-testid': 'job-list', 'aria-live': 'polite' });
  const empty = h('p', { class: 'muted empty', hidden: true }, 'No jobs yet. Submit one with the form.');
  const note = h('p', { class: 'list-status', role: 'status' });
  const more = h('button', { type: 'button', class: 'secondary', hidden: true }, 'Show older jobs');
  const filter = h('select', { 'aria-label': 'show jobs with status' },
    STATUSES.map((s) => h('option', { value: s }, s || 'all statuses')));
  container.append(
    h('div', { class: 'card-head' }, h('h2', null, 'Jobs'), filter),
    note, list, empty, more);

  const items = new Map(); // id -> { el, update }
  let limit = PAGE;
  let timer = null;
  let stopped = false;
  let inflight = null;
  let again = false;

  async function refresh() {
    if (inflight) { again = true; return inflight; }
    clearTimeout(timer);
    inflight = (async () => {
      let active = false;
      try {
        const page = await api.listJobs({ limit, status: filter.value });
        render(page.items);
        more.hidden = !page.next_cursor || limit >= 500;
        active = page.items.some((j) => !TERMINAL.has(j.status));
        note.textContent = '';
      } catch (e) {
        note.textContent = `Cannot list the jobs: ${e.message}`;
      }
      return active;
    })();
    const active = await inflight;
    inflight = null;
    if (stopped) return;
    if (again) { again = false; refresh(); return; }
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
    for (const [id, it] of items) if (!seen.has(id)) { it.el.remove(); items.delete(id); }
    // Reorder only when needed (moving a node would blur its focused button).
    const now = [...list.children];
    if (now.length !== order.length || now.some((el, i) => el !== order[i])) list.replaceChildren(...order);
    empty.hidden = jobs.length > 0;
  }

  function makeItem(job) {
    const link = h('a', { class: 'job-name', href: `#/jobs/${job.id}`, 'data-testid': 'job-link' });
    const badge = statusBadge(job.status);
    const created = h('time', { class: 'job-created', 'data-testid': 'job-created' });
    const phase = h('span', { class: 'job-phase', 'data-testid': 'job-phase' });
    const bar = progressBar(job);
    const pct = h('span', { class: 'pct', 'data-testid': 'job-percent' });
    const cancel = h('button', { type: 'button', class: 'small secondary', 'data-action': 'cancel' }, 'Cancel');
    const del = h('button', { type: 'button', class: 'small danger', 'data-action': 'delete' }, 'Delete');
    const el = h('article', { class: 'job', 'data-testid': 'job-item', 'data-id': job.id },
      h('div', { class: 'job-line' }, link, badge, h('div', { class: 'job-actions' }, cancel, del)),
      h('div', { class: 'job-meta' }, created, ' · ', h('code', { class: 'job-id', title: job.id }, job.id.slice(0, 8)), ' · ', phase),
      h('div', { class: 'job-progress-line' }, bar, pct));
    let current = job;
    let armed = null;
    cancel.addEventListener('click', async () => {
      cancel.disabled = true;
      try { await api.cancel(current.id); } catch (e) { onMessage?.(`Cancel ${current.name || current.id}: ${e.message}`); }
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
      try { await api.remove(current.id); } catch (e) { onMessage?.(`Delete ${current.name || current.id}: ${e.message}`); }
      refresh();
    });
    function update(j) {
      current = j;
      el.dataset.status = j.status;
      link.textContent = j.name || '(unnamed job)';
      link.title = `open job ${j.id}`;
      badge.className = `badge status-${j.status}`;
      badge.textContent = j.status === 'running' && j.cancel_requested ? 'cancelling' : j.status;
      created.textContent = localTime(j.created_at);
      created.dateTime = j.created_at;
      created.title = `created ${j.created_at} (UTC)`;
      phase.textContent = j.status === 'running' || j.status === 'queued' ? phaseLabel(j)
        : j.status === 'failed' ? (j.error ? `${j.error.code}: ${j.error.message}` : 'failed')
          : j.status === 'succeeded' ? `${j.progress.simulations.toLocaleString('en-US')} simulations` : j.status;
      phase.title = phase.textContent;
      setProgress(bar, j);
      pct.textContent = j.status === 'succeeded' ? '100 %' : `${((j.progress?.fraction ?? 0) * 100).toFixed(0)} %`;
      cancel.disabled = TERMINAL.has(j.status) || j.cancel_requested;
      del.disabled = !TERMINAL.has(j.status);
    }
    return { el, update };
  }

  filter.addEventListener('change', () => { limit = PAGE; refresh(); });
  more.addEventListener('click', () => { limit = Math.min(500, limit + PAGE); refresh(); });
  refresh();
  return {
    refresh,
    stop() { stopped = true; clearTimeout(timer); },
  };
}

// home.js - the start page (#/): the job list beside the submit form.
import { h } from './dom.js';
import { mountJobList } from './joblist.js';
import { mountSubmitForm } from './form.js';

export function renderHome(main) {
  const listCard = h('section', { class: 'card jobs-card', 'aria-label': 'jobs' });
  const formCard = h('section', { class: 'card form-card', 'aria-label': 'submit a job' },
    h('div', { class: 'card-head' }, h('h2', null, 'New job')),
    h('p', { class: 'muted' }, 'The defaults are the paper\'s case; an empty advanced editor submits them as they are.'));
  main.append(h('div', { class: 'home' }, listCard, formCard));
  const msg = (text) => { const n = listCard.querySelector('.list-status'); if (n) n.textContent = text; };
  const jobs = mountJobList(listCard, { onMessage: msg });
  mountSubmitForm(formCard, { onSubmitted: () => jobs.refresh() });
  document.title = 'qcar — jobs';
  return () => jobs.stop();
}

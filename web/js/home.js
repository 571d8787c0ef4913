// home.js - the start page (#/): the job list beside the submit form.
// #/?limit=N lists N jobs a page (1-500); #/?clone=ID fills the form with job
// ID's settings (the Clone button of a job's view).
import { h } from './dom.js';
import { mountJobList, PAGE } from './joblist.js';
import { mountSubmitForm } from './form.js';

export function renderHome(main, params = new URLSearchParams()) {
  const listCard = h('section', { class: 'card jobs-card', 'aria-label': 'jobs' });
  const formCard = h('section', { class: 'card form-card', 'aria-label': 'submit a job' },
    h('div', { class: 'card-head' }, h('h2', null, 'New job')),
    h('p', { class: 'muted' }, 'The fields\' defaults are the paper\'s numbers; an empty advanced editor submits them as they are ',
      '(with the setup chosen at the top, when this qcard offers one).'));
  main.append(h('div', { class: 'home' }, listCard, formCard));
  const limit = Number(params.get('limit'));
  const pageSize = Number.isInteger(limit) && limit >= 1 && limit <= 500 ? limit : PAGE;
  const jobs = mountJobList(listCard, { pageSize });
  const clone = params.get('clone');
  mountSubmitForm(formCard, {
    onSubmitted: () => {
      jobs.refresh();
      // The form keeps what was sent; a reload should not fill it in again.
      if (clone) {
        const rest = new URLSearchParams(params);
        rest.delete('clone');
        history.replaceState(null, '', `#/${rest.size ? `?${rest}` : ''}`);
      }
    },
    cloneOf: /^[0-9a-f]{32}$/.test(clone ?? '') ? clone : null,
  });
  document.title = 'qcar — jobs';
  return () => jobs.stop();
}

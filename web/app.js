// app.js - the result page of qcard: a hash router over two views, the job
// list with the submit form (#/) and one job (#/jobs/{id}). Plain modules,
// Plotly.js from web/node_modules (loaded by index.html), the API only.
import { h } from './js/dom.js';
import { renderHome } from './js/home.js';
import { renderJob } from './js/jobview.js';

const main = document.getElementById('app');
let teardown = null;

function route() {
  if (teardown) {
    try { teardown(); } catch (e) { console.warn('qcar: teardown', e); }
    teardown = null;
  }
  main.replaceChildren();
  const path = location.hash.replace(/^#/, '') || '/';
  const m = /^\/jobs\/([0-9a-f]{32})\/?$/.exec(path);
  if (path === '/') teardown = renderHome(main);
  else if (m) teardown = renderJob(main, m[1]);
  else {
    main.append(h('section', { class: 'card' }, h('h2', null, 'No such page'),
      h('p', null, 'Nothing lives at ', h('code', null, path), '. ', h('a', { href: '#/' }, 'Back to the jobs'), '.')));
  }
  window.scrollTo(0, 0);
}

window.addEventListener('hashchange', route);
route();

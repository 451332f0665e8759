// @ts-check
import { appState } from './app-state.js';
import { filePage } from './pages/file.js';
import { jobPage } from './pages/job.js';
import { jobsPage } from './pages/jobs.js';
import { playPage } from './pages/play.js';
import { $, el, fill } from './util/dom.js';
import { pageHead } from './views/widgets.js';

/** Renders the page for the current hash route. */
export function route() {
  if (appState.page) {
    try {
      appState.page.dispose();
    } catch (err) {
      console.warn('dispose failed', err);
    }
    appState.page = null;
  }
  const app = $('#app');
  fill(app);
  const hash = location.hash.replace(/^#/, '').split('?')[0] || '/jobs';
  const parts = hash
    .split('/')
    .filter(Boolean)
    .map((p) => {
      try {
        return decodeURIComponent(p);
      } catch {
        return p;
      }
    });
  for (const a of document.querySelectorAll('a[data-nav]'))
    a.classList.toggle('active', a.getAttribute('data-nav') === (parts[0] || 'jobs'));
  if (parts[0] === 'jobs' && parts.length === 1) appState.page = jobsPage(app);
  else if (parts[0] === 'jobs' && parts.length === 2) appState.page = jobPage(app, parts[1]);
  else if (parts[0] === 'jobs' && parts.length === 3 && parts[2] === 'play')
    appState.page = playPage(app, parts[1], null);
  else if (parts[0] === 'jobs' && parts.length === 5 && parts[2] === 'schedules' && parts[4] === 'play')
    appState.page = playPage(app, parts[1], parts[3]);
  else if (parts[0] === 'file') appState.page = filePage(app);
  else {
    app.append(
      el(
        'div',
        { class: 'page' },
        pageHead('Not found'),
        el('p', null, 'No such page. ', el('a', { href: '#/jobs' }, 'Go to the jobs.')),
      ),
    );
    appState.page = { dispose() {} };
  }
  document.title = `weldpath · ${parts[0] || 'jobs'}`;
}

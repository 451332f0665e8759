// @ts-check
import { appState } from './app-state.js';
import { filePage } from './pages/file.js';
import { jobPage } from './pages/job.js';
import { jobsPage } from './pages/jobs.js';
import { playPage } from './pages/play.js';
import { comparePage } from './pages/compare.js';
import { sheetPage } from './pages/sheet.js';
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
  // The self-contained file has no server: file mode only.
  if (appState.standalone && !/^#\/file(\/|$)/.test(location.hash)) history.replaceState(null, '', '#/file');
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
  const page = pageFor(app, parts);
  if (page) appState.page = page;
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

/**
 * The page of a route, or null for an unknown one. Job routes:
 * `/jobs/{id}[/schedules/{n} | /baseline]/(play|sheet)`, `/jobs/{id}/compare`
 * (baseline against the best plan), `/jobs/{id}/compare/{a}/{b}` (front
 * schedules, or `baseline` / `best`), `/jobs/{id}[/schedules/{n}]/drift?scenario=…` (a
 * drift scenario free-running and interlocked); file mode: `/file`, `/file/sheet`,
 * `/file/compare`, `/file/drift`.
 *
 * @param {HTMLElement} app
 * @param {string[]} parts
 * @returns {import('./app-state.js').Page | null}
 */
function pageFor(app, parts) {
  const [top, id, ...rest] = parts;
  if (top === 'file') {
    if (id == null) return filePage(app);
    if (id === 'sheet' && !rest.length) return sheetPage(app, { job: null, schedule: null });
    if (id === 'compare' && !rest.length) return comparePage(app, { job: null, a: null, b: null });
    if (id === 'drift' && !rest.length) return comparePage(app, { job: null, a: null, b: null, drift: { schedule: null } });
    return null;
  }
  if (top !== 'jobs') return null;
  if (id == null) return jobsPage(app);
  if (!rest.length) return jobPage(app, id);
  /** @type {string | null | undefined} the schedule named by the route: undefined when none fits */
  let schedule;
  let view = rest[rest.length - 1];
  if (rest.length === 1) schedule = null;
  else if (rest.length === 2 && rest[0] === 'baseline') schedule = 'baseline';
  else if (rest.length === 3 && rest[0] === 'schedules') schedule = rest[1];
  if (rest[0] === 'compare') {
    const pick = (v) => (v === 'best' ? null : v);
    if (rest.length === 1) return comparePage(app, { job: id, a: 'baseline', b: null });
    if (rest.length === 3) return comparePage(app, { job: id, a: pick(rest[1]), b: pick(rest[2]) });
    return null;
  }
  if (schedule === undefined) return null;
  if (view === 'play') return playPage(app, id, schedule);
  if (view === 'drift' && schedule !== 'baseline') return comparePage(app, { job: id, a: null, b: null, drift: { schedule } });
  if (view === 'sheet') return sheetPage(app, { job: id, schedule });
  return null;
}

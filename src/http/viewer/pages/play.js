// @ts-check
import { api, downloadTrace } from '../api/client.js';
import { el, fill } from '../util/dom.js';
import { obj, shortId } from '../util/num.js';
import { Player } from '../views/player.js';
import { errorBox } from '../views/widgets.js';

/** Playback page of a job's best plan, or of one front schedule of a robust job. */
export function playPage(app, id, schedule) {
  const ctl = new AbortController();
  const enc = encodeURIComponent(id);
  const msg = el('div');
  const sub = schedule == null ? 'best plan' : `front schedule ${schedule}`;
  const head = el(
    'div',
    { class: 'page-head compact' },
    el('h2', null, `Job ${shortId(id)} · ${sub}`),
    el('a', { href: `#/jobs/${enc}`, class: 'button' }, '← job'),
    el('a', { href: '#/jobs', class: 'button' }, 'jobs'),
    ...['json', 'chrome', 'csv'].map((f) =>
      el(
        'button',
        {
          title: `download the ${f} trace${f === 'chrome' ? ' (Perfetto, chrome://tracing)' : ''}`,
          onclick: () =>
            downloadTrace(
              `/v1/jobs/${enc}${schedule == null ? '' : `/schedules/${encodeURIComponent(schedule)}`}/trace?format=${f}`,
              `${id}${schedule == null ? '' : `-s${schedule}`}.trace.${f === 'csv' ? 'csv' : f === 'chrome' ? 'chrome.json' : 'json'}`,
              msg,
            ),
        },
        `↓ ${f}`,
      ),
    ),
    msg,
  );
  const wrap = el('div', { class: 'page play-page' }, head);
  app.append(wrap);
  const player = new Player(wrap, { showGaps: schedule != null });
  const path =
    schedule == null
      ? `/v1/jobs/${enc}/trace?format=json`
      : `/v1/jobs/${enc}/schedules/${encodeURIComponent(schedule)}/trace?format=json`;
  (async () => {
    try {
      const trace = await api(path, { signal: ctl.signal });
      player.load(trace);
      if (schedule == null) {
        const job = await api(`/v1/jobs/${enc}`, { signal: ctl.signal }).catch(() => null);
        if (obj(job?.parameters).objective === 'robust') player.setShowGaps(true);
      }
    } catch (err) {
      if (err.name !== 'AbortError') fill(msg, errorBox(err, 'Cannot load the trace'));
    }
  })();
  return {
    /** Stops timers, streams and listeners of this page. */
    dispose() {
      ctl.abort();
      player.dispose();
    },
  };
}

// @ts-check
// The robot sheet for the shop floor: for every robot its weld order with
// weld id, start and end time, duration and the waits before it. Printable
// (A4, light, one page per robot, no controls) and downloadable as CSV.
import { api } from '../api/client.js';
import { appState } from '../app-state.js';
import { buildModel } from '../model/trace-model.js';
import { sheetCsv, weldOrder } from '../model/plan.js';
import { el, fill, saveBlob } from '../util/dom.js';
import { fmt, fmtClock, shortId } from '../util/num.js';
import { errorBox } from '../views/widgets.js';
import { fileStem, sourceName, sourceRoute, tracePath } from './source.js';

/**
 * The sheet of one trace model.
 *
 * @param {any} model
 * @param {string} title
 */
export function sheetOf(model, title) {
  const figures = new Map(model.figures.map((f) => [f.robot, f]));
  return el(
    'div',
    { class: 'sheets', id: 'robot-sheets' },
    weldOrder(model).map((r) => {
      const f = figures.get(r.index);
      return el(
        'section',
        { class: 'sheet', 'data-robot': r.robot },
        el(
          'header',
          null,
          el('h3', null, `Robot ${r.robot}`),
          el(
            'p',
            null,
            `${title} · ${r.rows.length} welds · finishes ${fmtClock(f?.completion ?? 0)} (${fmt(f?.completion ?? 0)} s)${f?.bottleneck ? ' · bottleneck' : ''}`,
          ),
        ),
        r.rows.length
          ? el(
              'table',
              { class: 'sheet-table' },
              el(
                'thead',
                null,
                el(
                  'tr',
                  null,
                  ['#', 'weld', 'start', 'end', 'duration s', 'wait before s', 'done'].map((h) => el('th', null, h)),
                ),
              ),
              el(
                'tbody',
                null,
                r.rows.map((w) =>
                  el(
                    'tr',
                    null,
                    el('td', { class: 'num' }, String(w.position)),
                    el('td', null, w.weld),
                    el('td', { class: 'num', title: `${fmt(w.start, 1)} s` }, fmtClock(w.start)),
                    el('td', { class: 'num', title: `${fmt(w.end, 1)} s` }, fmtClock(w.end)),
                    el('td', { class: 'num' }, fmt(w.duration)),
                    el('td', { class: 'num' }, w.waitCount ? fmt(w.waits) : ''),
                    el('td', { class: 'tick' }, '☐'),
                  ),
                ),
              ),
            )
          : el('p', { class: 'muted' }, 'No welds.'),
      );
    }),
  );
}

/**
 * The robot sheet page of a source.
 *
 * @param {HTMLElement} app
 * @param {import('./source.js').TraceSource} source
 */
export function sheetPage(app, source) {
  const ctl = new AbortController();
  const msg = el('div');
  const body = el('div', null, el('p', { class: 'muted' }, 'Loading…'));
  const title =
    source.job == null ? 'Trace file' : `Job ${shortId(source.job)} · ${sourceName(source)}`;
  /** @type {ReturnType<typeof buildModel> | null} */
  let model = null;
  const csvBtn = el(
    'button',
    {
      id: 'sheet-csv',
      disabled: true,
      onclick: () => model && saveBlob(new Blob([sheetCsv(model)], { type: 'text/csv' }), `${fileStem(source, model.name)}.sheet.csv`),
    },
    '↓ CSV',
  );
  const printBtn = el('button', { id: 'sheet-print', class: 'primary', disabled: true, onclick: () => window.print() }, 'Print…');
  app.append(
    el(
      'div',
      { class: 'page sheet-page' },
      el(
        'div',
        { class: 'page-head compact no-print' },
        el('h2', null, `Robot sheet · ${title}`),
        printBtn,
        csvBtn,
        el('a', { class: 'button', href: sourceRoute(source, 'play') }, '← playback'),
        msg,
      ),
      body,
    ),
  );
  /** Shows the sheet of a loaded trace. */
  const show = (trace) => {
    const loaded = buildModel(trace);
    model = loaded;
    fill(body, sheetOf(loaded, loaded.name));
    csvBtn.disabled = false;
    printBtn.disabled = false;
  };
  if (source.job == null) {
    if (appState.fileTrace) show(appState.fileTrace);
    else fill(body, el('p', null, 'Open a trace file first: ', el('a', { href: '#/file' }, 'Trace file')));
  } else
    api(tracePath(source), { signal: ctl.signal }).then(show, (err) => {
      if (err.name !== 'AbortError') {
        fill(msg, errorBox(err, 'Cannot load the trace'));
        fill(body);
      }
    });
  return {
    /** Stops the request. */
    dispose() {
      ctl.abort();
    },
  };
}

// @ts-check
import { api } from '../api/client.js';
import { POLL_MS } from '../constants.js';
import { $, el, fill } from '../util/dom.js';
import { arr, clamp, fmt, fmtDate, isNum, numOr, obj, shortId } from '../util/num.js';
import { badge, errorBox, pageHead, progressCell, stopReason } from '../views/widgets.js';
import { errorMessage, isAbort } from '../util/error.js';

/** The jobs page: submission form, filterable list polled every 2 s, cancel. */
export function jobsPage(app) {
  const ctl = new AbortController();
  let disposed = false;
  let pollTimer = 0;
  /** @type {(string | null)[]} the page token of each page seen, null for the first */
  let tokens = [null];
  let page = 0;
  let nextToken = null;
  let statusFilter = '';
  let lastItems = [];

  const fileInput = el('input', { type: 'file', id: 'layout-file', accept: '.json,application/json', required: true });
  const field = (name, label, attrs = {}) => el('label', null, label, el('input', { name, ...attrs }));
  const form = el(
    'form',
    { class: 'submit-form', id: 'submit-form' },
    el('label', { class: 'file' }, 'Layout file ', fileInput),
    field('population', 'population', { type: 'number', min: 2, step: 1, placeholder: 'default' }),
    field('generations', 'generations', { type: 'number', min: 1, step: 1, placeholder: 'default' }),
    field('time_limit_s', 'time limit s', { type: 'number', min: 0, step: 'any', placeholder: 'default' }),
    field('seed', 'seed', { type: 'text', inputmode: 'numeric', pattern: '\\d*', placeholder: 'random' }),
    el(
      'label',
      null,
      'strategy',
      el(
        'select',
        { name: 'strategy' },
        el('option', { value: '' }, 'default'),
        el('option', { value: 'memetic' }, 'memetic'),
        el('option', { value: 'paper' }, 'paper'),
      ),
    ),
    el(
      'label',
      null,
      'objective',
      el(
        'select',
        { name: 'objective' },
        el('option', { value: '' }, 'makespan (default)'),
        el('option', { value: 'robust' }, 'robust'),
      ),
    ),
    el('button', { type: 'submit', class: 'primary', id: 'submit-job' }, 'Submit job'),
  );
  const formMsg = el('div', { class: 'form-msg' });
  form.addEventListener('submit', (e) => {
    e.preventDefault();
    submit();
  });

  const statusSel = el(
    'select',
    {
      id: 'status-filter',
      onchange: (e) => {
        statusFilter = e.target.value;
        tokens = [null];
        page = 0;
        refresh();
      },
    },
    ['', 'queued', 'running', 'succeeded', 'failed', 'cancelled'].map((s) =>
      el('option', { value: s }, s || 'all statuses'),
    ),
  );
  const tbody = el('tbody');
  const listMsg = el('div', { class: 'list-msg' });
  const prevBtn = el(
    'button',
    {
      onclick: () => {
        if (page > 0) {
          page--;
          refresh();
        }
      },
    },
    '← newer',
  );
  const nextBtn = el(
    'button',
    {
      onclick: () => {
        if (nextToken) {
          tokens[page + 1] = nextToken;
          page++;
          refresh();
        }
      },
    },
    'older →',
  );
  const updated = el('span', { class: 'muted' });

  app.append(
    el(
      'div',
      { class: 'page jobs-page' },
      pageHead('Jobs', el('a', { href: '#/file', class: 'button' }, 'Open a trace file')),
      el('section', { class: 'card' }, el('h3', null, 'Submit a layout'), form, formMsg),
      el(
        'section',
        { class: 'card' },
        el('div', { class: 'toolbar' }, statusSel, prevBtn, nextBtn, el('span', { class: 'spacer' }), updated),
        listMsg,
        el(
          'table',
          { class: 'jobs', id: 'jobs-table' },
          el(
            'thead',
            null,
            el(
              'tr',
              null,
              [
                'job',
                'status',
                'objective',
                'created',
                'progress',
                'best J',
                'makespan',
                'deadlocks',
                'elapsed',
                '',
              ].map((h) => el('th', null, h)),
            ),
          ),
          tbody,
        ),
      ),
    ),
  );

  /** Loads the current page of jobs and re-renders the table. */
  async function refresh() {
    clearTimeout(pollTimer);
    try {
      const q = new URLSearchParams({ page_size: '20' });
      const token = tokens[page];
      if (token) q.set('page_token', token);
      if (statusFilter) q.set('status', statusFilter);
      const res = await api(`/v1/jobs?${q}`, { signal: ctl.signal });
      if (disposed) return;
      lastItems = arr(res?.items);
      nextToken = res?.next_page_token || null;
      render();
      fill(listMsg);
      updated.textContent = `updated ${new Date().toLocaleTimeString()}`;
    } catch (err) {
      if (disposed || isAbort(err)) return;
      fill(listMsg, errorBox(err, 'Cannot list jobs'));
    }
    prevBtn.disabled = page === 0;
    nextBtn.disabled = !nextToken;
    if (!disposed && !document.hidden) pollTimer = setTimeout(refresh, POLL_MS);
    else if (!disposed) pollTimer = setTimeout(refresh, POLL_MS * 5);
  }

  /** Renders the job rows. */
  function render() {
    if (!lastItems.length) {
      fill(tbody, el('tr', null, el('td', { colspan: 10, class: 'muted' }, 'No jobs yet. Submit a layout above.')));
      return;
    }
    fill(
      tbody,
      ...lastItems.map((j) => {
        const p = obj(j.progress);
        const params = obj(j.parameters);
        const gens = numOr(params.generations, 0);
        // A job stopped early by its time limit or stagnation is finished, not at 4 %.
        const frac =
          j.status === 'succeeded' ? 1 : gens > 0 && isNum(p.generation) ? clamp(p.generation / gens, 0, 1) : null;
        const active = j.status === 'queued' || j.status === 'running';
        const finished = j.status === 'succeeded' || j.status === 'cancelled';
        return el(
          'tr',
          { 'data-job': j.id },
          el('td', null, el('a', { href: `#/jobs/${encodeURIComponent(j.id)}`, title: j.id }, shortId(j.id))),
          el(
            'td',
            null,
            badge(j.status),
            stopReason(j.stop_reason),
            j.error ? el('div', { class: 'err-text', title: j.error }, String(j.error).slice(0, 60)) : null,
          ),
          el('td', null, params.objective || 'makespan'),
          el('td', null, fmtDate(j.created_at)),
          el('td', null, progressCell(p, j.status === 'succeeded' ? 0 : gens, frac, j.status)),
          el('td', { class: 'num' }, fmt(p.best_objective)),
          el('td', { class: 'num' }, fmt(p.best_makespan)),
          el('td', { class: 'num' }, isNum(p.best_deadlocks) ? String(p.best_deadlocks) : '—'),
          el('td', { class: 'num' }, isNum(p.elapsed_s) ? `${fmt(p.elapsed_s)} s` : '—'),
          el(
            'td',
            { class: 'actions' },
            el('a', { href: `#/jobs/${encodeURIComponent(j.id)}`, class: 'button' }, 'open'),
            finished ? el('a', { href: `#/jobs/${encodeURIComponent(j.id)}/play`, class: 'button' }, 'play') : null,
            active
              ? el(
                  'button',
                  { class: 'danger', 'data-cancel': j.id, onclick: (e) => cancelJob(j.id, e.target) },
                  'cancel',
                )
              : null,
          ),
        );
      }),
    );
  }

  /** Cancels a job and refreshes the list. */
  async function cancelJob(id, button) {
    button.disabled = true;
    try {
      await api(`/v1/jobs/${encodeURIComponent(id)}/cancel`, { method: 'POST' });
      refresh();
    } catch (err) {
      fill(listMsg, errorBox(err, `Cannot cancel ${shortId(id)}`));
      button.disabled = false;
    }
  }

  /** Uploads the layout, then submits the job with the given parameters. */
  async function submit() {
    fill(formMsg);
    const file = fileInput.files[0];
    if (!file) {
      fill(formMsg, errorBox(new Error('Choose a layout JSON file first.')));
      return;
    }
    const fd = new FormData(form);
    let layout;
    try {
      layout = JSON.parse(await file.text());
    } catch (err) {
      fill(formMsg, errorBox(new Error(`${file.name} is not valid JSON: ${errorMessage(err)}`)));
      return;
    }
    const parameters = {};
    for (const k of ['population', 'generations']) if (fd.get(k)) parameters[k] = parseInt(String(fd.get(k)), 10);
    if (fd.get('time_limit_s')) parameters.time_limit_s = parseFloat(String(fd.get('time_limit_s')));
    for (const k of ['strategy', 'objective']) if (fd.get(k)) parameters[k] = fd.get(k);
    const seed = String(fd.get('seed') || '').trim();
    if (seed && !/^\d+$/.test(seed)) {
      fill(formMsg, errorBox(new Error('The seed must be a non-negative integer.')));
      return;
    }
    const button = $('#submit-job', form);
    button.disabled = true;
    try {
      formMsg.textContent = `Uploading ${file.name}…`;
      const created = await api('/v1/layouts', { method: 'POST', body: layout });
      formMsg.textContent = `Layout ${created?.name ?? ''} stored (${created?.welds ?? '?'} welds, ${created?.robots ?? '?'} robots); submitting the job…`;
      // The seed is spliced in as raw digits: a u64 may not fit a JS number.
      let body = JSON.stringify({
        layout_id: created.id,
        parameters: seed ? { ...parameters, seed: '__SEED__' } : parameters,
      });
      if (seed) body = body.replace('"__SEED__"', seed);
      const job = await api('/v1/jobs', { method: 'POST', body });
      location.hash = `#/jobs/${encodeURIComponent(job.id)}`;
    } catch (err) {
      fill(formMsg, errorBox(err, 'Submission failed'));
    } finally {
      button.disabled = false;
    }
  }

  /** Refreshes at once when the tab becomes visible again. */
  const onVisible = () => {
    if (!document.hidden) refresh();
  };
  document.addEventListener('visibilitychange', onVisible);
  refresh();
  return {
    rows: () => lastItems.length,
    /** Stops timers, streams and listeners of this page. */
    dispose() {
      disposed = true;
      clearTimeout(pollTimer);
      ctl.abort();
      document.removeEventListener('visibilitychange', onVisible);
    },
  };
}

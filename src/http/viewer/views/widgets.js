// @ts-check
import { ApiError } from '../api/client.js';
import { el } from '../util/dom.js';
import { isNum } from '../util/num.js';

/** Renders an API (or other) error as a message box with title, detail and field errors. */
export function errorBox(err, context) {
  const box = el('div', { class: 'error-box', role: 'alert' });
  const title = err instanceof ApiError ? `${err.title}${err.status ? ` (${err.status})` : ''}` : null;
  box.append(el('strong', { text: [context, title].filter(Boolean).join(': ') || 'Error' }));
  const detail = err instanceof ApiError ? err.detail : String(err?.message ?? err);
  if (detail) box.append(el('div', { text: detail }));
  if (err instanceof ApiError && err.errors.length) {
    box.append(
      el(
        'ul',
        null,
        err.errors.map((e) => el('li', null, el('code', { text: e.path ?? '' }), ` ${e.message ?? ''}`)),
      ),
    );
  }
  return box;
}

/** Page header with a title, an optional badge and links/actions. */
export function pageHead(title, ...extra) {
  return el('div', { class: 'page-head' }, el('h2', null, title), ...extra);
}

/** A status badge for a job status. */
export function badge(status) {
  return el('span', { class: `badge st-${status || 'unknown'}` }, status || 'unknown');
}

/** What a job's `stop_reason` means, as the job list shows it. */
const STOP_REASONS = {
  generations: 'generation limit',
  time_limit: 'time limit',
  stagnation: 'stagnation',
  target: 'target reached',
  cancelled: 'cancelled',
};

/** The job list's line for why a run stopped; null while it runs, or when it never ran. */
export function stopReason(reason) {
  if (typeof reason !== 'string' || !reason) return null;
  const text = STOP_REASONS[reason] ?? reason;
  return el('div', { class: 'muted stop-reason', 'data-stop-reason': reason, title: 'why the run stopped' }, `stopped: ${text}`);
}

/** Progress cell: generation count and a small bar. */
export function progressCell(p, gens, frac, status = '') {
  if (!isNum(p.generation)) return el('span', { class: 'muted' }, '—');
  return el(
    'div',
    { class: 'progress' },
    el(
      'span',
      null,
      `${status === 'succeeded' ? 'finished · ' : status === 'cancelled' ? 'cancelled · ' : ''}gen ${p.generation}${gens ? ` / ${gens}` : ''}${isNum(p.front_size) ? ` · front ${p.front_size}` : ''}`,
    ),
    frac != null ? el('div', { class: 'bar' }, el('i', { style: { width: `${(frac * 100).toFixed(1)}%` } })) : null,
  );
}

// @ts-check
// Which trace a page shows: a job's best plan, one front schedule, the job's
// baseline, or the trace file opened in file mode.

/**
 * @typedef {object} TraceSource
 * @property {string | null} job the job's id; null in file mode
 * @property {string | null} schedule a front schedule's number, 'baseline', or null for the best plan
 */

/**
 * The API path of a source's trace.
 *
 * @param {TraceSource} s
 * @param {string} [format]
 */
export function tracePath(s, format = 'json') {
  const enc = encodeURIComponent(s.job ?? '');
  if (s.schedule === 'baseline') return `/v1/jobs/${enc}/baseline/trace?format=${format}`;
  if (s.schedule != null) return `/v1/jobs/${enc}/schedules/${encodeURIComponent(s.schedule)}/trace?format=${format}`;
  return `/v1/jobs/${enc}/trace?format=${format}`;
}

/**
 * The hash route of a source's page (`play`, `sheet`).
 *
 * @param {TraceSource} s
 * @param {string} page
 */
export function sourceRoute(s, page) {
  if (s.job == null) return `#/file/${page}`;
  const enc = encodeURIComponent(s.job);
  if (s.schedule === 'baseline') return `#/jobs/${enc}/baseline/${page}`;
  if (s.schedule != null) return `#/jobs/${enc}/schedules/${encodeURIComponent(s.schedule)}/${page}`;
  return `#/jobs/${enc}/${page}`;
}

/**
 * What the source is, in words.
 *
 * @param {TraceSource} s
 */
export function sourceName(s) {
  if (s.schedule === 'baseline') return 'baseline plan';
  if (s.schedule != null) return `front schedule ${s.schedule}`;
  return 'best plan';
}

/**
 * A file name stem for downloads of a source.
 *
 * @param {TraceSource} s
 * @param {string} [fallback]
 */
export function fileStem(s, fallback = 'trace') {
  if (s.job == null) return fallback;
  if (s.schedule === 'baseline') return `${s.job}-baseline`;
  return s.schedule == null ? s.job : `${s.job}-s${s.schedule}`;
}

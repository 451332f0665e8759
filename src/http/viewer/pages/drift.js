// @ts-check
// The drift playback: one seeded drift scenario of a plan, free-running (the
// simulator, first come first served) and interlocked (each step waits for
// its interlocks) side by side on one clock, from `GET /v1/jobs/{id}/drift`
// (or `/schedules/{n}/drift`) or a saved `POST /v1/drift` document. The
// compare page plays the two traces; this module reads the document, its
// parameters and figures.
import { el } from '../util/dom.js';
import { fmt, isNum, pct } from '../util/num.js';

/**
 * @typedef {object} DriftParams
 * @property {number} scenario
 * @property {number} seed
 * @property {number} perturbation
 * @property {string} distribution
 * @property {number} samples
 */

/** @type {DriftParams} the route's defaults, as the server's */
export const DRIFT_DEFAULTS = { scenario: 0, seed: 1, perturbation: 0.1, distribution: 'uniform', samples: 500 };

/**
 * The parameters of the current hash route's query (`#/jobs/{id}/drift?scenario=3`).
 *
 * @param {string} hash
 * @returns {DriftParams}
 */
export function driftParams(hash) {
  const q = new URLSearchParams(hash.split('?')[1] ?? '');
  const num = (k) => {
    const v = Number(q.get(k));
    return q.has(k) && Number.isFinite(v) ? v : DRIFT_DEFAULTS[k];
  };
  return {
    scenario: num('scenario'),
    seed: num('seed'),
    perturbation: num('perturbation'),
    distribution: q.get('distribution') === 'normal' ? 'normal' : 'uniform',
    samples: num('samples'),
  };
}

/**
 * The query string of the parameters.
 *
 * @param {DriftParams} p
 */
export function driftQuery(p) {
  return new URLSearchParams({
    scenario: String(p.scenario),
    seed: String(p.seed),
    perturbation: String(p.perturbation),
    distribution: p.distribution,
    samples: String(p.samples),
  }).toString();
}

/**
 * The API path of a job's (or front schedule's) drift playback.
 *
 * @param {string} job
 * @param {string | null} schedule
 * @param {DriftParams} p
 */
export function driftPath(job, schedule, p) {
  const enc = encodeURIComponent(job);
  const at = schedule == null ? `/v1/jobs/${enc}` : `/v1/jobs/${enc}/schedules/${encodeURIComponent(schedule)}`;
  return `${at}/drift?${driftQuery(p)}`;
}

/**
 * Checks a drift document and returns it.
 *
 * @param {any} input the document or its JSON text
 */
export function readDrift(input) {
  const doc = typeof input === 'string' ? JSON.parse(input) : input;
  if (!doc || doc.format !== 'weldpath-drift')
    throw new Error('This is not a drift playback (format "weldpath-drift", from GET /v1/jobs/{id}/drift or POST /v1/drift).');
  if (!doc.free || !doc.interlocked) throw new Error('The drift playback lacks its "free" or "interlocked" trace.');
  return doc;
}

/**
 * The scenario's and the Monte Carlo figures of both executions.
 *
 * @param {any} doc a drift document
 */
export function driftFigures(doc) {
  const sides = [doc.free, doc.interlocked];
  const mc = [doc.figures?.free, doc.figures?.interlocked];
  const count = (t, kind) => (Array.isArray(t.events) ? t.events.filter((e) => e.kind === kind).length : 0);
  const cell = (id, v) => el('td', { class: 'num', 'data-drift': id }, v);
  const row = (label, key, values) =>
    el('tr', { 'data-figure': key }, el('th', null, label), values.map((v, i) => cell(`${key}-${i ? 'interlocked' : 'free'}`, v)));
  const s = (v) => (isNum(v) ? `${fmt(v)} s` : '—');
  const samples = mc[0]?.samples ?? '?';
  return el(
    'table',
    { class: 'compare-figures', id: 'drift-figures' },
    el('thead', null, el('tr', null, el('th'), el('th', null, 'free-running'), el('th', null, 'interlocked'))),
    el(
      'tbody',
      null,
      row('makespan, this scenario', 'makespan', sides.map((t) => s(t.summary?.makespan))),
      row('deadlocks', 'deadlocks', sides.map((t) => String(t.summary?.deadlocks ?? '—'))),
      row('waits', 'waits', [String(count(doc.free, 'wait')), `${count(doc.interlocked, 'interlock_wait')} interlock`]),
      row('total wait', 'total-wait', sides.map((t) => s(t.summary?.total_wait))),
      row(`p50 makespan, ${samples} scenarios`, 'p50', mc.map((f) => s(f?.p50_makespan))),
      row('mean makespan', 'mean', mc.map((f) => s(f?.mean_makespan))),
      row('p95 makespan', 'p95', mc.map((f) => s(f?.p95_makespan))),
      row('P(deadlock)', 'p-deadlock', mc.map((f) => pct(f?.deadlock_probability))),
    ),
    el(
      'caption',
      null,
      `Scenario ${doc.scenario} of seed ${doc.seed}: every motion ×(1 ${doc.distribution === 'normal' ? `+ ${fmt(doc.perturbation, 3)}·z` : `± ${fmt(doc.perturbation * 100, 1)} %`}), the same factor in both executions. Monte Carlo over scenarios 0–${isNum(samples) ? samples - 1 : '?'} of the same seed.`,
    ),
  );
}

/**
 * The form that picks another scenario: scenario, amount, distribution; `go` gets the new parameters.
 *
 * @param {DriftParams} p
 * @param {(p: DriftParams) => void} go
 */
export function driftControls(p, go) {
  const scenario = el('input', { id: 'drift-scenario', type: 'number', min: 0, step: 1, value: p.scenario, 'aria-label': 'scenario number' });
  const amount = el('input', { id: 'drift-perturbation', type: 'number', min: 0, max: 0.99, step: 0.05, value: p.perturbation, 'aria-label': 'perturbation amount' });
  const dist = el(
    'select',
    { id: 'drift-distribution', 'aria-label': 'distribution' },
    ['uniform', 'normal'].map((d) => el('option', { value: d, selected: d === p.distribution }, d)),
  );
  const read = () => ({
    ...p,
    scenario: Math.max(0, Math.floor(Number(/** @type {HTMLInputElement} */ (scenario).value) || 0)),
    perturbation: Number(/** @type {HTMLInputElement} */ (amount).value),
    distribution: /** @type {HTMLSelectElement} */ (dist).value,
  });
  return el(
    'form',
    {
      class: 'drift-controls',
      id: 'drift-controls',
      onsubmit: (e) => {
        e.preventDefault();
        go(read());
      },
    },
    el('label', null, 'scenario ', scenario),
    el('label', null, 'amount ', amount),
    el('label', null, 'distribution ', dist),
    el('button', { type: 'submit' }, 'Play scenario'),
    el('button', { type: 'button', id: 'drift-next', onclick: () => go({ ...read(), scenario: read().scenario + 1 }) }, 'Next scenario'),
  );
}

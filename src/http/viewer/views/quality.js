// @ts-check
// Quality context on the playback: how good is this schedule? Its makespan,
// the lower bound and the gap to it, the improvement over the baseline and,
// for robust schedules, the p95 makespan and the deadlock probability.
import { el } from '../util/dom.js';
import { fmt, isNum, pct } from '../util/num.js';

/**
 * @typedef {object} Quality
 * @property {number} [lowerBound] the makespan lower bound, s
 * @property {{source?: string, makespan?: number, objective?: number, deadlocks?: number}} [baseline]
 * @property {number} [p95] Monte Carlo p95 makespan, s
 * @property {number} [pDeadlock] Monte Carlo deadlock probability
 * @property {number} [interlockedP95] p95 makespan of interlocked execution, s (from the drift route)
 * @property {string} [interlockedNote] where the interlocked p95 comes from, or why there is none
 * @property {() => void} [interlockedLoad] asks the server for the interlocked p95 (a Monte Carlo run)
 */

/**
 * The figures as a key/value block.
 *
 * @param {any} model the trace model
 * @param {Quality | null} q what the server knows; null in file mode
 */
export function qualityBlock(model, q) {
  const ms = model.makespan;
  const lb = q?.lowerBound;
  const base = q?.baseline;
  const gap = isNum(lb) && lb > 0 ? (ms - lb) / lb : null;
  const imp = isNum(base?.makespan) && base.makespan > 0 ? 1 - ms / base.makespan : null;
  const unknown = q ? 'not known' : 'not in a trace file: open the job on the server';
  /** One labelled figure with an id for tests and a tooltip. */
  const kv = (id, label, value, title) => [
    el('span', { title }, label),
    el('b', { 'data-q': id, title: value === '—' ? unknown : title }, value),
  ];
  const rows = [
    kv('makespan', 'makespan', `${fmt(ms)} s`, 'when the last robot finishes'),
    kv('lower-bound', 'lower bound', isNum(lb) ? `${fmt(lb)} s` : '—', 'no schedule can be faster'),
    kv('gap', 'gap to bound', pct(gap), '(makespan − bound) / bound'),
    kv(
      'improvement',
      `vs ${base?.source ?? 'baseline'}`,
      isNum(imp) ? `${imp >= 0 ? '−' : '+'}${pct(Math.abs(imp))} (${fmt(base?.makespan)} s)` : '—',
      'makespan against the baseline plan (naive or warm start): − is faster',
    ),
  ];
  if (q && (isNum(q.p95) || isNum(q.pDeadlock))) {
    rows.push(kv('p95', 'p95 under drift', isNum(q.p95) ? `${fmt(q.p95)} s` : '—', 'Monte Carlo p95 makespan'));
    rows.push(kv('p-deadlock', 'P(deadlock)', pct(q.pDeadlock), 'share of drift scenarios with a deadlock'));
    if (q.interlockedNote == null && q.interlockedLoad)
      rows.push([
        el('span', { title: 'p95 makespan when each step waits for its interlocks: it never deadlocks' }, 'interlocked p95'),
        el(
          'button',
          { type: 'button', id: 'interlocked-p95', onclick: q.interlockedLoad, title: 'run 500 drift scenarios both ways (GET …/drift)' },
          'compute',
        ),
      ]);
    else if (q.interlockedNote != null)
      rows.push(
        kv(
          'interlocked-p95',
          'interlocked p95',
          isNum(q.interlockedP95) ? `${fmt(q.interlockedP95)} s` : '—',
          q.interlockedNote,
        ),
      );
  }
  return el('div', { class: 'kv quality', id: 'quality' }, rows.flat());
}

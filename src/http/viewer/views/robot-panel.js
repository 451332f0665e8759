// @ts-check
// The per-robot panel: completion, work, wait and welds of every robot as a
// bar chart on the makespan's scale, with the bottleneck (completion equals
// the makespan, as the trace states it) marked.
import { el } from '../util/dom.js';
import { fmt } from '../util/num.js';

/**
 * The panel for a trace model; clicking a robot's row calls onPick with its index.
 *
 * @param {any} model the trace model
 * @param {(robot: number) => void} [onPick]
 */
export function robotPanel(model, onPick) {
  const scale = model.makespan > 0 ? model.makespan : 1;
  const pct = (v) => `${Math.max(0, Math.min(100, (v / scale) * 100)).toFixed(2)}%`;
  const rows = model.figures.map((f) => {
    const work = el('i', { class: 'bar-work', title: `work ${fmt(f.work)} s` });
    work.style.width = pct(f.work);
    const wait = el('i', { class: 'bar-wait', title: `wait ${fmt(f.wait)} s` });
    wait.style.width = pct(f.wait);
    const end = el('i', { class: 'bar-end', title: `completion ${fmt(f.completion)} s` });
    end.style.left = pct(f.completion);
    return el(
      'tr',
      {
        class: f.bottleneck ? 'bottleneck' : '',
        'data-robot': f.id,
        title: `${f.id}: completion ${fmt(f.completion)} s, work ${fmt(f.work)} s, wait ${fmt(f.wait)} s, ${f.welds} welds${f.bottleneck ? ' · bottleneck: it finishes at the makespan' : ''}`,
        onclick: () => onPick?.(f.robot),
      },
      el('th', { scope: 'row' }, f.bottleneck ? `★ ${f.id}` : f.id),
      el('td', { class: 'bars' }, el('span', { class: 'track' }, work, wait, end)),
      el('td', { class: 'num' }, fmt(f.completion, 0)),
      el('td', { class: 'num' }, fmt(f.work, 0)),
      el('td', { class: 'num' }, fmt(f.wait, 0)),
      el('td', { class: 'num' }, String(f.welds)),
    );
  });
  const bottlenecks = model.figures.filter((f) => f.bottleneck).map((f) => f.id);
  return el(
    'div',
    { class: 'robot-panel', id: 'robot-panel' },
    el(
      'p',
      { class: 'bottleneck-line', id: 'bottleneck' },
      bottlenecks.length
        ? `Bottleneck: ${bottlenecks.join(', ')} (finishes at the makespan, ${fmt(model.makespan)} s)`
        : 'No robot finishes at the makespan.',
    ),
    el(
      'table',
      { class: 'robot-figures' },
      el(
        'thead',
        null,
        el(
          'tr',
          null,
          el('th', null, 'robot'),
          el('th', null, el('span', { class: 'key-work' }, 'work'), ' + ', el('span', { class: 'key-wait' }, 'wait')),
          el('th', { title: 'completion, s' }, 'end s'),
          el('th', { title: 'time in motion, s' }, 'work'),
          el('th', { title: 'time waiting for others, s' }, 'wait'),
          el('th', null, 'welds'),
        ),
      ),
      el('tbody', null, rows),
    ),
  );
}

// @ts-check
// Parts of the player's side panel: the colour legend and the tab bar.
import {
  BOTTLENECK_COLOR,
  DEADLOCK_COLOR,
  DOWN_COLOR,
  IDLE_COLOR,
  KIND_COLORS,
  OVERLAP_COLOR,
  WAIT_COLOR,
  WELD_DONE_BEFORE_ALPHA,
  WELD_DONE_COLOR,
} from '../constants.js';
import { el } from '../util/dom.js';

/**
 * The legend: frame colour per motion kind, waits, deadlocks, welds, overlaps,
 * bottleneck; for a re-planned trace (`.start-only`, shown by the player) the
 * welds done before t0 and the robots that are down.
 */
export function motionLegend() {
  return el(
    'div',
    { class: 'legend' },
    Object.entries(KIND_COLORS).map(([k, c]) =>
      el('span', { class: 'chip' }, el('i', { style: { borderColor: c } }), k),
    ),
    el('span', { class: 'chip' }, el('i', { style: { borderColor: WAIT_COLOR } }), 'wait'),
    el('span', { class: 'chip' }, el('i', { style: { borderColor: DEADLOCK_COLOR } }), 'deadlock'),
    el('span', { class: 'chip' }, el('i', { style: { borderColor: IDLE_COLOR } }), 'idle / parked'),
    el('span', { class: 'chip' }, el('b', { class: 'robot-colours' }), 'weld to do, robot colour'),
    el('span', { class: 'chip' }, el('b', { class: 'shared-mark' }), 'shared weld'),
    el('span', { class: 'chip' }, el('b', { style: { background: WELD_DONE_COLOR } }), 'welded'),
    el(
      'span',
      { class: 'chip start-only', id: 'legend-done-before', hidden: true },
      el('b', { style: { background: WELD_DONE_COLOR, opacity: String(WELD_DONE_BEFORE_ALPHA) } }),
      'welded before t0',
    ),
    el(
      'span',
      { class: 'chip start-only', id: 'legend-down', hidden: true },
      el('i', { style: { borderColor: DOWN_COLOR } }),
      'down (greyed; dashed: absent)',
    ),
    el('span', { class: 'chip' }, el('b', { style: { background: OVERLAP_COLOR } }), 'two robots in a region'),
    el('span', { class: 'chip' }, el('i', { style: { borderColor: BOTTLENECK_COLOR } }), '★ bottleneck'),
  );
}

/** A row of tab buttons; the caller shows and hides the bodies. */
export class TabBar {
  /**
   * @param {[string, string][]} tabs key and label of each tab; the first is selected
   * @param {(key: string) => void} onShow
   */
  constructor(tabs, onShow) {
    this.root = el(
      'div',
      { class: 'tabs', role: 'tablist' },
      tabs.map(([k, label], i) =>
        el(
          'button',
          {
            type: 'button',
            role: 'tab',
            id: `tab-${k}-button`,
            'data-tab': k,
            'aria-selected': String(i === 0),
            onclick: () => onShow(k),
          },
          label,
        ),
      ),
    );
  }

  /**
   * Marks one tab selected.
   *
   * @param {string} key
   */
  select(key) {
    for (const b of this.root.querySelectorAll('button'))
      b.setAttribute('aria-selected', String(b.getAttribute('data-tab') === key));
  }
}

// @ts-check
// The event list beside the playback: every wait and deadlock of the trace
// (the trace's own `events`), filterable by kind; clicking one seeks to it.
// The time slider carries a mark per event.
import { DEADLOCK_COLOR, INTERLOCK_COLOR, WAIT_COLOR } from '../constants.js';
import { el, fill } from '../util/dom.js';
import { fmt, fmtClock, upperBound } from '../util/num.js';
import { eventText } from './gantt.js';

/** Display name and colour per event kind. */
export const EVENT_STYLE = {
  wait: { label: 'wait', plural: 'waits', color: WAIT_COLOR },
  deadlock: { label: 'deadlock', plural: 'deadlocks', color: DEADLOCK_COLOR },
  interlock_wait: { label: 'interlock', plural: 'interlock waits', color: INTERLOCK_COLOR },
};

/**
 * The time a click on an event seeks to: just inside it, so the playback
 * shows the robot waiting or the deadlock flagged.
 *
 * @param {{time: number, duration: number}} e
 */
export function seekTime(e) {
  return e.time + Math.min(1e-3, e.duration > 0 ? e.duration / 2 : 1e-3);
}

/** The list of events with a kind filter; highlights the latest event at the current time. */
export class EventList {
  /** @param {(t: number) => void} onSeek */
  constructor(onSeek) {
    this.onSeek = onSeek;
    this.model = null;
    this.filter = '';
    this.current = -1;
    /** @type {HTMLElement[]} */
    this.items = [];
    this.filters = el('div', { class: 'ev-filters', role: 'group', 'aria-label': 'event kinds' });
    this.list = el('ol', { class: 'event-list', id: 'event-list', 'aria-label': 'waits and deadlocks' });
    this.root = el('div', { class: 'events' }, this.filters, this.list);
  }

  /** @param {any} model the trace model */
  setModel(model) {
    this.model = model;
    this.current = -1;
    this.render();
  }

  /** Builds the filter buttons and the items. */
  render() {
    const m = this.model;
    if (!m) return;
    const counts = {};
    for (const e of m.events) counts[e.kind] = (counts[e.kind] ?? 0) + 1;
    /** One filter button. */
    const btn = (kind, text) =>
      el(
        'button',
        {
          type: 'button',
          class: this.filter === kind ? 'on' : '',
          'aria-pressed': String(this.filter === kind),
          'data-filter': kind,
          onclick: () => {
            this.filter = kind;
            this.render();
          },
        },
        text,
      );
    fill(
      this.filters,
      btn('', `all ${m.events.length}`),
      Object.entries(EVENT_STYLE).map(([k, s]) => btn(k, `${s.plural} ${counts[k] ?? 0}`)),
    );
    const shown = m.events.filter((e) => !this.filter || e.kind === this.filter);
    this.items = [];
    fill(
      this.list,
      shown.length
        ? shown.map((e) => {
            const style = EVENT_STYLE[e.kind];
            const item = el(
              'li',
              { class: `ev ev-${e.kind}`, 'data-index': e.index },
              el(
                'button',
                { type: 'button', title: eventText(m, e), onclick: () => this.onSeek(seekTime(e)) },
                el('i', { class: 'ev-kind' }, style.label),
                el('span', { class: 'ev-time' }, fmtClock(e.time)),
                el('b', null, m.robots[e.robot].id),
                el('span', { class: 'ev-partners' }, e.partners.length ? `↔ ${e.partners.join(', ')}` : ''),
                el('span', { class: 'ev-dur num' }, `${fmt(e.duration)} s`),
              ),
            );
            this.items[e.index] = item;
            return item;
          })
        : el('li', { class: 'muted' }, 'No events: no robot waited and nothing deadlocked.'),
    );
    this.current = -1;
  }

  /**
   * Marks the latest event that began at or before t.
   *
   * @param {number} t
   */
  setTime(t) {
    const m = this.model;
    if (!m) return;
    const i = upperBound(m.eventTimes, t) - 1;
    if (i === this.current) return;
    this.items[this.current]?.classList.remove('current');
    this.current = i;
    const item = this.items[i];
    if (item) {
      item.classList.add('current');
      const list = this.list;
      if (item.offsetTop < list.scrollTop || item.offsetTop > list.scrollTop + list.clientHeight - item.offsetHeight)
        list.scrollTop = item.offsetTop - list.clientHeight / 2;
    }
  }
}

/**
 * Marks on the time slider: one per event, at its time, coloured by kind.
 *
 * @param {HTMLElement} host the strip under the slider
 * @param {any} model the trace model
 */
export function sliderMarks(host, model) {
  fill(
    host,
    model.events.map((e) => {
      const mark = el('i', { class: `mark mark-${e.kind}`, title: eventText(model, e) });
      mark.style.left = `${((e.time / model.duration) * 100).toFixed(3)}%`;
      return mark;
    }),
  );
}

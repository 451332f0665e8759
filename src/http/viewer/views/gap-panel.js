// @ts-check
// The per-region gap view: for the boundary region in focus, the gaps
// between consecutive visits of different robots as bars (negative ones,
// overlaps, to the left of zero), in time order. Clicking a bar seeks to it.
import { el, fill } from '../util/dom.js';
import { fmt, fmtClock } from '../util/num.js';

/** The gap panel with its region selector. */
export class GapPanel {
  /**
   * @param {(region: number | null) => void} onFocus called when another region (or none) is chosen
   * @param {(t: number) => void} onSeek
   */
  constructor(onFocus, onSeek) {
    this.onFocus = onFocus;
    this.onSeek = onSeek;
    this.model = null;
    /** @type {number | null} */
    this.region = null;
    this.select = el('select', { id: 'gap-region', 'aria-label': 'region in focus' });
    this.select.addEventListener('change', () => this.focus(Number(this.select.value)));
    this.bars = el('div', { class: 'gap-bars', id: 'gap-bars' });
    this.root = el(
      'div',
      { class: 'gap-panel', hidden: true },
      el('label', null, 'gaps in ', this.select),
      this.bars,
    );
  }

  /** @param {any} model */
  setModel(model) {
    this.model = model;
    const withGaps = model.regions.filter((r) => model.gaps.some((g) => g.region === r.idx));
    fill(
      this.select,
      withGaps.map((r) => {
        const n = model.gaps.filter((g) => g.region === r.idx).length;
        return el('option', { value: r.idx }, `${r.id} (${r.robots.join('–')}) · ${n}`);
      }),
    );
    this.focus(model.minGap ? model.minGap.region : (withGaps[0]?.idx ?? null));
  }

  /**
   * Puts a region in focus and draws its gaps.
   *
   * @param {number | null} region
   */
  focus(region) {
    const m = this.model;
    this.region = region;
    if (region != null) this.select.value = String(region);
    this.onFocus(region);
    if (!m || region == null) {
      fill(this.bars, el('p', { class: 'muted' }, 'No region is shared in use.'));
      return;
    }
    const gaps = m.gaps.filter((g) => g.region === region);
    const span = Math.max(1, ...gaps.map((g) => Math.abs(g.gap)));
    fill(
      this.bars,
      gaps.map((g) => {
        const bar = el('i', { class: g.gap < 0 ? 'neg' : 'pos' });
        bar.style.width = `${((Math.abs(g.gap) / span) * 50).toFixed(2)}%`;
        const text = `${m.robots[g.earlier].id} → ${m.robots[g.later].id} at ${fmtClock(g.from)}: ${g.gap < 0 ? 'overlap' : 'gap'} ${fmt(g.gap)} s`;
        return el(
          'button',
          {
            type: 'button',
            class: `gap-row${g === m.minGap ? ' min' : ''}`,
            title: `${text} (${fmt(g.from)}–${fmt(g.to)} s)${g === m.minGap ? ' · the slack: the smallest gap of the schedule' : ''}`,
            onclick: () => this.onSeek(Math.min(g.from, g.to)),
          },
          el('span', { class: 'gap-label' }, `${m.robots[g.earlier].id}→${m.robots[g.later].id} ${fmtClock(g.from)}`),
          el('span', { class: 'gap-track' }, bar),
          el('span', { class: 'num' }, `${fmt(g.gap, 0)} s`),
        );
      }),
    );
  }
}

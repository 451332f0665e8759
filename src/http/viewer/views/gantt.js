// @ts-check
import { BOTTLENECK_COLOR, DEADLOCK_COLOR, INTERLOCK_COLOR, OVERLAP_COLOR, WAIT_COLOR } from '../constants.js';
import { context2d, fitCanvas } from '../util/dom.js';
import { clamp, fmt, fmtClock, niceTicks, tickLabel } from '../util/num.js';

/**
 * The boundary-region Gantt (paper Fig. 7): one row per robot, bars
 * coloured by region, overlaps of different robots on one region hatched
 * red, optional gap connectors, and a moving current-time line. The bars are
 * drawn once per zoom/pan into an offscreen layer; a frame only blits it
 * and draws the line.
 */
export class GanttView {
  /** Binds the view to its canvas, the tooltip element and the seek callback. */
  constructor(canvas, tip, onSeek) {
    this.canvas = canvas;
    this.ctx = context2d(canvas);
    this.tip = tip;
    this.onSeek = onSeek;
    this.layer = document.createElement('canvas');
    this.model = null;
    this.t0 = 0;
    this.t1 = 1;
    this.w = 0;
    this.h = 0;
    this.barCount = 0;
    this.showGaps = false;
    this.L = 44;
    this.R = 10;
    this.top = 20;
    this.rowH = 17;
    this.drag = null;
    /** The time the chart can show, s: the run, or the longer of two compared runs. */
    this.span = 1;
    /** @type {number | null} the region whose gaps are drawn */
    this.focusRegion = null;
    /** @type {number | null} the robot whose interlocks are drawn as arrows */
    this.focusRobot = null;
    /** Interlock arrows drawn in the last rebuild. */
    this.arrowCount = 0;
    /**
     * The arrows of the last rebuild in CSS px of the canvas, for their tooltips.
     *
     * @type {{ interlock: import('../model/trace-model.js').TraceInterlock, xa: number, ya: number, xb: number, yb: number }[]}
     */
    this.arrows = [];
    /** @type {(() => void) | null} called after a zoom or pan */
    this.onChange = null;
    canvas.addEventListener('wheel', (e) => this.onWheel(e), { passive: false });
    canvas.addEventListener('pointerdown', (e) => this.onDown(e));
    canvas.addEventListener('pointermove', (e) => this.onMove(e));
    canvas.addEventListener('pointerup', (e) => this.onUp(e));
    canvas.addEventListener('pointerleave', () => {
      this.tip.hidden = true;
    });
  }

  /** Sets the trace and fits the whole run. */
  setModel(model, showGaps) {
    this.model = model;
    this.showGaps = showGaps;
    this.t0 = 0;
    this.t1 = model.duration;
    this.span = model.duration;
    this.rebuild();
  }

  /** The chart height in CSS pixels for the current model. */
  height() {
    const n = this.model ? this.model.robots.length : 1;
    this.rowH = n > 16 ? 12 : 17;
    return this.top + n * this.rowH + 6;
  }

  /** Resizes to the given width (height follows the robot count). */
  resize(w) {
    w = Math.max(100, Math.floor(w));
    const h = this.height();
    if (w === this.w && h === this.h) return;
    this.w = w;
    this.h = h;
    this.rebuild();
  }

  /** Screen x of time t. */
  X(t) {
    return this.L + ((t - this.t0) / (this.t1 - this.t0)) * (this.w - this.L - this.R);
  }

  /** Time at screen x. */
  T(x) {
    return this.t0 + ((x - this.L) / (this.w - this.L - this.R)) * (this.t1 - this.t0);
  }

  /** Sets the visible window [t0, t1] (clamped) and redraws the bars. */
  setWindow(t0, t1) {
    const d = this.span;
    const span = clamp(t1 - t0, Math.max(d / 2000, 0.5), d * 1.02);
    t0 = clamp(t0, -d * 0.01, d * 1.01 - span);
    this.t0 = t0;
    this.t1 = t0 + span;
    this.rebuild();
  }

  /** Whole run in view. */
  fit() {
    if (this.model) this.setWindow(0, this.span);
  }

  /** Zooms by factor f around time `at` (default: the window centre). */
  zoom(f, at) {
    if (!this.model) return;
    const c = at ?? (this.t0 + this.t1) / 2;
    this.setWindow(c - (c - this.t0) * f, c + (this.t1 - c) * f);
  }

  /** Renders the bars, overlap marks, gaps, axis and labels into the layer. */
  rebuild() {
    const m = this.model;
    if (!m || !this.w) return;
    const dpr = window.devicePixelRatio || 1;
    fitCanvas(this.canvas, this.w, this.h);
    this.layer.width = this.canvas.width;
    this.layer.height = this.canvas.height;
    const c = context2d(this.layer);
    c.setTransform(dpr, 0, 0, dpr, 0, 0);
    // Hatched fills; the plain colour where the browser gives no pattern.
    const overlapHatch = c.createPattern(hatchTile(OVERLAP_COLOR, 'rgba(224,64,251,0.35)'), 'repeat') ?? OVERLAP_COLOR;
    const waitHatch = c.createPattern(hatchTile(WAIT_COLOR, 'rgba(255,152,0,0.25)'), 'repeat') ?? WAIT_COLOR;
    const interlockHatch =
      c.createPattern(hatchTile(INTERLOCK_COLOR, 'rgba(24,255,255,0.2)'), 'repeat') ?? INTERLOCK_COLOR;
    const { L, R, top, rowH, w, h } = this;
    c.fillStyle = '#141a21';
    c.fillRect(0, 0, w, h);
    // Rows.
    c.font = '10px system-ui, sans-serif';
    c.textBaseline = 'middle';
    const bottleneck = new Set(m.figures.filter((f) => f.bottleneck).map((f) => f.robot));
    m.robots.forEach((r, i) => {
      const y = top + i * rowH;
      c.fillStyle = i % 2 ? '#19212a' : '#1d2630';
      c.fillRect(L, y, w - L - R, rowH);
      c.textAlign = 'right';
      if (bottleneck.has(i)) {
        c.fillStyle = BOTTLENECK_COLOR;
        c.fillRect(0, y + 1, 3, rowH - 2);
        c.font = 'bold 10px system-ui, sans-serif';
        c.fillText(`★ ${r.id}`, L - 6, y + rowH / 2);
        c.font = '10px system-ui, sans-serif';
      } else {
        c.fillStyle = '#b0bec5';
        c.fillText(r.id, L - 6, y + rowH / 2);
      }
    });
    // Time axis.
    const ticks = niceTicks(this.t0, this.t1, Math.max(2, (w - L - R) / 80));
    c.textAlign = 'center';
    c.textBaseline = 'top';
    c.strokeStyle = 'rgba(255,255,255,0.07)';
    c.lineWidth = 1;
    for (const v of ticks) {
      const x = Math.round(this.X(v)) + 0.5;
      if (x < L || x > w - R) continue;
      c.beginPath();
      c.moveTo(x, top - 3);
      c.lineTo(x, h - 4);
      c.stroke();
      c.fillStyle = '#7f8c99';
      // h:mm:ss on long runs; seconds when zoomed in below a minute per tick.
      c.fillText(ticks.length > 1 && ticks[1] - ticks[0] >= 60 ? fmtClock(v) : `${tickLabel(v, ticks)} s`, x, 3);
    }
    // Makespan marker.
    const xm = this.X(m.makespan);
    if (xm >= L && xm <= w - R) {
      c.strokeStyle = 'rgba(255,255,255,0.35)';
      c.setLineDash([2, 3]);
      c.beginPath();
      c.moveTo(xm + 0.5, top);
      c.lineTo(xm + 0.5, h - 4);
      c.stroke();
      c.setLineDash([]);
    }
    c.save();
    c.beginPath();
    c.rect(L, top, w - L - R, h - top);
    c.clip();
    // Bars.
    let count = 0;
    const bh = rowH - 5;
    for (const o of m.occupancy) {
      if (o.end < this.t0 || o.start > this.t1) continue;
      const x0 = this.X(o.start);
      const x1 = Math.max(x0 + 1.5, this.X(o.end));
      const y = top + o.robot * rowH + 2.5;
      c.fillStyle = m.regions[o.region].color;
      c.fillRect(x0, y, x1 - x0, bh);
      if (o.overlap) {
        c.fillStyle = overlapHatch;
        for (const seg of o.overlapSegs) {
          const a = this.X(seg.start);
          c.fillRect(a, y, Math.max(1.5, this.X(seg.end) - a), bh);
        }
        c.strokeStyle = OVERLAP_COLOR;
        c.lineWidth = 1.5;
        c.strokeRect(x0 - 0.5, y - 0.5, x1 - x0 + 1, bh + 1);
      }
      count++;
    }
    // Events in their robot's row: waits hatched in the wait colour, deadlocks red.
    let marks = 0;
    for (const e of m.events) {
      if (e.end < this.t0 || e.time > this.t1) continue;
      const y = top + e.robot * rowH + 1;
      const x0 = this.X(e.time);
      if (e.kind === 'wait' || e.kind === 'interlock_wait') {
        // The lower half of the row, so the region bars above stay readable.
        c.fillStyle = e.kind === 'wait' ? waitHatch : interlockHatch;
        c.fillRect(x0, y + (rowH - 2) / 2, Math.max(2, this.X(e.end) - x0), (rowH - 2) / 2);
      } else {
        c.fillStyle = DEADLOCK_COLOR;
        c.fillRect(x0 - 1.5, y - 1, 3, rowH);
        c.beginPath();
        c.moveTo(x0 - 5, y - 1);
        c.lineTo(x0 + 5, y - 1);
        c.lineTo(x0, y + 5);
        c.fill();
      }
      marks++;
    }
    this.eventMarks = marks;
    this.arrowCount = this.drawInterlocks(c);
    // Gaps between consecutive intervals of different robots on a region.
    if (this.showGaps) {
      // A thin connector from the end of the earlier bar to the start of the
      // later one, labelled with the gap in s where there is room. Overlaps
      // (negative gaps) are already hatched, so only the minimum gets a label.
      c.font = '9px system-ui, sans-serif';
      c.textAlign = 'center';
      c.textBaseline = 'middle';
      const placed = [];
      const sorted = [...m.gaps].sort((p, q) => (p === m.minGap ? -1 : q === m.minGap ? 1 : p.gap - q.gap));
      for (const g of sorted) {
        // Only the region in focus: all regions at once are a tangle.
        if (this.focusRegion != null && g.region !== this.focusRegion) continue;
        if (g.to < this.t0 || g.from > this.t1) continue;
        const isMin = g === m.minGap;
        const xa = this.X(g.from);
        const xb = this.X(g.to);
        const ya = top + g.earlier * rowH + rowH / 2;
        const yb = top + g.later * rowH + rowH / 2;
        c.strokeStyle = isMin ? '#ffffff' : m.regions[g.region].color;
        c.globalAlpha = isMin ? 1 : 0.55;
        c.lineWidth = isMin ? 1.8 : 1;
        c.beginPath();
        c.moveTo(xa, ya);
        c.lineTo(xb, yb);
        c.stroke();
        const text = `${isMin ? 'min ' : ''}${g.gap.toFixed(0)} s`;
        const tw = c.measureText(text).width + 4;
        const lx = (xa + xb) / 2;
        const ly = (ya + yb) / 2;
        const box = [lx - tw / 2, ly - 6, lx + tw / 2, ly + 6];
        const free = !placed.some((p) => box[0] < p[2] && p[0] < box[2] && box[1] < p[3] && p[1] < box[3]);
        if ((Math.abs(xb - xa) > tw || isMin) && free) {
          placed.push(box);
          c.globalAlpha = 1;
          c.fillStyle = 'rgba(20,26,33,0.85)';
          c.fillRect(box[0], box[1], tw, 12);
          c.fillStyle = isMin ? '#ffffff' : m.regions[g.region].color;
          c.fillText(text, lx, ly + 0.5);
        }
        c.globalAlpha = 1;
      }
    }
    c.restore();
    this.barCount = count;
  }

  /**
   * The interlocks of the robot in focus as arrows from the releasing step
   * (the other robot's row, when the latch held) to the waiting step (the
   * focus robot's row, when it started): solid for the latch that held the
   * step back, thin otherwise; the robot's own releases to others faint.
   *
   * @param {CanvasRenderingContext2D} c
   * @returns {number} the arrows drawn
   */
  drawInterlocks(c) {
    const m = this.model;
    const f = this.focusRobot;
    if (f == null || !m.interlocks.length) return 0;
    const { top, rowH } = this;
    let n = 0;
    this.arrows = [];
    c.strokeStyle = INTERLOCK_COLOR;
    c.fillStyle = INTERLOCK_COLOR;
    for (const l of m.interlocks) {
      if (l.robot !== f && l.from !== f) continue;
      if (Math.max(l.released, l.start) < this.t0 || Math.min(l.released, l.start) > this.t1) continue;
      const xa = this.X(l.released);
      const ya = top + l.from * rowH + rowH / 2;
      const xb = this.X(l.start);
      const yb = top + l.robot * rowH + rowH / 2;
      c.globalAlpha = l.robot === f ? 1 : 0.4;
      c.lineWidth = l.held ? 1.8 : 1;
      c.beginPath();
      c.moveTo(xa, ya);
      c.lineTo(xb, yb);
      c.stroke();
      // The head at the waiting step, pointing along the arrow.
      const ang = Math.atan2(yb - ya, xb - xa);
      c.beginPath();
      c.moveTo(xb, yb);
      c.lineTo(xb - 6 * Math.cos(ang - 0.45), yb - 6 * Math.sin(ang - 0.45));
      c.lineTo(xb - 6 * Math.cos(ang + 0.45), yb - 6 * Math.sin(ang + 0.45));
      c.fill();
      c.beginPath();
      c.arc(xa, ya, 1.8, 0, Math.PI * 2);
      c.fill();
      this.arrows.push({ interlock: l, xa, ya, xb, yb });
      n++;
    }
    c.globalAlpha = 1;
    return n;
  }

  /** Blits the bars and draws the current-time line; keeps the line in view when following. */
  draw(t, follow) {
    if (!this.model || !this.w) return;
    if (follow && (t < this.t0 || t > this.t1)) {
      const span = this.t1 - this.t0;
      this.setWindow(t - span * 0.1, t + span * 0.9);
    }
    const c = this.ctx;
    c.setTransform(1, 0, 0, 1, 0, 0);
    c.drawImage(this.layer, 0, 0);
    const dpr = window.devicePixelRatio || 1;
    c.setTransform(dpr, 0, 0, dpr, 0, 0);
    const x = Math.round(this.X(t)) + 0.5;
    if (x >= this.L - 1 && x <= this.w - this.R + 1) {
      c.strokeStyle = '#ffffff';
      c.lineWidth = 1.5;
      c.beginPath();
      c.moveTo(x, this.top - 4);
      c.lineTo(x, this.h - 2);
      c.stroke();
      c.fillStyle = '#ffffff';
      c.beginPath();
      c.moveTo(x - 4, this.top - 8);
      c.lineTo(x + 4, this.top - 8);
      c.lineTo(x, this.top - 3);
      c.fill();
    }
  }

  /** Wheel: zoom around the cursor; shift+wheel: pan. */
  onWheel(e) {
    if (!this.model) return;
    e.preventDefault();
    const span = this.t1 - this.t0;
    if (e.shiftKey) this.setWindow(this.t0 + (e.deltaY / 500) * span, this.t1 + (e.deltaY / 500) * span);
    else this.zoom(Math.exp(e.deltaY * 0.0015), this.T(e.offsetX));
    this.onChange?.();
  }

  /** Starts a drag (pan) or a click (seek). */
  onDown(e) {
    this.drag = { x: e.offsetX, t0: this.t0, t1: this.t1, moved: false };
    this.canvas.setPointerCapture?.(e.pointerId);
  }

  /** Pans while dragging; otherwise shows the bar under the cursor. */
  onMove(e) {
    if (!this.model) return;
    if (this.drag) {
      const dx = e.offsetX - this.drag.x;
      if (Math.abs(dx) > 3) this.drag.moved = true;
      if (this.drag.moved) {
        const dt = (dx / (this.w - this.L - this.R)) * (this.drag.t1 - this.drag.t0);
        this.setWindow(this.drag.t0 - dt, this.drag.t1 - dt);
        this.onChange?.();
      }
      return;
    }
    const text = this.tipText(e.offsetX, e.offsetY);
    if (!text) {
      this.tip.hidden = true;
      return;
    }
    this.tip.textContent = text;
    this.tip.hidden = false;
    placeTip(this.tip, e.clientX, e.clientY);
  }

  /** The tooltip text for the point (x, y) of the chart: an event, else a bar; null for nothing. */
  tipText(x, y) {
    const m = this.model;
    const arrow = this.arrowAt(x, y);
    if (arrow) return interlockText(m, arrow.interlock);
    const row = Math.floor((y - this.top) / this.rowH);
    const t = this.T(x);
    const tol = (3 / (this.w - this.L - this.R)) * (this.t1 - this.t0);
    const ev = m.events.find((v) => v.robot === row && v.time - tol <= t && t <= v.end + tol);
    if (ev) return eventText(m, ev);
    const o = m.occByRobot[row]?.find((b) => b.start - tol <= t && t <= b.end + tol);
    if (!o) return null;
    const reg = m.regions[o.region];
    const seg = o.overlapSegs.find((v) => v.start - tol <= t && t <= v.end + tol);
    const who = m.robots[o.robot].id;
    const head = `${who} in ${reg.id}${reg.robots.length ? ` (${reg.robots.join('–')})` : ''}: ${fmtClock(o.start)}–${fmtClock(o.end)} (${fmt(o.start)}–${fmt(o.end)} s, ${fmt(o.end - o.start)} s)`;
    return seg
      ? `${head}\noverlap: ${who} and ${m.robots[seg.partner].id} both in ${reg.id}, ${fmt(seg.start)}–${fmt(seg.end)} s`
      : head;
  }

  /**
   * The interlock arrow within 4 px of (x, y), the nearest; null for none.
   *
   * @param {number} x
   * @param {number} y
   */
  arrowAt(x, y) {
    /** @type {typeof this.arrows[number] | null} */
    let best = null;
    let bd = 4;
    for (const a of this.arrows) {
      const dx = a.xb - a.xa;
      const dy = a.yb - a.ya;
      const len2 = dx * dx + dy * dy;
      const f = len2 > 0 ? Math.min(1, Math.max(0, ((x - a.xa) * dx + (y - a.ya) * dy) / len2)) : 0;
      const d = Math.hypot(x - (a.xa + f * dx), y - (a.ya + f * dy));
      if (d <= bd) {
        bd = d;
        best = a;
      }
    }
    return best;
  }

  /** Ends a drag; a click without movement seeks to that time. */
  onUp(e) {
    const d = this.drag;
    this.drag = null;
    if (d && !d.moved && e.offsetX >= this.L) this.onSeek(this.T(e.offsetX));
  }
}

/**
 * A tile of diagonal hatch: overlaps of two robots in one region, waits.
 *
 * @param {string} line the hatch colour
 * @param {string} ground the translucent background
 */
function hatchTile(line, ground) {
  const p = document.createElement('canvas');
  p.width = p.height = 6;
  const c = context2d(p);
  c.fillStyle = ground;
  c.fillRect(0, 0, 6, 6);
  c.strokeStyle = line;
  c.lineWidth = 1.5;
  c.beginPath();
  c.moveTo(0, 6);
  c.lineTo(6, 0);
  c.stroke();
  return p;
}

/**
 * The tooltip of an interlock arrow: who waits for whom, at which step and
 * latch, when the latch held and when the step started, and whether the latch
 * held it back.
 *
 * @param {any} m the trace model
 * @param {import('../model/trace-model.js').TraceInterlock} l
 */
export function interlockText(m, l) {
  const waiting = m.robots[l.robot].id;
  const releasing = m.robots[l.from].id;
  const held = l.held
    ? 'this latch held the step back: the step started when it was released'
    : 'released before the step was due: it did not hold the step back';
  return `interlock: ${waiting} step ${l.step} waits for ${releasing} step ${l.fromStep} at ${fmt(l.progress * 100, 1)} %\nreleased ${fmtClock(l.released)} (${fmt(l.released, 1)} s) · ${waiting}'s step started ${fmtClock(l.start)} (${fmt(l.start, 1)} s)\n${held}`;
}

/**
 * A one-line description of an event: what, who, with whom, when, how long.
 *
 * @param {any} m the trace model
 * @param {any} e one of m.events
 */
export function eventText(m, e) {
  const who = m.robots[e.robot].id;
  const partners = e.partners.join(', ') || '?';
  const when = `${fmtClock(e.time)} (${fmt(e.time, 1)} s)`;
  if (e.kind === 'deadlock')
    return `deadlock at ${when}: ${who} let through past ${partners}, ${fmt(e.duration)} s${e.weld ? ` · weld ${e.weld}` : ''}`;
  if (e.kind === 'interlock_wait') {
    const l = e.latch;
    const latch = l ? `${m.robots[l.from].id} step ${l.fromStep} at ${fmt(l.progress * 100, 1)} %` : partners;
    return `${who} waits ${fmt(e.duration)} s for interlock ${latch} from ${when}${e.weld ? ` · before weld ${e.weld}` : ''}`;
  }
  return `${who} waits ${fmt(e.duration)} s for ${partners} from ${when}${e.weld ? ` · before weld ${e.weld}` : ''}`;
}

/**
 * Puts a fixed-position tooltip next to the pointer, inside the viewport.
 *
 * @param {HTMLElement} tip
 * @param {number} x client x
 * @param {number} y client y
 */
export function placeTip(tip, x, y) {
  const r = tip.getBoundingClientRect();
  const vw = document.documentElement.clientWidth;
  const vh = document.documentElement.clientHeight;
  let left = x + 12;
  let top = y + 14;
  if (left + r.width > vw - 4) left = Math.max(4, x - 12 - r.width);
  if (top + r.height > vh - 4) top = Math.max(4, y - 14 - r.height);
  tip.style.left = `${left}px`;
  tip.style.top = `${top}px`;
}

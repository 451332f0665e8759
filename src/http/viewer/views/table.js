// @ts-check
import { BOTTLENECK_COLOR, DEADLOCK_COLOR, DOWN_COLOR, INTERLOCK_COLOR, OVERLAP_COLOR, WAIT_COLOR, WELD_ACTIVE_COLOR, WELD_DONE_BEFORE_ALPHA, WELD_DONE_COLOR, WELD_TODO_COLOR } from '../constants.js';
import { frameColor } from '../model/robot-state.js';
import { context2d, fitCanvas } from '../util/dom.js';
import { clamp, fmtClock, int, niceTicks, tickLabel, upperBound } from '../util/num.js';

/**
 * Draws the table to scale: a static layer (table, reach, regions,
 * workpieces, welds to do) rendered once per size, a "done" layer (static +
 * finished welds) rebuilt only when the number of finished welds changes,
 * and per frame the active regions, welds in progress, robots and labels.
 */
export class TableView {
  /** Binds the view to its visible canvas. */
  constructor(canvas) {
    this.canvas = canvas;
    this.ctx = context2d(canvas);
    this.staticLayer = document.createElement('canvas');
    this.doneLayer = document.createElement('canvas');
    this.doneCount = -1;
    this.drawn = false;
    this.model = null;
    this.bottleneck = new Set();
    this.layers = { reach: true, regions: true, labels: true };
    this.w = 0;
    this.h = 0;
    this.dpr = window.devicePixelRatio || 1;
    // World → screen: scale (px per mm), origin, the table's height (mm), a robot square's side (px).
    this.s = 1;
    this.ox = 0;
    this.oy = 0;
    this.tableH = 0;
    this.sq = 12;
    /** Robots in each boundary region at the frame's time. */
    this.regionCounts = new Int32Array(0);
    /** @type {number | null} the robot whose interlocks are drawn as arrows */
    this.focusRobot = null;
    /** Interlock arrows drawn in the last frame. */
    this.arrowCount = 0;
    /** @type {{id: string, color: string, alpha: number}[]} the welds drawn done before t0 */
    this.doneBeforeDrawn = [];
    /** @type {string[]} the robots drawn greyed (down) in the last frame */
    this.downDrawn = [];
  }

  /** Sets the trace to draw; the layers are rebuilt on the next resize/draw. */
  setModel(model) {
    this.model = model;
    this.regionCounts = new Int32Array(model.regions.length);
    /** @type {Set<number>} robots whose completion is the makespan */
    this.bottleneck = new Set(model.figures.filter((f) => f.bottleneck).map((f) => f.robot));
    this.drawn = false;
    this.rebuild();
  }

  /** Resizes to w×h CSS pixels and rebuilds the cached layers. */
  resize(w, h) {
    w = Math.max(50, Math.floor(w));
    h = Math.max(50, Math.floor(h));
    if (w === this.w && h === this.h) return;
    this.w = w;
    this.h = h;
    this.dpr = window.devicePixelRatio || 1;
    fitCanvas(this.canvas, w, h);
    this.rebuild();
  }

  /** World → screen transform for the current size, then the static layer. */
  rebuild() {
    const m = this.model;
    if (!m || !this.w) return;
    // Room for the mm tick labels left and below, the title above.
    const pl = 40;
    const pr = 14;
    const pt = 22;
    const pb = 22;
    this.s = Math.min((this.w - pl - pr) / m.W, (this.h - pt - pb) / m.H);
    this.tableH = m.H;
    this.ox = pl + (this.w - pl - pr - m.W * this.s) / 2;
    this.oy = pt + (this.h - pt - pb - m.H * this.s) / 2;
    this.sq = clamp(360 * this.s, 12, 24);
    for (const c of [this.staticLayer, this.doneLayer]) {
      c.width = this.canvas.width;
      c.height = this.canvas.height;
    }
    this.drawStatic();
    this.doneCount = -1;
  }

  /** Screen x of world x. */
  X(x) {
    return this.ox + x * this.s;
  }

  /** Screen y of world y (y grows upwards on the table). */
  Y(y) {
    return this.oy + (this.tableH - y) * this.s;
  }

  /** Renders the static layer: table, grid, reach, regions, workpieces, welds to do. */
  drawStatic() {
    const m = this.model;
    const c = context2d(this.staticLayer);
    c.setTransform(this.dpr, 0, 0, this.dpr, 0, 0);
    c.clearRect(0, 0, this.w, this.h);
    const x0 = this.X(0);
    const y0 = this.Y(m.H);
    const tw = m.W * this.s;
    const th = m.H * this.s;
    c.fillStyle = '#1a222b';
    c.fillRect(x0, y0, tw, th);
    // Grid and mm ticks.
    c.font = '10px system-ui, sans-serif';
    c.fillStyle = '#7f8c99';
    c.strokeStyle = 'rgba(255,255,255,0.05)';
    c.lineWidth = 1;
    const xt = niceTicks(0, m.W, Math.max(2, tw / 90));
    const yt = niceTicks(0, m.H, Math.max(2, th / 60));
    c.textAlign = 'center';
    c.textBaseline = 'top';
    for (const v of xt) {
      const x = Math.round(this.X(v)) + 0.5;
      c.beginPath();
      c.moveTo(x, y0);
      c.lineTo(x, y0 + th);
      c.stroke();
      c.fillText(tickLabel(v, xt), x, y0 + th + 3);
    }
    c.textAlign = 'right';
    c.textBaseline = 'middle';
    for (const v of yt) {
      const y = Math.round(this.Y(v)) + 0.5;
      c.beginPath();
      c.moveTo(x0, y);
      c.lineTo(x0 + tw, y);
      c.stroke();
      c.fillText(tickLabel(v, yt), x0 - 3, y);
    }
    c.textAlign = 'left';
    c.textBaseline = 'bottom';
    c.fillText(`${m.name} — ${int(m.W)} × ${int(m.H)} mm`, x0, y0 - 4);
    c.strokeStyle = '#90a4ae';
    c.lineWidth = 1.5;
    c.strokeRect(x0, y0, tw, th);

    // Reach rectangles (faint, dashed).
    if (this.layers.reach) {
      c.setLineDash([4, 4]);
      c.lineWidth = 1;
      c.globalAlpha = 0.45;
      for (const r of m.robots) {
        if (!r.reachMin || !r.reachMax) continue;
        c.strokeStyle = r.color;
        c.strokeRect(
          this.X(r.reachMin[0]) + 0.5,
          this.Y(r.reachMax[1]) + 0.5,
          (r.reachMax[0] - r.reachMin[0]) * this.s,
          (r.reachMax[1] - r.reachMin[1]) * this.s,
        );
      }
      c.globalAlpha = 1;
      c.setLineDash([]);
    }
    // Boundary regions (faint fill in the Gantt colour).
    if (this.layers.regions) {
      c.font = '9px system-ui, sans-serif';
      c.textAlign = 'center';
      c.textBaseline = 'middle';
      for (const b of m.regions) {
        if (!b.min || !b.max) continue;
        const rx = this.X(b.min[0]);
        const ry = this.Y(b.max[1]);
        const rw = (b.max[0] - b.min[0]) * this.s;
        const rh = (b.max[1] - b.min[1]) * this.s;
        c.globalAlpha = 0.07;
        c.fillStyle = b.color;
        c.fillRect(rx, ry, rw, rh);
        c.globalAlpha = 0.3;
        c.strokeStyle = b.color;
        c.strokeRect(rx + 0.5, ry + 0.5, rw, rh);
        c.globalAlpha = 1;
        if (this.layers.labels && rw > 14 && rh > 10) {
          // Light text on a dark plate: readable on any region colour.
          const tw = c.measureText(b.id).width + 4;
          c.fillStyle = 'rgba(15,20,26,0.75)';
          c.fillRect(rx + rw / 2 - tw / 2, ry + rh / 2 - 6, tw, 12);
          c.fillStyle = '#eef3f6';
          c.fillText(b.id, rx + rw / 2, ry + rh / 2);
        }
        c.globalAlpha = 1;
      }
    }
    // Workpieces.
    c.font = '10px system-ui, sans-serif';
    c.textAlign = 'left';
    c.textBaseline = 'top';
    for (const w of m.workpieces) {
      if (!w.min || !w.max) continue;
      const rx = this.X(w.min[0]);
      const ry = this.Y(w.max[1]);
      const rw = Math.max(1, (w.max[0] - w.min[0]) * this.s);
      const rh = Math.max(1, (w.max[1] - w.min[1]) * this.s);
      c.fillStyle = 'rgba(84,110,122,0.22)';
      c.fillRect(rx, ry, rw, rh);
      c.strokeStyle = '#8fa4b3';
      c.lineWidth = 1.2;
      c.strokeRect(rx, ry, rw, rh);
      if (this.layers.labels) {
        c.fillStyle = '#b0bec5';
        // Inside the top-left corner, or above a workpiece too thin for it.
        c.fillText(w.id, rx + 3, rh > 16 && rw > 20 ? ry + 2 : ry - 13);
      }
    }
    // Welds to do, with a direction arrow; home positions.
    // Welds to do in their robot's colour; shared (band) welds with a white diamond at the middle.
    for (const w of m.welds) {
      const ri = w.robot == null ? undefined : m.robotIndex.get(String(w.robot));
      c.globalAlpha = 0.8;
      this.drawWeld(c, w, ri == null ? WELD_TODO_COLOR : m.robots[ri].color, 1.6);
      c.globalAlpha = 1;
      if (w.shared) {
        const x = this.X((w.sx + w.ex) / 2);
        const y = this.Y((w.sy + w.ey) / 2);
        c.fillStyle = '#ffffff';
        c.beginPath();
        c.moveTo(x, y - 3.5);
        c.lineTo(x + 3.5, y);
        c.lineTo(x, y + 3.5);
        c.lineTo(x - 3.5, y);
        c.closePath();
        c.fill();
      }
    }
    // Welds done before a re-planned trace's t0: welded, dimmed.
    this.doneBeforeDrawn = [];
    c.globalAlpha = WELD_DONE_BEFORE_ALPHA;
    for (const w of m.doneBefore) {
      this.drawWeld(c, w, WELD_DONE_COLOR, 3);
      this.doneBeforeDrawn.push({ id: w.id, color: WELD_DONE_COLOR, alpha: WELD_DONE_BEFORE_ALPHA });
    }
    c.globalAlpha = 1;
    c.fillStyle = 'rgba(255,255,255,0.35)';
    for (const r of m.robots) {
      c.beginPath();
      c.arc(this.X(r.home[0]), this.Y(r.home[1]), 2, 0, Math.PI * 2);
      c.fill();
    }
  }

  /** Draws one weld line (or a spot weld) with its direction arrow. */
  drawWeld(c, w, color, width) {
    const x1 = this.X(w.sx);
    const y1 = this.Y(w.sy);
    const x2 = this.X(w.ex);
    const y2 = this.Y(w.ey);
    c.strokeStyle = color;
    c.fillStyle = color;
    c.lineWidth = width;
    const len = Math.hypot(x2 - x1, y2 - y1);
    if (len < 1) {
      c.beginPath();
      c.arc(x1, y1, 2.5, 0, Math.PI * 2);
      c.fill();
      return;
    }
    c.beginPath();
    c.moveTo(x1, y1);
    c.lineTo(x2, y2);
    c.stroke();
    if (len >= 10) {
      // Arrow head at the middle, pointing along the weld direction.
      const ux = (x2 - x1) / len;
      const uy = (y2 - y1) / len;
      const mx = (x1 + x2) / 2 + ux * 3;
      const my = (y1 + y2) / 2 + uy * 3;
      const a = 4.5;
      c.beginPath();
      c.moveTo(mx, my);
      c.lineTo(mx - ux * a * 1.6 - uy * a, my - uy * a * 1.6 + ux * a);
      c.lineTo(mx - ux * a * 1.6 + uy * a, my - uy * a * 1.6 - ux * a);
      c.closePath();
      c.fill();
    }
  }

  /** Rebuilds the done layer when the number of finished weld segments changed. */
  ensureDone(count) {
    if (count === this.doneCount) return;
    const m = this.model;
    const c = context2d(this.doneLayer);
    c.setTransform(1, 0, 0, 1, 0, 0);
    c.clearRect(0, 0, this.doneLayer.width, this.doneLayer.height);
    c.drawImage(this.staticLayer, 0, 0);
    c.setTransform(this.dpr, 0, 0, this.dpr, 0, 0);
    for (let i = 0; i < count; i++) {
      const seg = m.weldSegs[i];
      this.drawWeld(c, { sx: seg.fx, sy: seg.fy, ex: seg.tx, ey: seg.ty }, WELD_DONE_COLOR, 3);
    }
    this.doneCount = count;
  }

  /** Draws one frame at time t from the robot states. */
  draw(t, states) {
    const m = this.model;
    if (!m || !this.w) return;
    const c = this.ctx;
    this.ensureDone(upperBound(m.weldSegEnds, t));
    c.setTransform(1, 0, 0, 1, 0, 0);
    c.clearRect(0, 0, this.canvas.width, this.canvas.height);
    c.drawImage(this.doneLayer, 0, 0);
    c.setTransform(this.dpr, 0, 0, this.dpr, 0, 0);

    // Boundary regions in use now: region colour, red when two robots are in it.
    if (this.layers.regions && m.regions.length) {
      const counts = this.regionCounts;
      counts.fill(0);
      for (const o of m.occupancy) if (o.start <= t && t <= o.end) counts[o.region]++;
      for (let i = 0; i < counts.length; i++) {
        const b = m.regions[i];
        if (!counts[i] || !b.min || !b.max) continue;
        const rx = this.X(b.min[0]);
        const ry = this.Y(b.max[1]);
        const rw = (b.max[0] - b.min[0]) * this.s;
        const rh = (b.max[1] - b.min[1]) * this.s;
        c.globalAlpha = counts[i] > 1 ? 0.3 : 0.16;
        c.fillStyle = counts[i] > 1 ? OVERLAP_COLOR : b.color;
        c.fillRect(rx, ry, rw, rh);
        c.globalAlpha = 1;
        if (counts[i] > 1) {
          c.strokeStyle = OVERLAP_COLOR;
          c.lineWidth = 1.5;
          c.strokeRect(rx, ry, rw, rh);
        }
      }
    }

    // Welds in progress: the welded part so far.
    c.lineCap = 'round';
    for (let ri = 0; ri < states.length; ri++) {
      const s = states[ri];
      if (s.phase !== 'move' || s.kind !== 'weld') continue;
      const r = m.robots[ri];
      c.strokeStyle = WELD_ACTIVE_COLOR;
      c.lineWidth = 3.5;
      c.beginPath();
      c.moveTo(this.X(r.fx[s.motion]), this.Y(r.fy[s.motion]));
      c.lineTo(this.X(s.x), this.Y(s.y));
      c.stroke();
    }
    c.lineCap = 'butt';

    // Robots: body square (offset beside the weld while the torch is down), torch, frame.
    const sq = this.sq;
    const labels = [];
    if (!this.boxes || this.boxes.length !== states.length * 4) this.boxes = new Float32Array(states.length * 4);
    const boxes = this.boxes;
    c.font = `${sq >= 16 ? 10 : 9}px system-ui, sans-serif`;
    c.textAlign = 'center';
    c.textBaseline = 'middle';
    this.downDrawn.length = 0;
    for (let ri = 0; ri < states.length; ri++) {
      const s = states[ri];
      const r = m.robots[ri];
      const px = this.X(s.x);
      const py = this.Y(s.y);
      let bx = px;
      let by = py;
      if (s.torch > 0 && s.motion >= 0) {
        const off = sq * 1.05 * s.torch;
        bx = px + r.nx[s.motion] * off;
        by = py - r.ny[s.motion] * off;
        // Torch: a bar from the body to the weld point, with the arc while welding.
        c.strokeStyle = '#fff59d';
        c.lineWidth = 2.5;
        c.beginPath();
        c.moveTo(bx, by);
        c.lineTo(px, py);
        c.stroke();
        if (s.phase === 'move' && s.kind === 'weld') {
          c.fillStyle = 'rgba(255,255,200,0.35)';
          c.beginPath();
          c.arc(px, py, 6, 0, Math.PI * 2);
          c.fill();
          c.fillStyle = '#ffffff';
          c.beginPath();
          c.arc(px, py, 2.5, 0, Math.PI * 2);
          c.fill();
        }
      }
      const color = frameColor(s);
      const h = sq / 2;
      // A robot that is down is greyed out (dashed when lifted out of the way).
      if (s.down) {
        this.downDrawn.push(r.id);
        c.globalAlpha = 0.5;
      }
      c.fillStyle = s.down ? 'rgba(97,97,97,0.92)' : 'rgba(38,50,56,0.92)';
      c.fillRect(bx - h, by - h, sq, sq);
      c.strokeStyle = color;
      c.lineWidth = s.deadlock || s.phase === 'wait' || s.partnerOf ? 3.5 : 2.5;
      if (s.partnerOf || (s.down && r.absent)) c.setLineDash([3, 2]);
      c.strokeRect(bx - h, by - h, sq, sq);
      c.setLineDash([]);
      if (this.bottleneck.has(ri)) {
        // The bottleneck: a gold ring outside the frame.
        c.strokeStyle = BOTTLENECK_COLOR;
        c.lineWidth = 1.5;
        c.strokeRect(bx - h - 3, by - h - 3, sq + 6, sq + 6);
      }
      c.fillStyle = '#eceff1';
      c.fillText(r.id, bx, by + 0.5);
      c.globalAlpha = 1;
      boxes[ri * 4] = bx - h;
      boxes[ri * 4 + 1] = by - h;
      boxes[ri * 4 + 2] = bx + h;
      boxes[ri * 4 + 3] = by + h;
      if (s.deadlock)
        labels.push({
          ri,
          x: bx,
          y: by,
          color: DEADLOCK_COLOR,
          text: `DEADLOCK ${fmtClock(s.deadlock.time)} · ${s.deadlock.partners.join(', ')}`,
        });
      else if (s.down)
        labels.push({
          ri,
          x: bx,
          y: by,
          color: DOWN_COLOR,
          text: `down ${r.downUntil === Infinity ? 'for good' : `until ${fmtClock(r.downUntil)}`}${r.absent ? ' · absent' : ''}`,
        });
      else if (s.phase === 'wait')
        labels.push({
          ri,
          x: bx,
          y: by,
          color: WAIT_COLOR,
          text: `wait ${fmtClock(s.wait.since)}–${fmtClock(s.wait.until)} · ${s.wait.partners.join(', ')}`,
        });
    }
    this.arrowCount = this.drawInterlocks(c, t, boxes);
    this.drawLabels(c, labels, boxes, sq / 2);
    this.drawn = true;
  }

  /**
   * The interlocks of the robot in focus for its next step to start (the
   * one it waits before, or the step after its current one): an arrow from
   * each releasing robot to it, dashed until the latch holds.
   *
   * @param {CanvasRenderingContext2D} c
   * @param {number} t
   * @param {Float32Array} boxes the robots' screen boxes of this frame
   * @returns {number} the arrows drawn
   */
  drawInterlocks(c, t, boxes) {
    const m = this.model;
    const f = this.focusRobot;
    if (f == null || !m.interlocks.length) return 0;
    let next = Infinity;
    for (const l of m.interlocks) if (l.robot === f && l.start >= t && l.start < next) next = l.start;
    if (next === Infinity) return 0;
    const centre = (ri) => [(boxes[ri * 4] + boxes[ri * 4 + 2]) / 2, (boxes[ri * 4 + 1] + boxes[ri * 4 + 3]) / 2];
    const [xb, yb] = centre(f);
    const h = this.sq / 2 + 3;
    let n = 0;
    c.strokeStyle = INTERLOCK_COLOR;
    c.fillStyle = INTERLOCK_COLOR;
    c.lineWidth = 2;
    for (const l of m.interlocks) {
      if (l.robot !== f || l.start !== next) continue;
      const [xa, ya] = centre(l.from);
      const len = Math.hypot(xb - xa, yb - ya);
      c.setLineDash(t < l.released ? [5, 4] : []);
      if (len < 2 * h) {
        // Closer than a robot square: a bow over both squares, from the top of
        // the releasing robot's square to the top of the waiting robot's.
        const [sx, sy, cx, cy, ex, ey] = bowArrow(xa, ya, xb, yb, h);
        c.beginPath();
        c.moveTo(sx, sy);
        c.quadraticCurveTo(cx, cy, ex, ey);
        c.stroke();
        c.setLineDash([]);
        arrowHead(c, ex, ey, ex - cx, ey - cy);
        n++;
        continue;
      }
      const ux = (xb - xa) / len;
      const uy = (yb - ya) / len;
      const ex = xb - ux * h;
      const ey = yb - uy * h;
      c.beginPath();
      c.moveTo(xa + ux * h, ya + uy * h);
      c.lineTo(ex, ey);
      c.stroke();
      c.setLineDash([]);
      arrowHead(c, ex, ey, ux, uy);
      n++;
    }
    return n;
  }

  /**
   * Draws the wait/deadlock labels next to their robots, trying above, below,
   * right and left so that a label covers no robot and no other label.
   */
  drawLabels(c, labels, boxes, h) {
    if (!labels.length) return;
    c.font = '10px system-ui, sans-serif';
    c.textBaseline = 'middle';
    c.textAlign = 'left';
    const placed = [];
    const nb = boxes.length / 4;
    /** True when the rectangle overlaps a robot (other than ri) or a placed label. */
    const hits = (x0, y0, x1, y1, ri) => {
      for (let k = 0; k < nb; k++) {
        if (k === ri) continue;
        if (x0 < boxes[k * 4 + 2] && boxes[k * 4] < x1 && y0 < boxes[k * 4 + 3] && boxes[k * 4 + 1] < y1) return true;
      }
      return placed.some((p) => x0 < p[2] && p[0] < x1 && y0 < p[3] && p[1] < y1);
    };
    for (const l of labels) {
      const tw = c.measureText(l.text).width + 8;
      const lh = 14;
      const cands = [
        [l.x - tw / 2, l.y - h - 3 - lh],
        [l.x - tw / 2, l.y + h + 3],
        [l.x + h + 4, l.y - lh / 2],
        [l.x - h - 4 - tw, l.y - lh / 2],
        [l.x - tw / 2, l.y - h - 6 - 2 * lh],
        [l.x - tw / 2, l.y + h + 6 + lh],
      ].map(([x, y]) => [clamp(x, 2, this.w - tw - 2), clamp(y, this.oy + 1, this.h - lh - 2)]);
      const [x, y] = cands.find(([cx, cy]) => !hits(cx, cy, cx + tw, cy + lh, l.ri)) || cands[0];
      placed.push([x, y, x + tw, y + lh]);
      c.fillStyle = 'rgba(0,0,0,0.8)';
      c.fillRect(x, y, tw, lh);
      c.strokeStyle = l.color;
      c.lineWidth = 1;
      c.strokeRect(x + 0.5, y + 0.5, tw - 1, lh - 1);
      c.fillStyle = l.color;
      c.fillText(l.text, x + 4, y + lh / 2 + 0.5);
    }
  }

  /**
   * The weld whose line passes within 6 px of the canvas point (x, y), or null.
   *
   * @param {number} x CSS px
   * @param {number} y CSS px
   * @returns {number | null} its index in the model's welds
   */
  weldAt(x, y) {
    const m = this.model;
    if (!m || !this.s) return null;
    let best = null;
    let bd = 36;
    m.welds.forEach((w, i) => {
      const ax = this.X(w.sx);
      const ay = this.Y(w.sy);
      const dx = this.X(w.ex) - ax;
      const dy = this.Y(w.ey) - ay;
      const l2 = dx * dx + dy * dy;
      const f = l2 > 0 ? clamp(((x - ax) * dx + (y - ay) * dy) / l2, 0, 1) : 0;
      const d = (ax + f * dx - x) ** 2 + (ay + f * dy - y) ** 2;
      if (d < bd) {
        bd = d;
        best = i;
      }
    });
    return best;
  }

}

/**
 * The bow of an interlock arrow between two robots closer than a robot
 * square (`h` is half a square plus a margin): from the top edge of the
 * releasing robot's square (a) to the top edge of the waiting robot's (b),
 * bulging above both. Robots at one spot get a loop from the left half of the
 * top edge to its right half.
 *
 * @param {number} xa
 * @param {number} ya
 * @param {number} xb
 * @param {number} yb
 * @param {number} h
 * @returns {number[]} start x, y; control point x, y; end x, y (screen px, y down)
 */
export function bowArrow(xa, ya, xb, yb, h) {
  const side = xb >= xa ? 1 : -1;
  const sx = xa - (side * h) / 2;
  const ex = xb + (side * h) / 2;
  const sy = ya - h;
  const ey = yb - h;
  return [sx, sy, (sx + ex) / 2, Math.min(sy, ey) - 2 * h, ex, ey];
}

/**
 * A filled arrow head at (x, y) pointing along (dx, dy).
 *
 * @param {CanvasRenderingContext2D} c
 * @param {number} x
 * @param {number} y
 * @param {number} dx
 * @param {number} dy
 */
function arrowHead(c, x, y, dx, dy) {
  const len = Math.hypot(dx, dy) || 1;
  const ux = dx / len;
  const uy = dy / len;
  c.beginPath();
  c.moveTo(x, y);
  c.lineTo(x - 8 * ux + 4 * uy, y - 8 * uy - 4 * ux);
  c.lineTo(x - 8 * ux - 4 * uy, y - 8 * uy + 4 * ux);
  c.fill();
}

// @ts-check
import { drawAxes, drawEmpty } from './axes.js';
import { DEADLOCK_COLOR } from '../constants.js';
import { fitCanvas } from '../util/dom.js';
import { fmt, isNum, obj, pct } from '../util/num.js';

/**
 * The Pareto scatter: makespan (J) against robustness, the selected
 * generation's front (small, connected) and the final front (large,
 * numbered, clickable). Returns the screen positions of the final points.
 */
export function drawPareto(canvas, w, h, genFront, finalFront, robustnessLabel, hover, roles = new Map()) {
  const c = fitCanvas(canvas, w, h);
  const pts = [...genFront.map((p) => [p[0], p[1]]), ...finalFront.map((p) => [p.makespan, p.robustness])].filter(
    (p) => isNum(p[0]) && isNum(p[1]),
  );
  if (!pts.length) {
    drawEmpty(c, w, h, 'No front yet.');
    return [];
  }
  let x0 = Math.min(...pts.map((p) => p[0]));
  let x1 = Math.max(...pts.map((p) => p[0]));
  let y0 = Math.min(...pts.map((p) => p[1]));
  let y1 = Math.max(...pts.map((p) => p[1]));
  if (!(x1 > x0)) {
    x0 -= 1;
    x1 += 1;
  }
  if (!(y1 > y0)) {
    y0 -= 1;
    y1 += 1;
  }
  const px = (x1 - x0) * 0.06;
  const py = (y1 - y0) * 0.08;
  const a = drawAxes(c, w, h, {
    x0: x0 - px,
    x1: x1 + px,
    y0: y0 - py,
    y1: y1 + py,
    xLabel: 'makespan / J (s)',
    yLabel: robustnessLabel,
  });
  // The selected generation's front.
  const gf = genFront.filter((p) => isNum(p[0]) && isNum(p[1])).sort((p, q) => p[0] - q[0]);
  c.strokeStyle = 'rgba(38,198,218,0.6)';
  c.lineWidth = 1;
  c.beginPath();
  gf.forEach((p, i) => (i ? c.lineTo(a.x(p[0]), a.y(p[1])) : c.moveTo(a.x(p[0]), a.y(p[1]))));
  c.stroke();
  c.fillStyle = '#26c6da';
  for (const p of gf) {
    c.beginPath();
    c.arc(a.x(p[0]), a.y(p[1]), 3, 0, Math.PI * 2);
    c.fill();
  }
  // The final front.
  const out = [];
  c.font = '10px system-ui, sans-serif';
  c.textAlign = 'left';
  c.textBaseline = 'bottom';
  finalFront.forEach((p, i) => {
    if (!isNum(p.makespan) || !isNum(p.robustness)) return;
    const x = a.x(p.makespan);
    const y = a.y(p.robustness);
    out.push({ x, y, point: p });
    c.fillStyle = hover === i ? '#ffffff' : p.deadlocks > 0 ? DEADLOCK_COLOR : '#ffab40';
    c.beginPath();
    c.arc(x, y, hover === i ? 7 : 5.5, 0, Math.PI * 2);
    c.fill();
    c.strokeStyle = '#141a21';
    c.lineWidth = 1.5;
    c.stroke();
    c.fillStyle = '#ffe0b2';
    const role = roles.get(p.index ?? i);
    c.fillText(role ? `${p.index ?? i} ${role}` : String(p.index ?? i), x + 6, y - 3);
    if (role) {
      // The named schedules: a ring around the point.
      c.strokeStyle = '#ffffff';
      c.lineWidth = 1.5;
      c.beginPath();
      c.arc(x, y, 9, 0, Math.PI * 2);
      c.stroke();
    }
  });
  c.textAlign = 'right';
  c.textBaseline = 'top';
  c.fillStyle = '#26c6da';
  c.fillText('● front of the selected generation', a.L + a.pw - 4, a.T + 4);
  c.fillStyle = '#ffab40';
  c.fillText('● final front (click to play)', a.L + a.pw - 4, a.T + 18);
  return out;
}

/**
 * The final-front point nearest to (x, y) within 10 px, or null.
 *
 * @template {{ x: number, y: number }} P
 * @param {P[]} points
 * @param {number} x
 * @param {number} y
 * @returns {P | null}
 */
export function nearest(points, x, y) {
  /** @type {P | null} */
  let best = null;
  let bd = 100;
  for (const p of points) {
    const d = (p.x - x) ** 2 + (p.y - y) ** 2;
    if (d < bd) {
      bd = d;
      best = p;
    }
  }
  return best;
}

/** Tooltip text for a front point. */
export function pointTitle(p) {
  const mc = obj(p.monte_carlo);
  return (
    `schedule ${p.index}: makespan ${fmt(p.makespan)} s, deadlocks ${p.deadlocks ?? '—'}, robustness ${fmt(p.robustness, 2)}` +
    (isNum(mc.p95_makespan)
      ? `\nMonte Carlo: mean ${fmt(mc.mean_makespan)} s, p95 ${fmt(mc.p95_makespan)} s, added wait ${fmt(mc.mean_added_wait)} s, P(deadlock) ${pct(mc.deadlock_probability)}`
      : '') +
    '\nclick to play'
  );
}

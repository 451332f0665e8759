// @ts-check
import { drawAxes, drawEmpty } from './axes.js';
import { DEADLOCK_COLOR } from '../constants.js';
import { fitCanvas } from '../util/dom.js';
import { fmt, isNum } from '../util/num.js';

/** Best / mean / worst J per generation as lines (with optional log y). */
export function drawConvergence(canvas, records, w, h, log) {
  const c = fitCanvas(canvas, w, h);
  if (!records.length) {
    drawEmpty(c, w, h, 'Waiting for the first generation…');
    return;
  }
  const g0 = records[0].generation;
  const g1 = Math.max(records[records.length - 1].generation, g0 + 1);
  let lo = Infinity;
  let hi = -Infinity;
  for (const r of records) {
    if (isNum(r.best_objective)) lo = Math.min(lo, r.best_objective);
    if (isNum(r.mean_objective)) hi = Math.max(hi, r.mean_objective);
    if (isNum(r.best_objective)) hi = Math.max(hi, r.best_objective);
  }
  if (!isNum(lo)) {
    drawEmpty(c, w, h, 'No objective values yet.');
    return;
  }
  if (!(hi > lo)) hi = lo + Math.max(1, Math.abs(lo) * 0.01);
  const pad = (hi - lo) * 0.04;
  const useLog = log && lo > 0;
  const a = drawAxes(c, w, h, {
    x0: g0,
    x1: g1,
    y0: useLog ? lo * 0.98 : lo - pad,
    y1: hi + pad,
    xLabel: 'generation',
    yLabel: 'J (s)',
    yTransform: useLog ? Math.log : undefined,
  });
  c.save();
  c.beginPath();
  c.rect(a.L, a.T, a.pw, a.ph);
  c.clip();
  // Band from best to worst (clipped at the top).
  c.fillStyle = 'rgba(66,165,245,0.10)';
  c.beginPath();
  records.forEach((r, i) => {
    const x = a.x(r.generation);
    const y = a.y(isNum(r.worst_objective) ? Math.min(r.worst_objective, hi * 4) : r.best_objective);
    if (i) c.lineTo(x, y);
    else c.moveTo(x, y);
  });
  for (let i = records.length - 1; i >= 0; i--) c.lineTo(a.x(records[i].generation), a.y(records[i].best_objective));
  c.closePath();
  c.fill();
  /** Draws one series as a polyline. */
  const line = (key, color, width, dash) => {
    c.strokeStyle = color;
    c.lineWidth = width;
    c.setLineDash(dash || []);
    c.beginPath();
    let started = false;
    for (const r of records) {
      if (!isNum(r[key])) continue;
      const x = a.x(r.generation);
      const y = a.y(r[key]);
      if (started) c.lineTo(x, y);
      else c.moveTo(x, y);
      started = true;
    }
    c.stroke();
    c.setLineDash([]);
  };
  line('mean_objective', '#90a4ae', 1, [4, 3]);
  line('best_objective', '#ffd54f', 2);
  c.restore();
  const last = records[records.length - 1];
  c.font = '11px system-ui, sans-serif';
  c.textAlign = 'right';
  c.textBaseline = 'top';
  c.fillStyle = '#ffd54f';
  c.fillText(`best J ${fmt(last.best_objective)}`, a.L + a.pw - 4, a.T + 4);
  c.fillStyle = '#90a4ae';
  c.fillText('mean ┄  band: best–worst', a.L + a.pw - 4, a.T + 18);
}

/** The deadlocks of the best per generation, as a step line. */
export function drawDeadlocks(canvas, records, w, h) {
  const c = fitCanvas(canvas, w, h);
  const rs = records.filter((r) => isNum(r.best_deadlocks));
  if (!rs.length) {
    drawEmpty(c, w, h, 'deadlocks of the best: —');
    return;
  }
  const g0 = records[0].generation;
  const g1 = Math.max(records[records.length - 1].generation, g0 + 1);
  const hi = Math.max(1, ...rs.map((r) => r.best_deadlocks));
  const a = drawAxes(c, w, h, {
    x0: g0,
    x1: g1,
    y0: 0,
    y1: hi,
    yLabel: 'deadlocks',
    margin: { l: 58, r: 12, t: 8, b: 18 },
  });
  c.strokeStyle = DEADLOCK_COLOR;
  c.lineWidth = 1.8;
  c.beginPath();
  rs.forEach((r, i) => {
    const x = a.x(r.generation);
    const y = a.y(r.best_deadlocks);
    if (i) {
      c.lineTo(x, a.y(rs[i - 1].best_deadlocks));
      c.lineTo(x, y);
    } else c.moveTo(x, y);
  });
  c.lineTo(a.x(g1), a.y(rs[rs.length - 1].best_deadlocks));
  c.stroke();
  c.fillStyle = DEADLOCK_COLOR;
  c.font = '11px system-ui, sans-serif';
  c.textAlign = 'right';
  c.textBaseline = 'top';
  c.fillText(`deadlocks of the best: ${rs[rs.length - 1].best_deadlocks}`, a.L + a.pw - 4, a.T + 2);
}

// @ts-check
import { niceTicks, tickLabel } from '../util/num.js';

/**
 * Axes frame for a chart: returns the plot rectangle after drawing ticks and labels.
 *
 * @param {CanvasRenderingContext2D} c
 * @param {number} w
 * @param {number} h
 * @param {{x0: number, x1: number, y0: number, y1: number, xLabel?: string, yLabel?: string,
 *   yTransform?: (v: number) => number, margin?: {l: number, r: number, t: number, b: number}}} axes
 */
export function drawAxes(c, w, h, { x0, x1, y0, y1, xLabel, yLabel, yTransform, margin = { l: 58, r: 12, t: 12, b: 30 } }) {
  const L = margin.l;
  const T = margin.t;
  const pw = w - margin.l - margin.r;
  const ph = h - margin.t - margin.b;
  c.fillStyle = '#141a21';
  c.fillRect(0, 0, w, h);
  c.font = '10px system-ui, sans-serif';
  c.strokeStyle = 'rgba(255,255,255,0.08)';
  c.fillStyle = '#8796a5';
  c.lineWidth = 1;
  const xt = niceTicks(x0, x1, Math.max(2, pw / 80));
  c.textAlign = 'center';
  c.textBaseline = 'top';
  for (const v of xt) {
    const x = Math.round(L + ((v - x0) / (x1 - x0 || 1)) * pw) + 0.5;
    c.beginPath();
    c.moveTo(x, T);
    c.lineTo(x, T + ph);
    c.stroke();
    c.fillText(tickLabel(v, xt), x, T + ph + 4);
  }
  const ty0 = yTransform ? yTransform(y0) : y0;
  const ty1 = yTransform ? yTransform(y1) : y1;
  // y0 maps to the bottom and y1 to the top; y0 > y1 flips the axis.
  const yt = niceTicks(Math.min(y0, y1), Math.max(y0, y1), Math.max(2, ph / 40));
  c.textAlign = 'right';
  c.textBaseline = 'middle';
  for (const v of yt) {
    const tv = yTransform ? yTransform(v) : v;
    const y = Math.round(T + ph - ((tv - ty0) / (ty1 - ty0 || 1)) * ph) + 0.5;
    if (y < T - 1 || y > T + ph + 1) continue;
    c.beginPath();
    c.moveTo(L, y);
    c.lineTo(L + pw, y);
    c.stroke();
    c.fillText(tickLabel(v, yt), L - 4, y);
  }
  c.textAlign = 'center';
  c.textBaseline = 'bottom';
  if (xLabel) c.fillText(xLabel, L + pw / 2, h - 1);
  if (yLabel) {
    c.save();
    c.translate(11, T + ph / 2);
    c.rotate(-Math.PI / 2);
    c.textBaseline = 'middle';
    c.fillText(yLabel, 0, 0);
    c.restore();
  }
  c.strokeStyle = '#546e7a';
  c.strokeRect(L + 0.5, T + 0.5, pw, ph);
  return {
    L,
    T,
    pw,
    ph,
    x: (v) => L + ((v - x0) / (x1 - x0 || 1)) * pw,
    y: (v) => T + ph - (((yTransform ? yTransform(v) : v) - ty0) / (ty1 - ty0 || 1)) * ph,
  };
}

/** A placeholder message in an empty chart. */
export function drawEmpty(c, w, h, text) {
  c.fillStyle = '#141a21';
  c.fillRect(0, 0, w, h);
  c.fillStyle = '#7f8c99';
  c.font = '12px system-ui, sans-serif';
  c.textAlign = 'center';
  c.textBaseline = 'middle';
  c.fillText(text, w / 2, h / 2);
}

// @ts-check
import { drawAxes, drawEmpty } from './axes.js';
import { fitCanvas } from '../util/dom.js';
import { clamp, fmt, isNum, upperBound } from '../util/num.js';

/** Inferno-like colour stops for the rank heat map (0 = best). */
const HEAT_STOPS = [
  [252, 255, 164],
  [251, 155, 6],
  [237, 105, 37],
  [207, 68, 70],
  [165, 44, 96],
  [120, 28, 109],
  [74, 12, 107],
  [27, 12, 65],
  [0, 0, 4],
];

/** A 256-entry RGB lookup table over HEAT_STOPS. */
const HEAT_LUT = (() => {
  const lut = new Uint8Array(256 * 3);
  for (let i = 0; i < 256; i++) {
    const f = (i / 255) * (HEAT_STOPS.length - 1);
    const k = Math.min(HEAT_STOPS.length - 2, Math.floor(f));
    const u = f - k;
    for (let c = 0; c < 3; c++) lut[i * 3 + c] = Math.round(HEAT_STOPS[k][c] * (1 - u) + HEAT_STOPS[k + 1][c] * u);
  }
  return lut;
})();

/**
 * The population's ranked J per generation as a heat map: x = generation,
 * y = rank (best at the top), colour = J on a log-ish scale that resolves
 * the values close to the best.
 */
export function drawHeatmap(canvas, legendCanvas, records, w, h) {
  const c = fitCanvas(canvas, w, h);
  const ranked = records.filter((r) => Array.isArray(r.ranked) && r.ranked.length);
  if (!ranked.length) {
    drawEmpty(c, w, h, 'No ranked population values yet.');
    fitCanvas(legendCanvas, w, 22);
    return null;
  }
  let lo = Infinity;
  let hi = -Infinity;
  let maxLen = 0;
  for (const r of ranked) {
    maxLen = Math.max(maxLen, r.ranked.length);
    for (const v of r.ranked) {
      if (!isNum(v)) continue;
      if (v < lo) lo = v;
      if (v > hi) hi = v;
    }
  }
  if (!(hi > lo)) hi = lo + 1;
  const eps = Math.max((hi - lo) / 200, 1e-9);
  const denom = Math.log1p((hi - lo) / eps);
  /** The colour index (0 = best) of a J value. */
  const idx = (v) => (isNum(v) ? Math.round(clamp(Math.log1p((v - lo) / eps) / denom, 0, 1) * 255) : 255);
  const g0 = records[0].generation;
  const g1 = Math.max(records[records.length - 1].generation, g0 + 1);
  const a = drawAxes(c, w, h, {
    x0: g0,
    x1: g1,
    y0: maxLen,
    y1: 0,
    xLabel: 'generation',
    yLabel: 'rank (best on top)',
  });
  // Axis y0 > y1 makes rank 0 land on top.
  const dpr = window.devicePixelRatio || 1;
  const pw = Math.max(1, Math.round(a.pw * dpr));
  const ph = Math.max(1, Math.round(a.ph * dpr));
  const img = c.createImageData(pw, ph);
  const gens = ranked.map((r) => r.generation);
  for (let x = 0; x < pw; x++) {
    const g = g0 + ((x + 0.5) / pw) * (g1 - g0);
    const k = Math.max(0, upperBound(gens, g) - 1);
    const vals = ranked[k].ranked;
    const n = vals.length;
    for (let y = 0; y < ph; y++) {
      const v = vals[Math.min(n - 1, Math.floor(((y + 0.5) / ph) * n))];
      const ci = idx(v) * 3;
      const p = (y * pw + x) * 4;
      img.data[p] = HEAT_LUT[ci];
      img.data[p + 1] = HEAT_LUT[ci + 1];
      img.data[p + 2] = HEAT_LUT[ci + 2];
      img.data[p + 3] = 255;
    }
  }
  c.putImageData(img, Math.round(a.L * dpr) + 1, Math.round(a.T * dpr) + 1);
  // Colour legend.
  const lc = fitCanvas(legendCanvas, w, 22);
  lc.fillStyle = '#141a21';
  lc.fillRect(0, 0, w, 22);
  const lw = Math.max(10, w - 200);
  for (let i = 0; i < lw; i++) {
    const ci = Math.round((i / (lw - 1)) * 255) * 3;
    lc.fillStyle = `rgb(${HEAT_LUT[ci]},${HEAT_LUT[ci + 1]},${HEAT_LUT[ci + 2]})`;
    lc.fillRect(100 + i, 4, 1.5, 10);
  }
  lc.font = '10px system-ui, sans-serif';
  lc.fillStyle = '#b0bec5';
  lc.textBaseline = 'middle';
  lc.textAlign = 'right';
  lc.fillText(`J ${fmt(lo)}`, 96, 9);
  lc.textAlign = 'left';
  lc.fillText(`${fmt(hi)} (log scale)`, 104 + lw, 9);
  return { lo, hi, columns: ranked.length };
}

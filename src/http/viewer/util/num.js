// @ts-check
/**
 * True for a finite number.
 *
 * @param {unknown} v
 * @returns {v is number}
 */
export function isNum(v) {
  return typeof v === 'number' && Number.isFinite(v);
}

/** A number with fixed decimals, or an em dash when missing. */
export function fmt(v, digits = 1) {
  return isNum(v) ? v.toFixed(digits) : '—';
}

/** A fraction as a percentage, or an em dash. */
export function pct(v, digits = 1) {
  return isNum(v) ? `${(v * 100).toFixed(digits)} %` : '—';
}

/** An integer with thousands separators, or an em dash. */
export function int(v) {
  return isNum(v) ? Math.round(v).toLocaleString('en-US') : '—';
}

/** An ISO timestamp in local time, or an em dash. */
export function fmtDate(iso) {
  if (!iso) return '—';
  const d = new Date(iso);
  return Number.isNaN(d.getTime()) ? String(iso) : d.toLocaleString();
}

/** Clamps v into [lo, hi]. */
export function clamp(v, lo, hi) {
  return v < lo ? lo : v > hi ? hi : v;
}

/** First index i with arr[i] > x in a sorted numeric array. */
export function upperBound(arr, x) {
  let lo = 0;
  let hi = arr.length;
  while (lo < hi) {
    const mid = (lo + hi) >>> 1;
    if (arr[mid] <= x) lo = mid + 1;
    else hi = mid;
  }
  return lo;
}

/** First index i with arr[i] >= x in a sorted numeric array. */
export function lowerBound(arr, x) {
  let lo = 0;
  let hi = arr.length;
  while (lo < hi) {
    const mid = (lo + hi) >>> 1;
    if (arr[mid] < x) lo = mid + 1;
    else hi = mid;
  }
  return lo;
}

/** Round tick values (1, 2, 5 × 10^k) covering [min, max] with about `count` ticks. */
export function niceTicks(min, max, count) {
  if (!(max > min) || !(count > 0)) return [min];
  const raw = (max - min) / count;
  const mag = 10 ** Math.floor(Math.log10(raw));
  const norm = raw / mag;
  const step = (norm < 1.5 ? 1 : norm < 3.5 ? 2 : norm < 7.5 ? 5 : 10) * mag;
  const out = [];
  for (let v = Math.ceil(min / step) * step; v <= max + step * 1e-9; v += step)
    out.push(Math.abs(v) < step * 1e-9 ? 0 : v);
  return out;
}

/** A tick label: no decimals for large steps, some for small ones. */
export function tickLabel(v, ticks) {
  const step = ticks.length > 1 ? Math.abs(ticks[1] - ticks[0]) : Math.abs(v) || 1;
  const d = step >= 1 ? 0 : Math.min(6, Math.ceil(-Math.log10(step)));
  return v.toFixed(d);
}

/**
 * An [x, y] pair of numbers from a JSON value, or the fallback ([0, 0] when not given).
 *
 * @overload
 * @param {unknown} v
 * @param {number[]} [fallback]
 * @returns {number[]}
 */
/**
 * @overload
 * @param {unknown} v
 * @param {null} fallback
 * @returns {number[] | null}
 */
/**
 * @param {unknown} v
 * @param {number[] | null} [fallback]
 * @returns {number[] | null}
 */
export function pt(v, fallback = [0, 0]) {
  return Array.isArray(v) && isNum(+v[0]) && isNum(+v[1]) ? [+v[0], +v[1]] : fallback;
}

/** A number from a JSON value, or the fallback. */
export function numOr(v, fallback = 0) {
  const n = typeof v === 'string' ? Number(v) : v;
  return isNum(n) ? n : fallback;
}

/** The array itself, or an empty one. */
export function arr(v) {
  return Array.isArray(v) ? v : [];
}

/** The object itself, or an empty one. */
export function obj(v) {
  return v && typeof v === 'object' && !Array.isArray(v) ? v : {};
}

/** The first characters of an opaque id. */
export function shortId(id) {
  const s = String(id ?? '');
  return s.length > 12 ? `${s.slice(0, 10)}…` : s;
}

/**
 * A time in seconds as h:mm:ss (m:ss under an hour), or an em dash.
 *
 * @param {number} v seconds
 */
export function fmtClock(v) {
  if (!isNum(v)) return '—';
  const neg = v < 0;
  const t = Math.round(Math.abs(v));
  const h = Math.floor(t / 3600);
  const m = Math.floor((t % 3600) / 60);
  const s = t % 60;
  const mm = h ? String(m).padStart(2, '0') : String(m);
  return `${neg ? '−' : ''}${h ? `${h}:` : ''}${mm}:${String(s).padStart(2, '0')}`;
}

/**
 * Parses a typed time: seconds (`1225.6`), `m:ss` or `h:mm:ss`; null when it is none.
 *
 * @param {string} text
 * @returns {number | null}
 */
export function parseClock(text) {
  const t = String(text).trim().replace(/\s*s$/, '');
  if (/^\d+(\.\d+)?$/.test(t)) return Number(t);
  const m = /^(?:(\d+):)?(\d{1,2}):(\d{1,2}(?:\.\d+)?)$/.exec(t);
  if (!m) return null;
  const [h, mi, s] = [Number(m[1] ?? 0), Number(m[2]), Number(m[3])];
  if (mi >= 60 || s >= 60) return null;
  return h * 3600 + mi * 60 + s;
}

// weldpath built-in viewer.
//
// A hand-written single-page app, no build step and no dependencies: it is
// embedded into the binary with include_str! and served at /viewer.
//
// Pages (hash routes):
//   #/jobs                        job list, layout submission, cancel
//   #/jobs/{id}                   live convergence (SSE), result, Pareto front
//   #/jobs/{id}/play              playback + boundary-region Gantt of the best plan
//   #/jobs/{id}/schedules/{n}/play  the same for front schedule n of a robust job
//   #/file                        playback of a local trace file, no server job
//
// Tests drive the viewer through window.weldpathViewer (see the end of the
// file); they read state from the hooks, never from pixels.

'use strict';

// ─────────────────────────────────────────────────────────── constants ──

/** Frame colour of a robot per basic motion kind (the legend uses these). */
const KIND_COLORS = {
  approach: '#42a5f5',
  descend: '#ab47bc',
  sense: '#26c6da',
  weld: '#ffee58',
  ascend: '#7e57c2',
  retreat: '#a1887f',
  service: '#e0e0e0',
  return: '#66bb6a',
};
const WAIT_COLOR = '#ff9800';
const DEADLOCK_COLOR = '#ff1744';
const IDLE_COLOR = '#607d8b';
const WELD_TODO_COLOR = '#7d8fa3';
const WELD_DONE_COLOR = '#00e676';
const WELD_ACTIVE_COLOR = '#b9f6ca';
/** Motion kinds during which the torch is down at the weld. */
const TORCH_KINDS = new Set(['descend', 'sense', 'weld', 'ascend']);
const SPEEDS = [1, 10, 50, 200, 1000];
const DEFAULT_SPEED = 50;
/** How many frame times the ring buffer keeps. */
const FRAME_SAMPLES = 300;
const POLL_MS = 2000;
const TERMINAL = new Set(['succeeded', 'failed', 'cancelled']);
const TOKEN_KEY = 'weldpath.apiToken';

// ───────────────────────────────────────────────────────────── helpers ──

/** Shorthand for document.querySelector. */
const $ = (sel, root = document) => root.querySelector(sel);

/** Creates an element with attributes (class, text, on*, style, others) and children. */
function el(tag, attrs, ...children) {
  const e = document.createElement(tag);
  if (attrs) {
    for (const [k, v] of Object.entries(attrs)) {
      if (v == null || v === false) continue;
      if (k === 'class') e.className = v;
      else if (k === 'text') e.textContent = v;
      else if (k.startsWith('on') && typeof v === 'function') e.addEventListener(k.slice(2), v);
      else if (k === 'style' && typeof v === 'object') Object.assign(e.style, v);
      else e.setAttribute(k, v === true ? '' : String(v));
    }
  }
  for (const c of children.flat()) {
    if (c == null || c === false) continue;
    e.append(c instanceof Node ? c : String(c));
  }
  return e;
}

/** Replaces a node's children, skipping null/false entries (replaceChildren would print "null"). */
function fill(node, ...kids) {
  node.replaceChildren(...kids.flat().filter((k) => k != null && k !== false));
}

/** True for a finite number. */
function isNum(v) {
  return typeof v === 'number' && Number.isFinite(v);
}

/** A number with fixed decimals, or an em dash when missing. */
function fmt(v, digits = 1) {
  return isNum(v) ? v.toFixed(digits) : '—';
}

/** A fraction as a percentage, or an em dash. */
function pct(v, digits = 1) {
  return isNum(v) ? `${(v * 100).toFixed(digits)} %` : '—';
}

/** An integer with thousands separators, or an em dash. */
function int(v) {
  return isNum(v) ? Math.round(v).toLocaleString('en-US') : '—';
}

/** An ISO timestamp in local time, or an em dash. */
function fmtDate(iso) {
  if (!iso) return '—';
  const d = new Date(iso);
  return Number.isNaN(d.getTime()) ? String(iso) : d.toLocaleString();
}

/** Clamps v into [lo, hi]. */
function clamp(v, lo, hi) {
  return v < lo ? lo : v > hi ? hi : v;
}

/** First index i with arr[i] > x in a sorted numeric array. */
function upperBound(arr, x) {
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
function lowerBound(arr, x) {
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
function niceTicks(min, max, count) {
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
function tickLabel(v, ticks) {
  const step = ticks.length > 1 ? Math.abs(ticks[1] - ticks[0]) : Math.abs(v) || 1;
  const d = step >= 1 ? 0 : Math.min(6, Math.ceil(-Math.log10(step)));
  return v.toFixed(d);
}

/** Sizes a canvas to w×h CSS pixels (times devicePixelRatio) and returns its context in CSS pixels. */
function fitCanvas(canvas, w, h) {
  const dpr = window.devicePixelRatio || 1;
  const pw = Math.max(1, Math.round(w * dpr));
  const ph = Math.max(1, Math.round(h * dpr));
  if (canvas.width !== pw) canvas.width = pw;
  if (canvas.height !== ph) canvas.height = ph;
  canvas.style.width = `${w}px`;
  canvas.style.height = `${h}px`;
  const ctx = canvas.getContext('2d');
  ctx.setTransform(dpr, 0, 0, dpr, 0, 0);
  return ctx;
}

/** A distinct colour for the i-th boundary region (golden-angle hues). */
function regionColor(i) {
  return `hsl(${(i * 137.508 + 200) % 360}, 72%, 60%)`;
}

/** Resolves after ms milliseconds, or rejects when the signal aborts. */
function sleep(ms, signal) {
  return new Promise((resolve, reject) => {
    const t = setTimeout(resolve, ms);
    signal?.addEventListener(
      'abort',
      () => {
        clearTimeout(t);
        reject(new DOMException('aborted', 'AbortError'));
      },
      { once: true },
    );
  });
}

/** An [x, y] pair of numbers from a JSON value, or the fallback. */
function pt(v, fallback = [0, 0]) {
  return Array.isArray(v) && isNum(+v[0]) && isNum(+v[1]) ? [+v[0], +v[1]] : fallback;
}

/** A number from a JSON value, or the fallback. */
function numOr(v, fallback = 0) {
  const n = typeof v === 'string' ? Number(v) : v;
  return isNum(n) ? n : fallback;
}

/** The array itself, or an empty one. */
function arr(v) {
  return Array.isArray(v) ? v : [];
}

/** The object itself, or an empty one. */
function obj(v) {
  return v && typeof v === 'object' && !Array.isArray(v) ? v : {};
}

// ────────────────────────────────────────────────────────── API client ──

/** An HTTP error carrying the RFC 9457 problem details. */
class ApiError extends Error {
  /** Builds the error from a status and a (possibly partial) problem object. */
  constructor(status, problem = {}) {
    super(problem.detail || problem.title || `HTTP ${status}`);
    this.status = status;
    this.title = problem.title || `HTTP ${status}`;
    this.detail = problem.detail || '';
    this.type = problem.type || '';
    this.errors = Array.isArray(problem.errors) ? problem.errors : [];
  }
}

let apiToken = sessionStorage.getItem(TOKEN_KEY) || null;
let tokenPrompt = null;
let authDeclined = false;

/** Reads the problem body of a failed response (JSON or text). */
async function problemOf(res) {
  let body = {};
  try {
    const text = await res.text();
    try {
      body = JSON.parse(text);
    } catch {
      body = { title: `${res.status} ${res.statusText}`.trim(), detail: text.slice(0, 300) };
    }
  } catch {
    /* empty body */
  }
  return new ApiError(res.status, obj(body));
}

/**
 * Calls the API on this origin with the bearer token. On 401 it asks for the
 * token (one dialog shared by all callers) and retries. `raw` returns the
 * Response itself (for streams); otherwise the parsed JSON body.
 */
async function api(path, { method = 'GET', body, headers = {}, raw = false, signal } = {}) {
  for (let attempt = 0; attempt < 4; attempt++) {
    const h = new Headers(headers);
    if (apiToken) h.set('Authorization', `Bearer ${apiToken}`);
    let payload = body;
    if (body != null && typeof body !== 'string') payload = JSON.stringify(body);
    if (payload != null && !h.has('Content-Type')) h.set('Content-Type', 'application/json');
    if (!h.has('Accept')) h.set('Accept', 'application/json, application/problem+json');
    const res = await fetch(path, { method, headers: h, body: payload, signal });
    if (res.status === 401) {
      await askToken(apiToken ? 'The server rejected the token. Enter it again.' : null);
      continue;
    }
    if (raw) return res;
    if (!res.ok) throw await problemOf(res);
    if (res.status === 204) return null;
    const text = await res.text();
    if (!text) return null;
    try {
      return JSON.parse(text);
    } catch {
      throw new ApiError(res.status, { title: 'Bad response', detail: 'The server sent something that is not JSON.' });
    }
  }
  throw new ApiError(401, { title: 'Unauthorized', detail: 'The API token was not accepted.' });
}

/** Asks for the API token once (a shared promise); rejects when the user declines. */
function askToken(message) {
  if (authDeclined)
    return Promise.reject(
      new ApiError(401, { title: 'Unauthorized', detail: 'An API token is required. Use "Enter API token" above.' }),
    );
  if (!tokenPrompt) {
    tokenPrompt = showTokenDialog(message).finally(() => {
      tokenPrompt = null;
    });
  }
  return tokenPrompt;
}

/** Shows the token dialog; resolves when a token was entered and stored. */
function showTokenDialog(message) {
  return new Promise((resolve, reject) => {
    const dlg = $('#token-dialog');
    const input = $('#token-input');
    $('#token-message').textContent = message || 'This server needs an API token (Authorization: Bearer …).';
    input.value = '';
    /** Stores the token on OK; remembers a refusal on cancel/Escape. */
    const onClose = () => {
      dlg.removeEventListener('close', onClose);
      const token = input.value.trim();
      if (dlg.returnValue === 'ok' && token) {
        apiToken = token;
        sessionStorage.setItem(TOKEN_KEY, token);
        $('#auth-button').hidden = true;
        resolve(token);
      } else {
        authDeclined = true;
        $('#auth-button').hidden = false;
        reject(new ApiError(401, { title: 'Unauthorized', detail: 'An API token is required.' }));
      }
    };
    dlg.addEventListener('close', onClose);
    dlg.showModal();
    input.focus();
  });
}

/**
 * Reads a Server-Sent Events stream through fetch (so the Authorization
 * header is sent) and calls onEvent({event, data, id}) for every frame.
 * Resolves when the server ends the stream.
 */
async function readEventStream(path, { lastEventId, signal, onEvent, onRetry }) {
  const headers = { Accept: 'text/event-stream', 'Cache-Control': 'no-cache' };
  if (lastEventId != null && lastEventId !== '') headers['Last-Event-ID'] = String(lastEventId);
  const res = await api(path, { headers, raw: true, signal });
  if (!res.ok) throw await problemOf(res);
  if (!res.body) throw new ApiError(res.status, { title: 'No stream', detail: 'The response has no body.' });
  const reader = res.body.getReader();
  const decoder = new TextDecoder();
  let buf = '';
  let event = '';
  let data = [];
  let id = null;
  /** Handles one line of the stream, per the SSE parsing rules. */
  const line = (l) => {
    if (l === '') {
      if (data.length) onEvent({ event: event || 'message', data: data.join('\n'), id });
      event = '';
      data = [];
      return;
    }
    if (l[0] === ':') return;
    const c = l.indexOf(':');
    const field = c < 0 ? l : l.slice(0, c);
    let value = c < 0 ? '' : l.slice(c + 1);
    if (value[0] === ' ') value = value.slice(1);
    if (field === 'event') event = value;
    else if (field === 'data') data.push(value);
    else if (field === 'id' && !value.includes('\0')) id = value;
    else if (field === 'retry' && /^\d+$/.test(value)) onRetry?.(Number(value));
  };
  try {
    for (;;) {
      const { value, done } = await reader.read();
      if (done) break;
      buf += decoder.decode(value, { stream: true });
      let m;
      const re = /\r\n|\r|\n/g;
      let start = 0;
      while ((m = re.exec(buf)) !== null) {
        // A lone '\r' at the very end may be the first half of '\r\n'.
        if (m[0] === '\r' && m.index === buf.length - 1) break;
        line(buf.slice(start, m.index));
        start = m.index + m[0].length;
      }
      buf = buf.slice(start);
    }
    buf += decoder.decode();
    buf = buf.replace(/\r$/, '');
    if (buf) line(buf);
    line('');
  } finally {
    reader.releaseLock?.();
  }
}

/** Renders an API (or other) error as a message box with title, detail and field errors. */
function errorBox(err, context) {
  const box = el('div', { class: 'error-box', role: 'alert' });
  const title = err instanceof ApiError ? `${err.title}${err.status ? ` (${err.status})` : ''}` : null;
  box.append(el('strong', { text: [context, title].filter(Boolean).join(': ') || 'Error' }));
  const detail = err instanceof ApiError ? err.detail : String(err?.message ?? err);
  if (detail) box.append(el('div', { text: detail }));
  if (err instanceof ApiError && err.errors.length) {
    box.append(
      el(
        'ul',
        null,
        err.errors.map((e) => el('li', null, el('code', { text: e.path ?? '' }), ` ${e.message ?? ''}`)),
      ),
    );
  }
  return box;
}

// ───────────────────────────────────────────────────────── trace model ──

/**
 * Turns a weldpath-trace JSON into arrays ready for playback: per-robot
 * motion arrays (for binary search by time), weld segments sorted by end,
 * regions with colours, occupancy intervals with overlap marks and gaps,
 * and sorted lists of waits and deadlocks. Missing fields get defaults.
 */
function buildModel(input) {
  const trace = typeof input === 'string' ? JSON.parse(input) : input;
  if (!trace || typeof trace !== 'object' || Array.isArray(trace)) throw new Error('The trace is not a JSON object.');
  if (Array.isArray(trace.traceEvents))
    throw new Error('This is a Chrome trace (trace format "chrome"); open the "json" format instead.');
  if (trace.format != null && trace.format !== 'weldpath-trace')
    throw new Error(`Unknown trace format "${trace.format}" (expected "weldpath-trace").`);
  if (!Array.isArray(trace.motions)) throw new Error('The trace has no "motions" list; is it a weldpath json trace?');
  const cell = obj(trace.cell);
  const summary = obj(trace.summary);

  // Robots: the declared ones, then any that only appear in motions or occupancy.
  const robots = [];
  const robotIndex = new Map();
  /** Adds a robot (declared or discovered) and returns its index. */
  const addRobot = (id, src) => {
    if (robotIndex.has(id)) return robotIndex.get(id);
    const home = pt(src.home, null);
    robots.push({
      id,
      idx: robots.length,
      home,
      reachMin: pt(src.reach_min, null),
      reachMax: pt(src.reach_max, null),
      service: pt(src.service_position, null),
    });
    robotIndex.set(id, robots.length - 1);
    return robots.length - 1;
  };
  for (const r of arr(cell.robots)) if (r && r.id != null) addRobot(String(r.id), r);
  for (const m of trace.motions) if (m && m.robot != null) addRobot(String(m.robot), { home: m.from });
  for (const o of arr(trace.occupancy)) if (o && o.robot != null) addRobot(String(o.robot), {});

  // Welds.
  const welds = arr(cell.welds)
    .filter((w) => w && w.id != null)
    .map((w) => {
      const s = pt(w.start);
      const e = pt(w.end, s);
      let d = pt(w.direction, [e[0] - s[0], e[1] - s[1]]);
      const len = Math.hypot(d[0], d[1]);
      d = len > 0 ? [d[0] / len, d[1] / len] : [0, 0];
      return {
        id: String(w.id),
        workpiece: w.workpiece,
        sx: s[0],
        sy: s[1],
        ex: e[0],
        ey: e[1],
        dx: d[0],
        dy: d[1],
        robot: w.robot,
      };
    });
  const weldIndex = new Map(welds.map((w, i) => [w.id, i]));

  // Per-robot motion arrays, sorted by start.
  const per = robots.map(() => []);
  for (const m of trace.motions) if (m && m.robot != null) per[robotIndex.get(String(m.robot))].push(m);
  const weldSegs = [];
  const waits = [];
  let maxEnd = 0;
  robots.forEach((r, ri) => {
    const list = per[ri].sort((a, b) => numOr(a.start) - numOr(b.start));
    const n = list.length;
    r.n = n;
    r.start = new Float64Array(n);
    r.end = new Float64Array(n);
    r.fx = new Float64Array(n);
    r.fy = new Float64Array(n);
    r.tx = new Float64Array(n);
    r.ty = new Float64Array(n);
    r.wait = new Float64Array(n);
    r.nx = new Float32Array(n);
    r.ny = new Float32Array(n);
    r.kind = new Array(n);
    r.weld = new Int32Array(n);
    r.motions = list;
    if (!r.home) r.home = n ? pt(list[0].from) : [0, 0];
    list.forEach((m, i) => {
      const s = numOr(m.start);
      const e = Math.max(s, numOr(m.end, s));
      const f = pt(m.from, i ? [r.tx[i - 1], r.ty[i - 1]] : r.home);
      const t = pt(m.to, f);
      r.start[i] = s;
      r.end[i] = e;
      r.fx[i] = f[0];
      r.fy[i] = f[1];
      r.tx[i] = t[0];
      r.ty[i] = t[1];
      r.wait[i] = Math.max(0, numOr(m.wait_before));
      r.kind[i] = typeof m.kind === 'string' ? m.kind : 'approach';
      const wi = m.weld != null && weldIndex.has(String(m.weld)) ? weldIndex.get(String(m.weld)) : -1;
      r.weld[i] = wi;
      // The side the robot body sits on while the torch is down: perpendicular
      // to the weld, towards the robot's home.
      let nx = 0;
      let ny = 1;
      const hx = r.home[0] - f[0];
      const hy = r.home[1] - f[1];
      if (wi >= 0 && (welds[wi].dx || welds[wi].dy)) {
        nx = -welds[wi].dy;
        ny = welds[wi].dx;
        if (nx * hx + ny * hy < 0) {
          nx = -nx;
          ny = -ny;
        }
      } else if (Math.hypot(hx, hy) > 1e-9) {
        const l = Math.hypot(hx, hy);
        nx = hx / l;
        ny = hy / l;
      }
      r.nx[i] = nx;
      r.ny[i] = ny;
      if (r.kind[i] === 'weld' && wi >= 0)
        weldSegs.push({ weld: wi, robot: ri, start: s, end: e, fx: f[0], fy: f[1], tx: t[0], ty: t[1] });
      if (r.wait[i] > 0)
        waits.push({ robot: ri, start: s - r.wait[i], end: s, partners: arr(m.waited_for).map(String) });
      maxEnd = Math.max(maxEnd, e);
    });
  });
  weldSegs.sort((a, b) => a.end - b.end);
  waits.sort((a, b) => a.start - b.start);

  // Boundary regions and occupancy.
  const regions = [];
  const regionIndex = new Map();
  /** Adds a boundary region (declared or only referenced) and returns its index. */
  const addRegion = (id, src) => {
    if (regionIndex.has(id)) return regionIndex.get(id);
    regions.push({
      id,
      idx: regions.length,
      robots: arr(src.robots).map(String),
      min: pt(src.min, null),
      max: pt(src.max, null),
      color: regionColor(regions.length),
    });
    regionIndex.set(id, regions.length - 1);
    return regions.length - 1;
  };
  for (const b of arr(trace.boundary_regions)) if (b && b.id != null) addRegion(String(b.id), b);
  const occupancy = [];
  for (const o of arr(trace.occupancy)) {
    if (!o || o.robot == null) continue;
    const s = numOr(o.start);
    occupancy.push({
      region: addRegion(String(o.region), {}),
      robot: robotIndex.get(String(o.robot)),
      start: s,
      end: Math.max(s, numOr(o.end, s)),
      overlap: false,
      overlapSegs: [],
    });
    maxEnd = Math.max(maxEnd, numOr(o.end));
  }
  // Overlaps in time of different robots on the same region, the gaps between
  // consecutive intervals of different robots, and the slack (minimum gap).
  const gaps = [];
  let slack = null;
  const byRegion = regions.map(() => []);
  occupancy.forEach((o) => byRegion[o.region].push(o));
  for (const list of byRegion) {
    list.sort((a, b) => a.start - b.start || a.end - b.end);
    for (let i = 0; i < list.length; i++) {
      for (let j = i + 1; j < list.length; j++) {
        const a = list[i];
        const b = list[j];
        if (a.robot === b.robot) continue;
        const g = b.start - a.end;
        if (slack == null || g < slack) slack = g;
        const os = Math.max(a.start, b.start);
        const oe = Math.min(a.end, b.end);
        if (oe - os > 1e-9) {
          a.overlap = b.overlap = true;
          a.overlapSegs.push([os, oe]);
          b.overlapSegs.push([os, oe]);
        }
      }
      const next = list[i + 1];
      if (next && next.robot !== list[i].robot)
        gaps.push({ a: list[i], b: next, gap: next.start - list[i].end, region: list[i].region });
    }
  }
  let minGap = null;
  for (const g of gaps) if (!minGap || g.gap < minGap.gap) minGap = g;
  const occByRobot = robots.map(() => []);
  occupancy.forEach((o) => occByRobot[o.robot].push(o));
  occByRobot.forEach((l) => l.sort((a, b) => a.start - b.start));

  // Deadlocks: the event list, matched to the robot's motion to know how long to show them.
  const deadlocks = [];
  for (const d of arr(trace.deadlocks)) {
    if (!d || d.robot == null || !robotIndex.has(String(d.robot))) continue;
    const ri = robotIndex.get(String(d.robot));
    const r = robots[ri];
    const time = numOr(d.time);
    const i = upperBound(r.start, time + 1e-9) - 1;
    const end = i >= 0 && r.motions[i].deadlock ? r.end[i] : time;
    deadlocks.push({ robot: ri, time, end, involved: arr(d.involved).map(String) });
    maxEnd = Math.max(maxEnd, time);
  }
  if (!deadlocks.length) {
    // Older traces: only the motion flag.
    robots.forEach((r, ri) =>
      r.motions.forEach((m, i) => {
        if (m.deadlock)
          deadlocks.push({ robot: ri, time: r.start[i], end: r.end[i], involved: arr(m.waited_for).map(String) });
      }),
    );
  }
  deadlocks.sort((a, b) => a.time - b.time);

  const makespan = numOr(summary.makespan, maxEnd);
  const duration = Math.max(makespan, maxEnd) || 1;
  // Deadlocks stay highlighted at least a small share of the run, so they are seen at high speed.
  const minShow = duration * 0.004;
  for (const d of deadlocks) d.until = Math.max(d.end, d.time + minShow);

  // Table size: declared, else the bounding box of everything.
  const table = obj(cell.table);
  let W = numOr(table.width, 0);
  let H = numOr(table.height, 0);
  if (!(W > 0 && H > 0)) {
    for (const r of robots) {
      W = Math.max(W, r.home[0], r.reachMax?.[0] ?? 0);
      H = Math.max(H, r.home[1], r.reachMax?.[1] ?? 0);
    }
    for (const w of welds) {
      W = Math.max(W, w.sx, w.ex);
      H = Math.max(H, w.sy, w.ey);
    }
    W = W || 1000;
    H = H || 1000;
  }

  return {
    raw: trace,
    name: String(cell.name ?? 'trace'),
    W,
    H,
    robots,
    robotIndex,
    welds,
    weldSegs,
    weldSegEnds: Float64Array.from(weldSegs, (s) => s.end),
    workpieces: arr(cell.workpieces)
      .filter(Boolean)
      .map((w) => ({ id: String(w.id ?? ''), min: pt(w.min, null), max: pt(w.max, null) })),
    regions,
    occupancy,
    occByRobot,
    gaps,
    minGap,
    slack,
    waits,
    waitStarts: waits.map((w) => w.start),
    deadlocks,
    deadlockTimes: deadlocks.map((d) => d.time),
    makespan,
    duration,
    summary,
  };
}

/** A fresh, reusable per-robot state object. */
function newState() {
  return {
    x: 0,
    y: 0,
    phase: 'home',
    kind: null,
    motion: -1,
    frac: 0,
    torch: 0,
    wait: null,
    deadlock: null,
    partnerOf: null,
  };
}

/**
 * The state of robot r at time t, written into s (no allocation): position
 * (home before its first motion, linear during a motion, the previous `to`
 * while waiting or parked), the motion kind, the wait and the torch depth.
 */
function robotStateAt(r, t, s) {
  s.wait = null;
  s.deadlock = null;
  s.partnerOf = null;
  s.torch = 0;
  s.frac = 0;
  const i = upperBound(r.start, t) - 1;
  s.motion = i;
  if (i < 0) {
    s.x = r.home[0];
    s.y = r.home[1];
    s.kind = null;
    if (r.n && r.wait[0] > 0 && t >= r.start[0] - r.wait[0]) {
      s.phase = 'wait';
      s.wait = { since: r.start[0] - r.wait[0], until: r.start[0], partners: r.motions[0].waited_for || [] };
    } else s.phase = 'home';
    return s;
  }
  const kind = r.kind[i];
  if (t < r.end[i]) {
    const d = r.end[i] - r.start[i];
    const f = d > 0 ? (t - r.start[i]) / d : 1;
    s.x = r.fx[i] + (r.tx[i] - r.fx[i]) * f;
    s.y = r.fy[i] + (r.ty[i] - r.fy[i]) * f;
    s.phase = 'move';
    s.kind = kind;
    s.frac = f;
    if (TORCH_KINDS.has(kind)) s.torch = kind === 'descend' ? f : kind === 'ascend' ? 1 - f : 1;
    return s;
  }
  s.x = r.tx[i];
  s.y = r.ty[i];
  s.kind = kind;
  if (i + 1 < r.n && r.wait[i + 1] > 0 && t >= r.start[i + 1] - r.wait[i + 1]) {
    s.phase = 'wait';
    s.wait = {
      since: r.start[i + 1] - r.wait[i + 1],
      until: r.start[i + 1],
      partners: r.motions[i + 1].waited_for || [],
    };
  } else s.phase = i === r.n - 1 ? 'done' : 'idle';
  if (kind === 'descend' || kind === 'sense' || kind === 'weld') s.torch = 1;
  return s;
}

/** Marks the robots in a deadlock at time t (the robot forced to move and its partners). */
function applyDeadlocks(model, t, states) {
  const ds = model.deadlocks;
  for (let k = 0; k < ds.length; k++) {
    const d = ds[k];
    if (d.time > t) break;
    if (t > d.until) continue;
    states[d.robot].deadlock = d;
    for (const p of d.involved) {
      const pi = model.robotIndex.get(p);
      if (pi != null && !states[pi].deadlock) states[pi].partnerOf = d;
    }
  }
}

/** The frame colour for a robot state. */
function frameColor(s) {
  if (s.deadlock || s.partnerOf) return DEADLOCK_COLOR;
  if (s.phase === 'wait') return WAIT_COLOR;
  if (s.phase === 'move') return KIND_COLORS[s.kind] || '#ffffff';
  return IDLE_COLOR;
}

/** A short human text for a robot state (status panel). */
function stateText(s) {
  if (s.deadlock) return `deadlock with ${s.deadlock.involved.join(', ') || '?'}`;
  if (s.phase === 'wait') return `waits for ${s.wait.partners.join(', ') || '?'}`;
  if (s.phase === 'move') return s.kind;
  if (s.phase === 'done') return 'finished';
  if (s.phase === 'home') return 'at home';
  return 'idle';
}

// ───────────────────────────────────────────────────────── table view ──

/**
 * Draws the table to scale: a static layer (table, reach, regions,
 * workpieces, welds to do) rendered once per size, a "done" layer (static +
 * finished welds) rebuilt only when the number of finished welds changes,
 * and per frame the active regions, welds in progress, robots and labels.
 */
class TableView {
  /** Binds the view to its visible canvas. */
  constructor(canvas) {
    this.canvas = canvas;
    this.ctx = canvas.getContext('2d');
    this.staticLayer = document.createElement('canvas');
    this.doneLayer = document.createElement('canvas');
    this.doneCount = -1;
    this.drawn = false;
    this.model = null;
    this.layers = { reach: true, regions: true, labels: true };
    this.w = 0;
    this.h = 0;
  }

  /** Sets the trace to draw; the layers are rebuilt on the next resize/draw. */
  setModel(model) {
    this.model = model;
    this.regionCounts = new Int32Array(model.regions.length);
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
    return this.oy + (this.model.H - y) * this.s;
  }

  /** Renders the static layer: table, grid, reach, regions, workpieces, welds to do. */
  drawStatic() {
    const m = this.model;
    const c = this.staticLayer.getContext('2d');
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
      c.strokeStyle = 'rgba(255,255,255,0.16)';
      c.lineWidth = 1;
      for (const r of m.robots) {
        if (!r.reachMin || !r.reachMax) continue;
        c.strokeRect(
          this.X(r.reachMin[0]) + 0.5,
          this.Y(r.reachMax[1]) + 0.5,
          (r.reachMax[0] - r.reachMin[0]) * this.s,
          (r.reachMax[1] - r.reachMin[1]) * this.s,
        );
      }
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
        c.globalAlpha = 0.55;
        if (this.layers.labels && rw > 14 && rh > 10) {
          c.fillStyle = b.color;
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
    for (const w of m.welds) this.drawWeld(c, w, WELD_TODO_COLOR, 1.6);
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
    const c = this.doneLayer.getContext('2d');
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
        c.fillStyle = counts[i] > 1 ? DEADLOCK_COLOR : b.color;
        c.fillRect(rx, ry, rw, rh);
        c.globalAlpha = 1;
        if (counts[i] > 1) {
          c.strokeStyle = DEADLOCK_COLOR;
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
      c.fillStyle = 'rgba(38,50,56,0.92)';
      c.fillRect(bx - h, by - h, sq, sq);
      c.strokeStyle = color;
      c.lineWidth = s.deadlock || s.phase === 'wait' || s.partnerOf ? 3.5 : 2.5;
      if (s.partnerOf) c.setLineDash([3, 2]);
      c.strokeRect(bx - h, by - h, sq, sq);
      c.setLineDash([]);
      c.fillStyle = '#eceff1';
      c.fillText(r.id, bx, by + 0.5);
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
          text: `DEADLOCK ${fmt(s.deadlock.time)} s · ${s.deadlock.involved.join(', ')}`,
        });
      else if (s.phase === 'wait')
        labels.push({
          ri,
          x: bx,
          y: by,
          color: WAIT_COLOR,
          text: `wait ${fmt(s.wait.since)}–${fmt(s.wait.until)} s · ${s.wait.partners.join(', ')}`,
        });
    }
    this.drawLabels(c, labels, boxes, sq / 2);
    this.drawn = true;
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
      ].map(([x, y]) => [clamp(x, 2, this.w - tw - 2), clamp(y, 2, this.h - lh - 2)]);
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
}

// ───────────────────────────────────────────────────────── Gantt view ──

/**
 * The boundary-region Gantt (paper Fig. 7): one row per robot, bars
 * coloured by region, overlaps of different robots on one region hatched
 * red, optional gap connectors, and a moving current-time line. The bars are
 * drawn once per zoom/pan into an offscreen layer; a frame only blits it
 * and draws the line.
 */
class GanttView {
  /** Binds the view to its canvas, the tooltip element and the seek callback. */
  constructor(canvas, tip, onSeek) {
    this.canvas = canvas;
    this.ctx = canvas.getContext('2d');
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
    const d = this.model.duration;
    const span = clamp(t1 - t0, Math.max(d / 2000, 0.5), d * 1.02);
    t0 = clamp(t0, -d * 0.01, d * 1.01 - span);
    this.t0 = t0;
    this.t1 = t0 + span;
    this.rebuild();
  }

  /** Whole run in view. */
  fit() {
    if (this.model) this.setWindow(0, this.model.duration);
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
    const c = this.layer.getContext('2d');
    c.setTransform(dpr, 0, 0, dpr, 0, 0);
    const hatch = c.createPattern(hatchTile(), 'repeat');
    const { L, R, top, rowH, w, h } = this;
    c.fillStyle = '#141a21';
    c.fillRect(0, 0, w, h);
    // Rows.
    c.font = '10px system-ui, sans-serif';
    c.textBaseline = 'middle';
    m.robots.forEach((r, i) => {
      const y = top + i * rowH;
      c.fillStyle = i % 2 ? '#19212a' : '#1d2630';
      c.fillRect(L, y, w - L - R, rowH);
      c.fillStyle = '#b0bec5';
      c.textAlign = 'right';
      c.fillText(r.id, L - 6, y + rowH / 2);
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
      c.fillText(`${tickLabel(v, ticks)} s`, x, 3);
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
        c.fillStyle = hatch;
        for (const [s, e] of o.overlapSegs) {
          const a = this.X(s);
          c.fillRect(a, y, Math.max(1.5, this.X(e) - a), bh);
        }
        c.strokeStyle = DEADLOCK_COLOR;
        c.lineWidth = 1.5;
        c.strokeRect(x0 - 0.5, y - 0.5, x1 - x0 + 1, bh + 1);
      }
      count++;
    }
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
        if (g.b.start < this.t0 || g.a.end > this.t1) continue;
        const isMin = g === m.minGap;
        if (g.gap < 0 && !isMin) continue;
        const xa = this.X(g.a.end);
        const xb = this.X(g.b.start);
        const ya = top + g.a.robot * rowH + rowH / 2;
        const yb = top + g.b.robot * rowH + rowH / 2;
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
    const row = Math.floor((e.offsetY - this.top) / this.rowH);
    const list = this.model.occByRobot[row];
    const t = this.T(e.offsetX);
    const tol = (2 / (this.w - this.L - this.R)) * (this.t1 - this.t0);
    const o = list?.find((b) => b.start - tol <= t && t <= b.end + tol);
    if (!o) {
      this.tip.hidden = true;
      return;
    }
    const reg = this.model.regions[o.region];
    this.tip.textContent = `${this.model.robots[o.robot].id} in ${reg.id}${reg.robots.length ? ` (${reg.robots.join('–')})` : ''}: ${fmt(o.start)}–${fmt(o.end)} s (${fmt(o.end - o.start)} s)${o.overlap ? ' · overlaps another robot' : ''}`;
    this.tip.hidden = false;
    this.tip.style.left = `${Math.min(e.offsetX + 12, this.w - 260)}px`;
    this.tip.style.top = `${e.offsetY + 14}px`;
  }

  /** Ends a drag; a click without movement seeks to that time. */
  onUp(e) {
    const d = this.drag;
    this.drag = null;
    if (d && !d.moved && e.offsetX >= this.L) this.onSeek(this.T(e.offsetX));
  }
}

/** The tile of the red diagonal hatch that marks overlapping bars. */
function hatchTile() {
  const p = document.createElement('canvas');
  p.width = p.height = 6;
  const c = p.getContext('2d');
  c.fillStyle = 'rgba(255,23,68,0.35)';
  c.fillRect(0, 0, 6, 6);
  c.strokeStyle = '#ff1744';
  c.lineWidth = 1.5;
  c.beginPath();
  c.moveTo(0, 6);
  c.lineTo(6, 0);
  c.stroke();
  return p;
}

// ───────────────────────────────────────────────────────────── player ──

/** Draw times of the last FRAME_SAMPLES animation frames, ms. */
const frameTimes = [];

/** Records the duration of one animation frame's drawing (ring buffer). */
function recordFrame(ms) {
  frameTimes.push(ms);
  if (frameTimes.length > FRAME_SAMPLES) frameTimes.shift();
}

/** The player shown on the page (the test hooks talk to it). */
let activePlayer = null;

/**
 * Playback of one trace (paper Fig. 6) with its boundary-region Gantt
 * (Fig. 7): controls, table canvas, side panel with robot states and
 * legend, and the Gantt below. One requestAnimationFrame loop while playing;
 * a single frame on demand when paused.
 */
class Player {
  /** Builds the player's DOM inside host. */
  constructor(host, { showGaps = false } = {}) {
    this.model = null;
    this.time = 0;
    this.playing = false;
    this.speed = DEFAULT_SPEED;
    this.raf = 0;
    this.lastNow = 0;
    this.follow = true;
    this.showGaps = showGaps;
    this.states = [];
    this.rowCache = [];
    this.lastTimeText = '';
    this.buildDom(host);
    this.table = new TableView(this.tableCanvas);
    this.gantt = new GanttView(this.ganttCanvas, this.ganttTip, (t) => this.setTime(t));
    this.gantt.onChange = () => this.requestDraw();
    this.tick = this.tick.bind(this);
    this.resizeObserver = new ResizeObserver(() => this.layout());
    this.resizeObserver.observe(this.tableWrap);
    this.resizeObserver.observe(this.ganttWrap);
    this.onKey = (e) => this.key(e);
    window.addEventListener('keydown', this.onKey);
    activePlayer = this;
  }

  /** Creates the controls, canvases, side panel and Gantt section. */
  buildDom(host) {
    this.slider = el('input', {
      id: 'time-slider',
      type: 'range',
      min: 0,
      max: 1,
      step: 'any',
      value: 0,
      'aria-label': 'time',
      disabled: true,
    });
    this.slider.addEventListener('input', () => this.setTime(parseFloat(this.slider.value)));
    this.playBtn = el(
      'button',
      {
        id: 'play',
        class: 'primary',
        title: 'Play / pause (space)',
        onclick: () => (this.playing ? this.pause() : this.play()),
        disabled: true,
      },
      '▶ Play',
    );
    const speedSel = el(
      'select',
      { id: 'speed', title: 'playback speed', onchange: (e) => this.setSpeed(Number(e.target.value)) },
      SPEEDS.map((s) => el('option', { value: s, selected: s === DEFAULT_SPEED }, `${s}×`)),
    );
    this.speedSel = speedSel;
    this.timeText = el('span', { id: 'time-display', class: 'time-display' }, 't = 0.0 s');
    /** A control button. */
    const btn = (id, text, title, fn) => el('button', { id, title, onclick: fn }, text);
    this.controls = el(
      'div',
      { class: 'pl-controls' },
      btn('restart', '◀◀', 'Back to t = 0', () => this.setTime(0)),
      this.playBtn,
      speedSel,
      this.slider,
      this.timeText,
      btn('prev-event', '◀ event', 'Previous wait or deadlock', () => this.prevEvent()),
      btn('next-wait', 'Next wait ▶', 'Jump to the next wait', () => this.nextWait()),
      btn('next-deadlock', 'Next deadlock ▶', 'Jump to the next deadlock', () => this.nextDeadlock()),
    );

    this.tableCanvas = el('canvas', { id: 'table-canvas', 'aria-label': 'welding table' });
    this.tableWrap = el('div', { class: 'pl-table' }, this.tableCanvas);
    this.info = el('div', { class: 'pl-info' });
    this.statusBody = el('tbody');
    /** A checkbox that toggles one layer of the table drawing. */
    const layerBox = (key, label) =>
      el(
        'label',
        null,
        el('input', {
          type: 'checkbox',
          checked: true,
          onchange: (e) => {
            this.table.layers[key] = e.target.checked;
            this.table.rebuild();
            this.requestDraw();
          },
        }),
        ` ${label}`,
      );
    const legend = el(
      'div',
      { class: 'legend' },
      Object.entries(KIND_COLORS).map(([k, c]) =>
        el('span', { class: 'chip' }, el('i', { style: { borderColor: c } }), k),
      ),
      el('span', { class: 'chip' }, el('i', { style: { borderColor: WAIT_COLOR } }), 'wait'),
      el('span', { class: 'chip' }, el('i', { style: { borderColor: DEADLOCK_COLOR } }), 'deadlock'),
      el('span', { class: 'chip' }, el('i', { style: { borderColor: IDLE_COLOR } }), 'idle / parked'),
      el('span', { class: 'chip' }, el('b', { style: { background: WELD_TODO_COLOR } }), 'weld to do'),
      el('span', { class: 'chip' }, el('b', { style: { background: WELD_DONE_COLOR } }), 'welded'),
    );
    this.side = el(
      'aside',
      { class: 'pl-side' },
      this.info,
      el(
        'table',
        { class: 'robot-states' },
        el('thead', null, el('tr', null, el('th', null, 'robot'), el('th', null, 'state'), el('th', null, 'weld'))),
        this.statusBody,
      ),
      el('h4', null, 'Frame colour = motion'),
      legend,
      el(
        'div',
        { class: 'layers' },
        layerBox('reach', 'reach'),
        layerBox('regions', 'regions'),
        layerBox('labels', 'labels'),
      ),
    );
    this.side.title = 'Space: play/pause · ←/→: step · Gantt: click to seek, wheel to zoom, shift+wheel or drag to pan';

    this.ganttCanvas = el('canvas', { id: 'gantt-canvas', 'aria-label': 'boundary-region Gantt chart' });
    this.ganttTip = el('div', { class: 'tooltip', hidden: true });
    this.ganttWrap = el('div', { class: 'gantt-wrap' }, this.ganttCanvas, this.ganttTip);
    this.regionLegend = el('div', { class: 'legend regions' });
    this.slackText = el('span', { class: 'slack' });
    this.gapsBox = el('input', {
      type: 'checkbox',
      id: 'show-gaps',
      checked: this.showGaps,
      onchange: (e) => this.setShowGaps(e.target.checked),
    });
    const ganttHead = el(
      'div',
      { class: 'gantt-head' },
      el('strong', null, 'Boundary regions'),
      this.slackText,
      el(
        'label',
        { title: 'gap between consecutive intervals of different robots on a region, s' },
        this.gapsBox,
        ' gaps',
      ),
      el(
        'label',
        null,
        el('input', {
          type: 'checkbox',
          checked: true,
          onchange: (e) => {
            this.follow = e.target.checked;
          },
        }),
        ' follow',
      ),
      el(
        'button',
        {
          title: 'zoom in',
          onclick: () => {
            this.gantt.zoom(0.5, this.time);
            this.requestDraw();
          },
        },
        '+',
      ),
      el(
        'button',
        {
          title: 'zoom out',
          onclick: () => {
            this.gantt.zoom(2, this.time);
            this.requestDraw();
          },
        },
        '−',
      ),
      el(
        'button',
        {
          title: 'whole run',
          onclick: () => {
            this.gantt.fit();
            this.requestDraw();
          },
        },
        'fit',
      ),
      this.regionLegend,
    );
    this.placeholder = el('div', { class: 'pl-empty' }, 'No trace loaded.');
    this.root = el(
      'div',
      { class: 'player' },
      this.controls,
      el('div', { class: 'pl-main' }, this.tableWrap, this.side),
      el('section', { class: 'pl-gantt' }, ganttHead, this.ganttWrap),
      this.placeholder,
    );
    host.append(this.root);
  }

  /** Loads a trace (object or JSON text); returns a short summary of it. */
  load(trace) {
    const model = buildModel(trace);
    this.pause();
    this.model = model;
    this.states = model.robots.map(() => newState());
    this.slider.max = String(model.duration);
    this.slider.disabled = false;
    this.playBtn.disabled = false;
    this.root.classList.add('loaded');
    this.table.setModel(model);
    this.gantt.setModel(model, this.showGaps);
    this.buildSide();
    this.time = 0;
    this.layout();
    this.requestDraw();
    return this.summary();
  }

  /** A short summary of the loaded trace (used by hooks and loadTrace). */
  summary() {
    const m = this.model;
    if (!m) return null;
    return {
      name: m.name,
      robots: m.robots.length,
      welds: m.welds.length,
      motions: m.robots.reduce((n, r) => n + r.n, 0),
      occupancy: m.occupancy.length,
      regions: m.regions.length,
      waits: m.waits.length,
      deadlocks: m.deadlocks.length,
      makespan: m.makespan,
      duration: m.duration,
    };
  }

  /** Fills the info block, the robot state rows and the region legend. */
  buildSide() {
    const m = this.model;
    const s = m.summary;
    this.weldsDoneText = el('span', null, '0');
    fill(
      this.info,
      el('h3', { title: m.name }, m.name),
      el(
        'div',
        { class: 'kv' },
        el('span', null, 'makespan'),
        el('b', null, `${fmt(m.makespan)} s`),
        el('span', null, 'deadlocks'),
        el('b', null, String(isNum(s.deadlocks) ? s.deadlocks : m.deadlocks.length)),
        el('span', null, 'objective J'),
        el('b', null, fmt(s.objective)),
        el('span', null, 'total wait'),
        el('b', null, `${fmt(s.total_wait)} s`),
        el('span', null, 'robots · welds'),
        el('b', null, `${m.robots.length} · `, this.weldsDoneText, ` / ${m.welds.length} welded`),
      ),
    );
    const rows = [];
    this.rowCache = m.robots.map((r) => {
      const chip = el('i', { class: 'dot' });
      const state = el('td');
      const weld = el('td');
      rows.push(el('tr', null, el('td', null, chip, r.id), state, weld));
      return { chip, state, weld, key: '' };
    });
    fill(this.statusBody, rows);
    fill(
      this.regionLegend,
      ...m.regions.map((b) =>
        el(
          'span',
          { class: 'chip', title: b.robots.length ? `${b.id}: ${b.robots.join(' – ')}` : b.id },
          el('b', { style: { background: b.color } }),
          b.id,
        ),
      ),
    );
    this.slackText.textContent =
      m.slack == null
        ? 'no region shared in use'
        : `slack (min gap) ${fmt(m.slack)} s · ${m.occupancy.length} intervals`;
  }

  /** Toggles the gap connectors on the Gantt. */
  setShowGaps(on) {
    this.showGaps = on;
    this.gapsBox.checked = on;
    this.gantt.showGaps = on;
    this.gantt.rebuild();
    this.requestDraw();
  }

  /** Re-measures the containers and resizes the canvases. */
  layout() {
    if (!this.model) return;
    const tw = this.tableWrap.clientWidth;
    const th = this.tableWrap.clientHeight;
    if (tw > 0 && th > 0) this.table.resize(tw, th);
    const gw = this.ganttWrap.clientWidth;
    if (gw > 0) this.gantt.resize(gw);
    this.requestDraw();
  }

  /** Sets the playback time (clamped to the run) and redraws. */
  setTime(t) {
    if (!this.model || !isNum(+t)) return;
    this.time = clamp(+t, 0, this.model.duration);
    this.requestDraw();
  }

  /** Starts playback (from 0 when at the end). */
  play() {
    if (!this.model) return;
    if (this.time >= this.model.duration) this.time = 0;
    this.playing = true;
    this.lastNow = performance.now();
    this.playBtn.textContent = '❚❚ Pause';
    this.requestDraw();
  }

  /** Stops playback. */
  pause() {
    this.playing = false;
    this.playBtn.textContent = '▶ Play';
  }

  /** Sets the speed factor (simulated seconds per real second). */
  setSpeed(x) {
    if (isNum(x) && x > 0) {
      this.speed = x;
      if (![...this.speedSel.options].some((o) => Number(o.value) === x))
        this.speedSel.append(el('option', { value: x }, `${x}×`));
      this.speedSel.value = String(x);
    }
  }

  /**
   * Jumps just past the start of the next event (sorted start times) whose
   * jump target lies after the current time, so an event starting right now
   * (e.g. at t = 0) is not skipped, and pressing again moves on.
   */
  jumpTo(starts, eps) {
    const t = this.time;
    for (let i = lowerBound(starts, t - 0.01); i < starts.length; i++) {
      const target = starts[i] + eps(i);
      if (target > t + 1e-9) {
        this.setTime(target);
        return starts[i];
      }
    }
    return null;
  }

  /** Jumps to the next wait; returns its start time, or null. */
  nextWait() {
    const m = this.model;
    return m ? this.jumpTo(m.waitStarts, (i) => Math.min(1e-3, (m.waits[i].end - m.waits[i].start) / 2)) : null;
  }

  /** Jumps to the next deadlock; returns its time, or null. */
  nextDeadlock() {
    const m = this.model;
    return m ? this.jumpTo(m.deadlockTimes, () => 1e-3) : null;
  }

  /** Jumps back to the previous wait or deadlock. */
  prevEvent() {
    const m = this.model;
    if (!m) return;
    const t = this.time - 0.01;
    const wi = lowerBound(m.waitStarts, t) - 1;
    const di = lowerBound(m.deadlockTimes, t) - 1;
    const best = Math.max(wi >= 0 ? m.waits[wi].start : -1, di >= 0 ? m.deadlocks[di].time : -1);
    this.setTime(best >= 0 ? best + 1e-3 : 0);
  }

  /** Keyboard: space toggles play, arrows step by 0.5 % of the run. */
  key(e) {
    if (!this.model || e.target.closest?.('input:not([type=range]), select, textarea, dialog')) return;
    if (e.key === ' ') {
      e.preventDefault();
      if (this.playing) this.pause();
      else this.play();
    } else if (e.key === 'ArrowRight' || e.key === 'ArrowLeft') {
      if (e.target === this.slider) return;
      e.preventDefault();
      this.setTime(this.time + (e.key === 'ArrowRight' ? 1 : -1) * this.model.duration * 0.005);
    }
  }

  /** Schedules one animation frame (no-op when one is pending). */
  requestDraw() {
    if (!this.raf && !this.disposed) this.raf = requestAnimationFrame(this.tick);
  }

  /** One animation frame: advance time when playing, draw, record the frame time. */
  tick(now) {
    this.raf = 0;
    if (this.disposed || !this.model) return;
    const t0 = performance.now();
    if (this.playing) {
      const dt = Math.min(0.25, Math.max(0, (now - this.lastNow) / 1000));
      this.lastNow = now;
      this.time += dt * this.speed;
      if (this.time >= this.model.duration) {
        this.time = this.model.duration;
        this.pause();
      }
    }
    this.draw();
    recordFrame(performance.now() - t0);
    if (this.playing) this.requestDraw();
  }

  /** Computes the robot states at the current time and draws table, Gantt and panel. */
  draw() {
    const m = this.model;
    const t = this.time;
    for (let i = 0; i < m.robots.length; i++) robotStateAt(m.robots[i], t, this.states[i]);
    applyDeadlocks(m, t, this.states);
    this.table.draw(t, this.states);
    this.gantt.draw(t, this.follow);
    this.updateDom(t);
  }

  /** Updates slider, time text and the robot state rows (only what changed). */
  updateDom(t) {
    if (Math.abs(parseFloat(this.slider.value) - t) > 1e-9) this.slider.value = String(t);
    const text = `t = ${t.toFixed(1)} s / ${this.model.duration.toFixed(1)} s`;
    if (text !== this.lastTimeText) {
      this.timeText.textContent = text;
      this.lastTimeText = text;
      this.weldsDoneText.textContent = String(upperBound(this.model.weldSegEnds, t));
    }
    for (let i = 0; i < this.states.length; i++) {
      const s = this.states[i];
      const r = this.model.robots[i];
      const weld = s.motion >= 0 && r.motions[s.motion].weld != null ? String(r.motions[s.motion].weld) : '';
      const st = stateText(s);
      const key = `${st}|${weld}`;
      const row = this.rowCache[i];
      if (row.key === key) continue;
      row.key = key;
      row.chip.style.borderColor = frameColor(s);
      row.state.textContent = st;
      row.state.className = s.deadlock ? 'st-deadlock' : s.phase === 'wait' ? 'st-wait' : '';
      row.weld.textContent = weld;
    }
  }

  /** The robot positions at the current time, {id: [x, y]}. */
  positions() {
    const out = {};
    if (!this.model) return out;
    const s = newState();
    for (const r of this.model.robots) {
      robotStateAt(r, this.time, s);
      out[r.id] = [s.x, s.y];
    }
    return out;
  }

  /** Stops the loop and detaches listeners. */
  dispose() {
    this.disposed = true;
    this.pause();
    if (this.raf) cancelAnimationFrame(this.raf);
    this.resizeObserver.disconnect();
    window.removeEventListener('keydown', this.onKey);
    if (activePlayer === this) activePlayer = null;
  }
}

// ──────────────────────────────────────────────────────────────── pages ──

/** The disposable current page. */
let currentPage = null;

/** Page header with a title, an optional badge and links/actions. */
function pageHead(title, ...extra) {
  return el('div', { class: 'page-head' }, el('h2', null, title), ...extra);
}

/** A status badge for a job status. */
function badge(status) {
  return el('span', { class: `badge st-${status || 'unknown'}` }, status || 'unknown');
}

/** The jobs page: submission form, filterable list polled every 2 s, cancel. */
function jobsPage(app) {
  const ctl = new AbortController();
  let disposed = false;
  let pollTimer = 0;
  let tokens = [null];
  let page = 0;
  let nextToken = null;
  let statusFilter = '';
  let lastItems = [];

  const fileInput = el('input', { type: 'file', id: 'layout-file', accept: '.json,application/json', required: true });
  const field = (name, label, attrs = {}) => el('label', null, label, el('input', { name, ...attrs }));
  const form = el(
    'form',
    { class: 'submit-form', id: 'submit-form' },
    el('label', { class: 'file' }, 'Layout file ', fileInput),
    field('population', 'population', { type: 'number', min: 2, step: 1, placeholder: 'default' }),
    field('generations', 'generations', { type: 'number', min: 1, step: 1, placeholder: 'default' }),
    field('time_limit_s', 'time limit s', { type: 'number', min: 0, step: 'any', placeholder: 'default' }),
    field('seed', 'seed', { type: 'text', inputmode: 'numeric', pattern: '\\d*', placeholder: 'random' }),
    el(
      'label',
      null,
      'strategy',
      el(
        'select',
        { name: 'strategy' },
        el('option', { value: '' }, 'default'),
        el('option', { value: 'memetic' }, 'memetic'),
        el('option', { value: 'paper' }, 'paper'),
      ),
    ),
    el(
      'label',
      null,
      'objective',
      el(
        'select',
        { name: 'objective' },
        el('option', { value: '' }, 'makespan (default)'),
        el('option', { value: 'robust' }, 'robust'),
      ),
    ),
    el('button', { type: 'submit', class: 'primary', id: 'submit-job' }, 'Submit job'),
  );
  const formMsg = el('div', { class: 'form-msg' });
  form.addEventListener('submit', (e) => {
    e.preventDefault();
    submit();
  });

  const statusSel = el(
    'select',
    {
      id: 'status-filter',
      onchange: (e) => {
        statusFilter = e.target.value;
        tokens = [null];
        page = 0;
        refresh();
      },
    },
    ['', 'queued', 'running', 'succeeded', 'failed', 'cancelled'].map((s) =>
      el('option', { value: s }, s || 'all statuses'),
    ),
  );
  const tbody = el('tbody');
  const listMsg = el('div', { class: 'list-msg' });
  const prevBtn = el(
    'button',
    {
      onclick: () => {
        if (page > 0) {
          page--;
          refresh();
        }
      },
    },
    '← newer',
  );
  const nextBtn = el(
    'button',
    {
      onclick: () => {
        if (nextToken) {
          tokens[page + 1] = nextToken;
          page++;
          refresh();
        }
      },
    },
    'older →',
  );
  const updated = el('span', { class: 'muted' });

  app.append(
    el(
      'div',
      { class: 'page jobs-page' },
      pageHead('Jobs', el('a', { href: '#/file', class: 'button' }, 'Open a trace file')),
      el('section', { class: 'card' }, el('h3', null, 'Submit a layout'), form, formMsg),
      el(
        'section',
        { class: 'card' },
        el('div', { class: 'toolbar' }, statusSel, prevBtn, nextBtn, el('span', { class: 'spacer' }), updated),
        listMsg,
        el(
          'table',
          { class: 'jobs', id: 'jobs-table' },
          el(
            'thead',
            null,
            el(
              'tr',
              null,
              [
                'job',
                'status',
                'objective',
                'created',
                'progress',
                'best J',
                'makespan',
                'deadlocks',
                'elapsed',
                '',
              ].map((h) => el('th', null, h)),
            ),
          ),
          tbody,
        ),
      ),
    ),
  );

  /** Loads the current page of jobs and re-renders the table. */
  async function refresh() {
    clearTimeout(pollTimer);
    try {
      const q = new URLSearchParams({ page_size: '20' });
      if (tokens[page]) q.set('page_token', tokens[page]);
      if (statusFilter) q.set('status', statusFilter);
      const res = await api(`/v1/jobs?${q}`, { signal: ctl.signal });
      if (disposed) return;
      lastItems = arr(res?.items);
      nextToken = res?.next_page_token || null;
      render();
      fill(listMsg);
      updated.textContent = `updated ${new Date().toLocaleTimeString()}`;
    } catch (err) {
      if (disposed || err.name === 'AbortError') return;
      fill(listMsg, errorBox(err, 'Cannot list jobs'));
    }
    prevBtn.disabled = page === 0;
    nextBtn.disabled = !nextToken;
    if (!disposed && !document.hidden) pollTimer = setTimeout(refresh, POLL_MS);
    else if (!disposed) pollTimer = setTimeout(refresh, POLL_MS * 5);
  }

  /** Renders the job rows. */
  function render() {
    if (!lastItems.length) {
      fill(tbody, el('tr', null, el('td', { colspan: 10, class: 'muted' }, 'No jobs yet. Submit a layout above.')));
      return;
    }
    fill(
      tbody,
      ...lastItems.map((j) => {
        const p = obj(j.progress);
        const params = obj(j.parameters);
        const gens = numOr(params.generations, 0);
        const frac = gens > 0 && isNum(p.generation) ? clamp(p.generation / gens, 0, 1) : null;
        const active = j.status === 'queued' || j.status === 'running';
        const finished = j.status === 'succeeded' || j.status === 'cancelled';
        return el(
          'tr',
          { 'data-job': j.id },
          el('td', null, el('a', { href: `#/jobs/${encodeURIComponent(j.id)}`, title: j.id }, shortId(j.id))),
          el(
            'td',
            null,
            badge(j.status),
            j.error ? el('div', { class: 'err-text', title: j.error }, String(j.error).slice(0, 60)) : null,
          ),
          el('td', null, params.objective || 'makespan'),
          el('td', null, fmtDate(j.created_at)),
          el('td', null, progressCell(p, gens, frac)),
          el('td', { class: 'num' }, fmt(p.best_objective)),
          el('td', { class: 'num' }, fmt(p.best_makespan)),
          el('td', { class: 'num' }, isNum(p.best_deadlocks) ? String(p.best_deadlocks) : '—'),
          el('td', { class: 'num' }, isNum(p.elapsed_s) ? `${fmt(p.elapsed_s)} s` : '—'),
          el(
            'td',
            { class: 'actions' },
            el('a', { href: `#/jobs/${encodeURIComponent(j.id)}`, class: 'button' }, 'open'),
            finished ? el('a', { href: `#/jobs/${encodeURIComponent(j.id)}/play`, class: 'button' }, 'play') : null,
            active
              ? el(
                  'button',
                  { class: 'danger', 'data-cancel': j.id, onclick: (e) => cancelJob(j.id, e.target) },
                  'cancel',
                )
              : null,
          ),
        );
      }),
    );
  }

  /** Cancels a job and refreshes the list. */
  async function cancelJob(id, button) {
    button.disabled = true;
    try {
      await api(`/v1/jobs/${encodeURIComponent(id)}/cancel`, { method: 'POST' });
      refresh();
    } catch (err) {
      fill(listMsg, errorBox(err, `Cannot cancel ${shortId(id)}`));
      button.disabled = false;
    }
  }

  /** Uploads the layout, then submits the job with the given parameters. */
  async function submit() {
    fill(formMsg);
    const file = fileInput.files[0];
    if (!file) {
      fill(formMsg, errorBox(new Error('Choose a layout JSON file first.')));
      return;
    }
    const fd = new FormData(form);
    let layout;
    try {
      layout = JSON.parse(await file.text());
    } catch (err) {
      fill(formMsg, errorBox(new Error(`${file.name} is not valid JSON: ${err.message}`)));
      return;
    }
    const parameters = {};
    for (const k of ['population', 'generations']) if (fd.get(k)) parameters[k] = parseInt(fd.get(k), 10);
    if (fd.get('time_limit_s')) parameters.time_limit_s = parseFloat(fd.get('time_limit_s'));
    for (const k of ['strategy', 'objective']) if (fd.get(k)) parameters[k] = fd.get(k);
    const seed = String(fd.get('seed') || '').trim();
    if (seed && !/^\d+$/.test(seed)) {
      fill(formMsg, errorBox(new Error('The seed must be a non-negative integer.')));
      return;
    }
    const button = $('#submit-job', form);
    button.disabled = true;
    try {
      formMsg.textContent = `Uploading ${file.name}…`;
      const created = await api('/v1/layouts', { method: 'POST', body: layout });
      formMsg.textContent = `Layout ${created?.name ?? ''} stored (${created?.welds ?? '?'} welds, ${created?.robots ?? '?'} robots); submitting the job…`;
      // The seed is spliced in as raw digits: a u64 may not fit a JS number.
      let body = JSON.stringify({
        layout_id: created.id,
        parameters: seed ? { ...parameters, seed: '__SEED__' } : parameters,
      });
      if (seed) body = body.replace('"__SEED__"', seed);
      const job = await api('/v1/jobs', { method: 'POST', body });
      location.hash = `#/jobs/${encodeURIComponent(job.id)}`;
    } catch (err) {
      fill(formMsg, errorBox(err, 'Submission failed'));
    } finally {
      button.disabled = false;
    }
  }

  /** Refreshes at once when the tab becomes visible again. */
  const onVisible = () => {
    if (!document.hidden) refresh();
  };
  document.addEventListener('visibilitychange', onVisible);
  refresh();
  return {
    rows: () => lastItems.length,
    /** Stops timers, streams and listeners of this page. */
    dispose() {
      disposed = true;
      clearTimeout(pollTimer);
      ctl.abort();
      document.removeEventListener('visibilitychange', onVisible);
    },
  };
}

/** The first characters of an opaque id. */
function shortId(id) {
  const s = String(id ?? '');
  return s.length > 12 ? `${s.slice(0, 10)}…` : s;
}

/** Progress cell: generation count and a small bar. */
function progressCell(p, gens, frac) {
  if (!isNum(p.generation)) return el('span', { class: 'muted' }, '—');
  return el(
    'div',
    { class: 'progress' },
    el(
      'span',
      null,
      `gen ${p.generation}${gens ? ` / ${gens}` : ''}${isNum(p.front_size) ? ` · front ${p.front_size}` : ''}`,
    ),
    frac != null ? el('div', { class: 'bar' }, el('i', { style: { width: `${(frac * 100).toFixed(1)}%` } })) : null,
  );
}

// ─────────────────────────────────────────────────── job page + charts ──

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

/** Axes frame for a chart: returns the plot rectangle after drawing ticks and labels. */
function drawAxes(c, w, h, { x0, x1, y0, y1, xLabel, yLabel, yTransform, margin = { l: 58, r: 12, t: 12, b: 30 } }) {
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

/** Best / mean / worst J per generation as lines (with optional log y). */
function drawConvergence(canvas, records, w, h, log) {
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
    yTransform: useLog ? Math.log : null,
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
function drawDeadlocks(canvas, records, w, h) {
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

/**
 * The population's ranked J per generation as a heat map: x = generation,
 * y = rank (best at the top), colour = J on a log-ish scale that resolves
 * the values close to the best.
 */
function drawHeatmap(canvas, legendCanvas, records, w, h) {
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

/** A placeholder message in an empty chart. */
function drawEmpty(c, w, h, text) {
  c.fillStyle = '#141a21';
  c.fillRect(0, 0, w, h);
  c.fillStyle = '#7f8c99';
  c.font = '12px system-ui, sans-serif';
  c.textAlign = 'center';
  c.textBaseline = 'middle';
  c.fillText(text, w / 2, h / 2);
}

/**
 * The Pareto scatter: makespan (J) against robustness, the selected
 * generation's front (small, connected) and the final front (large,
 * numbered, clickable). Returns the screen positions of the final points.
 */
function drawPareto(canvas, w, h, genFront, finalFront, robustnessLabel, hover) {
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
    c.fillText(String(p.index ?? i), x + 6, y - 3);
  });
  c.textAlign = 'right';
  c.textBaseline = 'top';
  c.fillStyle = '#26c6da';
  c.fillText('● front of the selected generation', a.L + a.pw - 4, a.T + 4);
  c.fillStyle = '#ffab40';
  c.fillText('● final front (click to play)', a.L + a.pw - 4, a.T + 18);
  return out;
}

/** Live state of the job page, exposed to the test hooks. */
let jobView = null;

/** The job page: live convergence over SSE, result summary, robust front. */
function jobPage(app, id) {
  const ctl = new AbortController();
  const signal = ctl.signal;
  let disposed = false;
  const enc = encodeURIComponent(id);
  const st = {
    job: null,
    records: [],
    result: null,
    pareto: null,
    robust: false,
    frontIdx: -1,
    hover: -1,
    finalPoints: [],
    live: false,
    heat: null,
  };
  jobView = st;

  const statusEl = el('span');
  const actions = el('span', { class: 'actions' });
  const paramsEl = el('div', { class: 'params muted' });
  const liveEl = el('div', { class: 'live' });
  const msg = el('div');
  const convCanvas = el('canvas', { id: 'convergence-canvas' });
  const dlCanvas = el('canvas', { id: 'deadlocks-canvas' });
  const heatCanvas = el('canvas', { id: 'heatmap-canvas' });
  const heatLegend = el('canvas', { id: 'heatmap-legend' });
  const logBox = el('input', { type: 'checkbox', checked: true, onchange: () => schedule() });
  const convCard = el(
    'section',
    { class: 'card chart' },
    el('div', { class: 'chart-head' }, el('h3', null, 'Best J per generation'), el('label', null, logBox, ' log y')),
    convCanvas,
    dlCanvas,
  );
  const heatCard = el(
    'section',
    { class: 'card chart' },
    el('div', { class: 'chart-head' }, el('h3', null, 'Population ranked J per generation')),
    heatCanvas,
    heatLegend,
  );
  const resultEl = el('section', { class: 'card result', hidden: true });
  const frontSlider = el('input', { type: 'range', id: 'front-slider', min: 0, max: 0, step: 1, value: 0 });
  const frontLabel = el('span', { class: 'muted' });
  const paretoCanvas = el('canvas', { id: 'pareto-canvas' });
  const paretoTable = el('div');
  const paretoCard = el(
    'section',
    { class: 'card pareto', hidden: true },
    el(
      'div',
      { class: 'chart-head' },
      el('h3', null, 'Pareto front: makespan vs. robustness'),
      el('label', null, 'generation ', frontSlider),
      frontLabel,
    ),
    paretoCanvas,
    paretoTable,
  );
  frontSlider.addEventListener('input', () => {
    st.frontIdx = Number(frontSlider.value);
    schedule();
  });
  paretoCanvas.addEventListener('mousemove', (e) => {
    const hit = nearest(st.finalPoints, e.offsetX, e.offsetY);
    const i = hit ? st.pareto.indexOf(hit.point) : -1;
    paretoCanvas.style.cursor = hit ? 'pointer' : '';
    paretoCanvas.title = hit ? pointTitle(hit.point) : '';
    if (i !== st.hover) {
      st.hover = i;
      schedule();
    }
  });
  paretoCanvas.addEventListener('click', (e) => {
    const hit = nearest(st.finalPoints, e.offsetX, e.offsetY);
    if (hit) location.hash = `#/jobs/${enc}/schedules/${hit.point.index ?? st.pareto.indexOf(hit.point)}/play`;
  });

  app.append(
    el(
      'div',
      { class: 'page job-page' },
      pageHead(`Job ${shortId(id)}`, statusEl, actions, el('a', { href: '#/jobs', class: 'button' }, '← jobs')),
      paramsEl,
      liveEl,
      msg,
      el('div', { class: 'charts' }, convCard, heatCard),
      resultEl,
      paretoCard,
    ),
  );

  let pending = 0;
  /** Coalesces chart redraws into one animation frame. */
  function schedule() {
    if (!pending && !disposed)
      pending = requestAnimationFrame(() => {
        pending = 0;
        renderCharts();
      });
  }
  const ro = new ResizeObserver(() => schedule());
  ro.observe(convCard);
  ro.observe(heatCard);

  /** Adds or merges one generation record, keeping the list sorted. */
  function addRecord(r) {
    if (!r || !isNum(r.generation)) return;
    const rs = st.records;
    const last = rs[rs.length - 1];
    if (!last || r.generation > last.generation) rs.push(r);
    else {
      const gens = rs.map((x) => x.generation);
      const i = lowerBound(gens, r.generation);
      if (rs[i] && rs[i].generation === r.generation)
        rs[i] = { ...rs[i], ...Object.fromEntries(Object.entries(r).filter(([, v]) => v != null)) };
      else rs.splice(i, 0, r);
    }
    if (Array.isArray(r.front)) st.robust = true;
  }

  /** Renders the job header: status, actions, parameters, live numbers. */
  function renderHead() {
    const j = st.job;
    if (!j) return;
    fill(statusEl, badge(j.status));
    const active = j.status === 'queued' || j.status === 'running';
    fill(
      actions,
      active ? el('button', { class: 'danger', id: 'cancel-job', onclick: cancel }, 'Cancel job') : null,
      j.status === 'succeeded' || j.status === 'cancelled'
        ? el(
            'a',
            { class: 'button primary', id: 'play-best', href: `#/jobs/${enc}/play` },
            st.robust ? '▶ Play fastest' : '▶ Play best',
          )
        : null,
    );
    const p = obj(j.parameters);
    paramsEl.textContent = [
      `id ${j.id}`,
      p.objective ? `objective ${p.objective}` : null,
      isNum(p.population) ? `population ${p.population}` : null,
      isNum(p.generations) ? `generations ${p.generations}` : null,
      isNum(p.time_limit_s) ? `time limit ${p.time_limit_s} s` : null,
      p.strategy ? `strategy ${p.strategy}` : null,
      p.seed != null ? `seed ${p.seed}` : null,
      `created ${fmtDate(j.created_at)}`,
      j.finished_at ? `finished ${fmtDate(j.finished_at)}` : null,
    ]
      .filter(Boolean)
      .join(' · ');
    const last = st.records[st.records.length - 1];
    const pr = { ...obj(j.progress), ...(last || {}) };
    fill(
      liveEl,
      el('span', null, `generation ${isNum(pr.generation) ? pr.generation : '—'}`),
      el('span', null, `best J ${fmt(pr.best_objective)}`),
      el('span', null, `best makespan ${fmt(pr.best_makespan)} s`),
      el('span', null, `deadlocks ${isNum(pr.best_deadlocks) ? pr.best_deadlocks : '—'}`),
      el('span', null, `evaluations ${int(pr.evaluations)}`),
      el('span', null, `elapsed ${fmt(pr.elapsed_s)} s`),
      isNum(pr.front_size) || Array.isArray(pr.front)
        ? el('span', null, `front ${isNum(pr.front_size) ? pr.front_size : pr.front.length}`)
        : null,
      isNum(pr.hypervolume) ? el('span', null, `hypervolume ${pr.hypervolume.toPrecision(4)}`) : null,
      el(
        'span',
        { class: st.live ? 'live-dot on' : 'live-dot' },
        st.live ? 'live' : TERMINAL.has(j.status) ? 'finished' : 'connecting…',
      ),
    );
    if (j.error)
      fill(msg, el('div', { class: 'error-box' }, el('strong', null, 'Job failed'), el('div', null, String(j.error))));
  }

  /** Draws the convergence, deadlock, heat map and Pareto charts. */
  function renderCharts() {
    const cw = Math.max(260, convCard.clientWidth - 24);
    drawConvergence(convCanvas, st.records, cw, 230, logBox.checked);
    drawDeadlocks(dlCanvas, st.records, cw, 70);
    const hw = Math.max(260, heatCard.clientWidth - 24);
    st.heat = drawHeatmap(heatCanvas, heatLegend, st.records, hw, 278);
    renderPareto();
  }

  /** Updates the Pareto slider and scatter (robust jobs only). */
  function renderPareto() {
    const fronts = st.records.filter((r) => Array.isArray(r.front));
    if (!st.robust && !fronts.length && !st.pareto) return;
    paretoCard.hidden = false;
    const atEnd = st.frontIdx < 0 || st.frontIdx >= Number(frontSlider.max);
    frontSlider.max = String(Math.max(0, fronts.length - 1));
    if (atEnd) st.frontIdx = fronts.length - 1;
    frontSlider.value = String(Math.max(0, st.frontIdx));
    const rec = fronts[st.frontIdx];
    frontLabel.textContent = rec
      ? `gen ${rec.generation} · ${rec.front.length} points${isNum(rec.hypervolume) ? ` · HV ${rec.hypervolume.toPrecision(4)}` : ''}`
      : 'no per-generation front';
    const measure = st.result?.robustness;
    const label =
      measure === 'monte_carlo'
        ? 'p95 + λ·P(deadlock) (lower = robust)'
        : measure === 'slack'
          ? 'slack s (higher = robust)'
          : 'robustness';
    const w = Math.max(300, paretoCard.clientWidth - 24);
    st.finalPoints = drawPareto(paretoCanvas, w, 300, rec ? rec.front : [], st.pareto || [], label, st.hover);
  }

  /** Shows the result summary (single- or multi-objective). */
  function renderResult() {
    const r = st.result;
    if (!r) return;
    resultEl.hidden = false;
    const b = obj(r.baseline);
    const rows = [];
    /** Adds one labelled value. */
    const kv = (k, v) => rows.push(el('span', null, k), el('b', null, v));
    if (r.mode === 'robust' || r.front_size != null) {
      kv('robustness measure', String(r.robustness ?? '—'));
      kv('front size', String(r.front_size ?? st.pareto?.length ?? '—'));
      kv('hypervolume', isNum(r.hypervolume) ? r.hypervolume.toPrecision(5) : '—');
      for (const k of ['fastest', 'knee', 'most_robust']) {
        const p = r[k];
        if (p && typeof p === 'object')
          kv(
            k.replace('_', ' '),
            el(
              'span',
              null,
              `#${p.schedule_id ?? p.index ?? '?'} · makespan ${fmt(p.makespan)} s · deadlocks ${p.deadlocks ?? '—'} · robustness ${fmt(p.robustness, 2)} `,
              el('a', { href: `#/jobs/${enc}/schedules/${p.schedule_id ?? p.index ?? 0}/play` }, 'play'),
            ),
          );
        else if (isNum(p)) kv(k.replace('_', ' '), el('a', { href: `#/jobs/${enc}/schedules/${p}/play` }, `#${p}`));
      }
    } else {
      kv('objective J', fmt(r.objective));
      kv('makespan', `${fmt(r.makespan)} s`);
      kv('deadlocks', String(r.deadlocks ?? '—'));
    }
    kv('lower bound', `${fmt(r.lower_bound)} s`);
    const ms = isNum(r.makespan) ? r.makespan : r.fastest?.makespan;
    const gap = isNum(r.gap) ? r.gap : isNum(ms) && r.lower_bound > 0 ? (ms - r.lower_bound) / r.lower_bound : null;
    kv('gap to lower bound', pct(gap));
    kv(
      `baseline (${b.source ?? '—'})`,
      `J ${fmt(b.objective)} · makespan ${fmt(b.makespan)} s · deadlocks ${b.deadlocks ?? '—'}`,
    );
    const imp = isNum(r.improvement) ? r.improvement : isNum(ms) && b.makespan > 0 ? 1 - ms / b.makespan : null;
    kv(
      'improvement over baseline',
      el(
        'span',
        { class: isNum(imp) && imp > 0 ? 'good' : '' },
        `${pct(imp)} makespan${isNum(r.objective) && b.objective > 0 ? ` · ${pct(1 - r.objective / b.objective)} J` : ''}`,
      ),
    );
    kv('generations · evaluations', `${r.generations ?? '—'} · ${int(r.evaluations)}`);
    kv('elapsed · stop reason', `${fmt(r.elapsed_s)} s · ${r.stop_reason ?? '—'}`);
    kv('seed', String(r.seed ?? '—'));
    const robotsTable =
      Array.isArray(r.robots) && r.robots.length
        ? el(
            'table',
            { class: 'robots' },
            el(
              'thead',
              null,
              el(
                'tr',
                null,
                ['robot', 'completion s', 'wait s', 'welds', 'travel'].map((h) => el('th', null, h)),
              ),
            ),
            el(
              'tbody',
              null,
              r.robots.map((x) =>
                el(
                  'tr',
                  null,
                  el('td', null, String(x.id ?? x.robot ?? '')),
                  el('td', { class: 'num' }, fmt(x.completion_time)),
                  el('td', { class: 'num' }, fmt(x.wait_time)),
                  el('td', { class: 'num' }, String(x.welds ?? '—')),
                  el('td', { class: 'num' }, fmt(x.travel_distance ?? x.travel, 0)),
                ),
              ),
            ),
          )
        : null;
    fill(resultEl, el('h3', null, 'Result'), el('div', { class: 'kv wide', id: 'result-summary' }, rows), robotsTable);
  }

  /** Lists the final front with Monte Carlo figures. */
  function renderParetoTable() {
    const pts = st.pareto || [];
    if (!pts.length) return;
    fill(
      paretoTable,
      el(
        'table',
        { class: 'front' },
        el(
          'thead',
          null,
          el(
            'tr',
            null,
            [
              '#',
              'makespan s',
              'deadlocks',
              'robustness',
              'MC mean s',
              'MC p95 s',
              'added wait s',
              'P(deadlock)',
              '',
            ].map((h) => el('th', null, h)),
          ),
        ),
        el(
          'tbody',
          null,
          pts.map((p, i) => {
            const mc = obj(p.monte_carlo);
            const n = p.index ?? i;
            return el(
              'tr',
              null,
              el('td', null, String(n)),
              el('td', { class: 'num' }, fmt(p.makespan)),
              el('td', { class: 'num' }, String(p.deadlocks ?? '—')),
              el('td', { class: 'num' }, fmt(p.robustness, 2)),
              el('td', { class: 'num' }, fmt(mc.mean_makespan)),
              el('td', { class: 'num' }, fmt(mc.p95_makespan)),
              el('td', { class: 'num' }, fmt(mc.mean_added_wait)),
              el('td', { class: 'num' }, pct(mc.deadlock_probability)),
              el('td', null, el('a', { href: `#/jobs/${enc}/schedules/${n}/play` }, 'play')),
            );
          }),
        ),
      ),
    );
  }

  /** Cancels the job. */
  async function cancel() {
    try {
      await api(`/v1/jobs/${enc}/cancel`, { method: 'POST', signal });
      st.job = await api(`/v1/jobs/${enc}`, { signal });
      renderHead();
    } catch (err) {
      if (!disposed) fill(msg, errorBox(err, 'Cannot cancel'));
    }
  }

  /** Loads stored generation records (paged) to fill the charts' history. */
  async function backfill(from = 0) {
    let next = from;
    let token = null;
    let limit = 1000;
    for (let pages = 0; pages < 500 && !disposed; pages++) {
      const q = new URLSearchParams({ limit: String(limit) });
      if (token) q.set('page_token', token);
      else q.set('from', String(next));
      let res;
      try {
        res = await api(`/v1/jobs/${enc}/generations?${q}`, { signal });
      } catch (err) {
        if (pages === 0 && limit > 100 && (err.status === 400 || err.status === 422)) {
          limit = 100;
          pages--;
          continue;
        }
        throw err;
      }
      const items = Array.isArray(res) ? res : arr(res?.items);
      if (!items.length) break;
      items.forEach(addRecord);
      const lastGen = items[items.length - 1].generation;
      token = typeof res?.next_page_token === 'string' && res.next_page_token ? res.next_page_token : null;
      if (!token && (!isNum(lastGen) || lastGen < next)) break;
      next = lastGen + 1;
      schedule();
    }
  }

  /** Follows the SSE stream (reconnecting with Last-Event-ID) until a final status. */
  async function follow() {
    let lastId = st.records.length ? String(st.records[st.records.length - 1].generation) : null;
    let retry = 2000;
    while (!disposed) {
      let finished = false;
      try {
        await readEventStream(`/v1/jobs/${enc}/events`, {
          lastEventId: lastId,
          signal,
          onRetry: (ms) => {
            retry = clamp(ms, 250, 30000);
          },
          onEvent: (ev) => {
            if (ev.id != null && ev.id !== '') lastId = ev.id;
            let data;
            try {
              data = JSON.parse(ev.data);
            } catch {
              return;
            }
            if (!st.live) {
              st.live = true;
            }
            if (ev.event === 'progress') {
              addRecord(data);
              if (st.job.status === 'queued') st.job.status = 'running';
              renderHead();
              schedule();
            } else if (ev.event === 'status') {
              st.job = { ...st.job, ...obj(data) };
              if (TERMINAL.has(st.job.status)) finished = true;
              renderHead();
            }
          },
        });
      } catch (err) {
        if (disposed || err.name === 'AbortError') return;
        st.live = false;
        fill(msg, errorBox(err, 'Live updates interrupted; retrying'));
      }
      st.live = false;
      if (!finished) {
        try {
          st.job = await api(`/v1/jobs/${enc}`, { signal });
          finished = TERMINAL.has(st.job.status);
        } catch {
          /* retried below */
        }
      }
      renderHead();
      if (finished) {
        fill(msg);
        await loadFinal();
        return;
      }
      try {
        await sleep(retry, signal);
      } catch {
        return;
      }
    }
  }

  /** After the job ended: full history, result, and the final front for robust jobs. */
  async function loadFinal() {
    try {
      await backfill(0);
    } catch (err) {
      if (!disposed) msg.append(errorBox(err, 'Cannot load the generation history'));
    }
    if (st.job.status === 'failed') {
      renderHead();
      schedule();
      return;
    }
    try {
      st.result = await api(`/v1/jobs/${enc}/result`, { signal });
      if (st.result?.mode === 'robust' || st.result?.front_size != null) st.robust = true;
      renderResult();
    } catch (err) {
      if (!disposed && err.name !== 'AbortError') msg.append(errorBox(err, 'Cannot load the result'));
    }
    if (st.robust) {
      try {
        const res = await api(`/v1/jobs/${enc}/pareto`, { signal });
        st.pareto = arr(res?.items ?? res).map((p, i) => ({ ...p, index: p.index ?? p.schedule_id ?? i }));
        renderParetoTable();
      } catch (err) {
        if (!disposed && err.name !== 'AbortError') msg.append(errorBox(err, 'Cannot load the Pareto front'));
      }
    }
    renderHead();
    schedule();
  }

  /** Loads the job, then its history, then follows it live or loads the final result. */
  async function init() {
    try {
      st.job = await api(`/v1/jobs/${enc}`, { signal });
    } catch (err) {
      if (!disposed && err.name !== 'AbortError') fill(msg, errorBox(err, `Cannot load job ${id}`));
      return;
    }
    const p = obj(st.job.parameters);
    st.robust = p.objective === 'robust' || isNum(obj(st.job.progress).front_size);
    renderHead();
    schedule();
    try {
      if (TERMINAL.has(st.job.status)) {
        await loadFinal();
        return;
      }
      await backfill(0);
      renderHead();
      schedule();
    } catch (err) {
      if (disposed || err.name === 'AbortError') return;
      fill(msg, errorBox(err, 'Cannot load the generation history'));
    }
    follow();
  }

  init();
  return {
    /** Stops timers, streams and listeners of this page. */
    dispose() {
      disposed = true;
      ctl.abort();
      ro.disconnect();
      if (pending) cancelAnimationFrame(pending);
      if (jobView === st) jobView = null;
    },
  };
}

/** The final-front point nearest to (x, y) within 10 px, or null. */
function nearest(points, x, y) {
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
function pointTitle(p) {
  const mc = obj(p.monte_carlo);
  return (
    `schedule ${p.index}: makespan ${fmt(p.makespan)} s, deadlocks ${p.deadlocks ?? '—'}, robustness ${fmt(p.robustness, 2)}` +
    (isNum(mc.p95_makespan)
      ? `\nMonte Carlo: mean ${fmt(mc.mean_makespan)} s, p95 ${fmt(mc.p95_makespan)} s, added wait ${fmt(mc.mean_added_wait)} s, P(deadlock) ${pct(mc.deadlock_probability)}`
      : '') +
    '\nclick to play'
  );
}

/** Playback page of a job's best plan, or of one front schedule of a robust job. */
function playPage(app, id, schedule) {
  const ctl = new AbortController();
  const enc = encodeURIComponent(id);
  const msg = el('div');
  const sub = schedule == null ? 'best plan' : `front schedule ${schedule}`;
  const head = el(
    'div',
    { class: 'page-head compact' },
    el('h2', null, `Job ${shortId(id)} · ${sub}`),
    el('a', { href: `#/jobs/${enc}`, class: 'button' }, '← job'),
    el('a', { href: '#/jobs', class: 'button' }, 'jobs'),
    ...['json', 'chrome', 'csv'].map((f) =>
      el(
        'button',
        {
          title: `download the ${f} trace${f === 'chrome' ? ' (Perfetto, chrome://tracing)' : ''}`,
          onclick: () =>
            downloadTrace(
              `/v1/jobs/${enc}${schedule == null ? '' : `/schedules/${encodeURIComponent(schedule)}`}/trace?format=${f}`,
              `${id}${schedule == null ? '' : `-s${schedule}`}.trace.${f === 'csv' ? 'csv' : f === 'chrome' ? 'chrome.json' : 'json'}`,
              msg,
            ),
        },
        `↓ ${f}`,
      ),
    ),
    msg,
  );
  const wrap = el('div', { class: 'page play-page' }, head);
  app.append(wrap);
  const player = new Player(wrap, { showGaps: schedule != null });
  const path =
    schedule == null
      ? `/v1/jobs/${enc}/trace?format=json`
      : `/v1/jobs/${enc}/schedules/${encodeURIComponent(schedule)}/trace?format=json`;
  (async () => {
    try {
      const trace = await api(path, { signal: ctl.signal });
      player.load(trace);
      if (schedule == null) {
        const job = await api(`/v1/jobs/${enc}`, { signal: ctl.signal }).catch(() => null);
        if (obj(job?.parameters).objective === 'robust') player.setShowGaps(true);
      }
    } catch (err) {
      if (err.name !== 'AbortError') fill(msg, errorBox(err, 'Cannot load the trace'));
    }
  })();
  return {
    /** Stops timers, streams and listeners of this page. */
    dispose() {
      ctl.abort();
      player.dispose();
    },
  };
}

/** Downloads a trace through fetch (so the bearer token is sent) and saves it as a file. */
async function downloadTrace(path, name, msg) {
  try {
    const res = await api(path, { raw: true, headers: { Accept: '*/*' } });
    if (!res.ok) throw await problemOf(res);
    const url = URL.createObjectURL(await res.blob());
    const a = el('a', { href: url, download: name });
    document.body.append(a);
    a.click();
    a.remove();
    setTimeout(() => URL.revokeObjectURL(url), 10_000);
  } catch (err) {
    fill(msg, errorBox(err, 'Download failed'));
  }
}

/** File mode: open a json trace from disk (input or drag & drop), no server job. */
function filePage(app) {
  const input = el('input', { type: 'file', id: 'trace-file', accept: '.json,application/json' });
  const msg = el('div');
  const nameEl = el(
    'span',
    { class: 'muted' },
    'Drop a weldpath json trace here, or choose a file. Make one with: weldpath simulate LAYOUT PLAN --trace out.json',
  );
  const drop = el(
    'div',
    { class: 'page-head compact drop' },
    el('h2', null, 'Trace file'),
    el('label', { class: 'button' }, 'Open…', input),
    nameEl,
    msg,
  );
  const wrap = el('div', { class: 'page play-page file-page' }, drop);
  app.append(wrap);
  const player = new Player(wrap, { showGaps: false });
  /** Reads and loads a dropped or chosen file. */
  const open = async (file) => {
    fill(msg);
    try {
      const s = player.load(await file.text());
      nameEl.textContent = `${file.name} · ${s.robots} robots · ${s.welds} welds · ${s.motions} motions`;
    } catch (err) {
      fill(msg, errorBox(err, `Cannot open ${file.name}`));
    }
  };
  input.addEventListener('change', () => input.files[0] && open(input.files[0]));
  /** Drag over: accept the drop and highlight the page. */
  const over = (e) => {
    e.preventDefault();
    wrap.classList.add('dragging');
  };
  /** Drag left: remove the highlight. */
  const leave = () => wrap.classList.remove('dragging');
  /** Drop: open the first dropped file. */
  const dropped = (e) => {
    e.preventDefault();
    leave();
    const f = e.dataTransfer?.files?.[0];
    if (f) open(f);
  };
  wrap.addEventListener('dragover', over);
  wrap.addEventListener('dragleave', leave);
  wrap.addEventListener('drop', dropped);
  return {
    player,
    setName: (t) => {
      nameEl.textContent = t;
    },
    /** Stops timers, streams and listeners of this page. */
    dispose() {
      player.dispose();
    },
  };
}

/** Renders the page for the current hash route. */
function route() {
  if (currentPage) {
    try {
      currentPage.dispose();
    } catch (err) {
      console.warn('dispose failed', err);
    }
    currentPage = null;
  }
  const app = $('#app');
  fill(app);
  const hash = location.hash.replace(/^#/, '').split('?')[0] || '/jobs';
  const parts = hash
    .split('/')
    .filter(Boolean)
    .map((p) => {
      try {
        return decodeURIComponent(p);
      } catch {
        return p;
      }
    });
  for (const a of document.querySelectorAll('[data-nav]'))
    a.classList.toggle('active', a.dataset.nav === (parts[0] || 'jobs'));
  if (parts[0] === 'jobs' && parts.length === 1) currentPage = jobsPage(app);
  else if (parts[0] === 'jobs' && parts.length === 2) currentPage = jobPage(app, parts[1]);
  else if (parts[0] === 'jobs' && parts.length === 3 && parts[2] === 'play')
    currentPage = playPage(app, parts[1], null);
  else if (parts[0] === 'jobs' && parts.length === 5 && parts[2] === 'schedules' && parts[4] === 'play')
    currentPage = playPage(app, parts[1], parts[3]);
  else if (parts[0] === 'file') currentPage = filePage(app);
  else {
    app.append(
      el(
        'div',
        { class: 'page' },
        pageHead('Not found'),
        el('p', null, 'No such page. ', el('a', { href: '#/jobs' }, 'Go to the jobs.')),
      ),
    );
    currentPage = { dispose() {} };
  }
  document.title = `weldpath · ${parts[0] || 'jobs'}`;
}

// ─────────────────────────────────────────────────────────── test hooks ──

/** Loads a trace into file mode (switching to #/file first when needed). */
function hookLoadTrace(trace) {
  if (!currentPage?.player || location.hash !== '#/file') {
    history.pushState(null, '', '#/file');
    route();
  }
  const s = currentPage.player.load(trace);
  currentPage.setName?.(`loaded by script · ${s.robots} robots · ${s.welds} welds · ${s.motions} motions`);
  return s;
}

window.weldpathViewer = {
  /** The playback time, s. */
  currentTime: () => (activePlayer ? activePlayer.time : 0),
  /** The run's duration (makespan), s. */
  duration: () => (activePlayer?.model ? activePlayer.model.duration : 0),
  /** Robot positions at the current time, {id: [x, y]} in mm. */
  robotPositions: () => (activePlayer ? activePlayer.positions() : {}),
  /** Bars drawn in the Gantt's bar layer. */
  ganttBarCount: () => (activePlayer?.model ? activePlayer.gantt.barCount : 0),
  /** Draw time (ms) of the last ~300 animation frames. */
  frameTimes: () => frameTimes.slice(),
  /** True once the table with its trace has been drawn. */
  tableDrawn: () => Boolean(activePlayer?.model && activePlayer.table.drawn && activePlayer.tableCanvas.width > 50),
  /** Sets the playback time, s. */
  setTime: (t) => activePlayer?.setTime(t),
  /** Loads a trace object (or JSON text) in file mode; returns its summary. */
  loadTrace: hookLoadTrace,
  /** Starts playback. */
  play: () => activePlayer?.play(),
  /** Pauses playback. */
  pause: () => activePlayer?.pause(),
  /** True while playing. */
  isPlaying: () => Boolean(activePlayer?.playing),
  /** Sets the speed factor. */
  setSpeed: (x) => activePlayer?.setSpeed(x),
  /** Jumps to the next wait; returns its start or null. */
  nextWait: () => activePlayer?.nextWait() ?? null,
  /** Jumps to the next deadlock; returns its time or null. */
  nextDeadlock: () => activePlayer?.nextDeadlock() ?? null,
  /** Summary of the loaded trace, or null. */
  traceSummary: () => activePlayer?.summary() ?? null,
  /** Finished weld segments at the current time. */
  weldsDone: () => (activePlayer?.model ? upperBound(activePlayer.model.weldSegEnds, activePlayer.time) : 0),
  /** Robot states at the current time: {id: {phase, kind, waitingFor, deadlock}}. */
  robotStates: () => {
    const out = {};
    const p = activePlayer;
    if (!p?.model) return out;
    const states = p.model.robots.map((r) => robotStateAt(r, p.time, newState()));
    applyDeadlocks(p.model, p.time, states);
    p.model.robots.forEach((r, i) => {
      const s = states[i];
      out[r.id] = {
        phase: s.phase,
        kind: s.kind,
        waitingFor: s.wait ? s.wait.partners : [],
        deadlock: Boolean(s.deadlock),
      };
    });
    return out;
  },
  /** Gantt: number of gap connectors and the slack. */
  ganttGaps: () =>
    activePlayer?.model
      ? { shown: activePlayer.showGaps, gaps: activePlayer.model.gaps.length, slack: activePlayer.model.slack }
      : null,
  /** Job rows shown on the jobs page. */
  jobsListed: () => (currentPage?.rows ? currentPage.rows() : 0),
  /** The job page's chart state. */
  jobChart: () =>
    jobView
      ? {
          status: jobView.job?.status ?? null,
          generations: jobView.records.length,
          lastGeneration: jobView.records.length ? jobView.records[jobView.records.length - 1].generation : null,
          ranked: jobView.records.filter((r) => Array.isArray(r.ranked)).length,
          heatmapColumns: jobView.heat?.columns ?? 0,
          result: Boolean(jobView.result),
          robust: jobView.robust,
          fronts: jobView.records.filter((r) => Array.isArray(r.front)).length,
          paretoPoints: jobView.finalPoints.length,
        }
      : null,
  /** Screen positions (CSS px in the canvas) of the final Pareto points. */
  paretoScreenPoints: () => (jobView ? jobView.finalPoints.map((p) => ({ x: p.x, y: p.y, index: p.point.index })) : []),
  /** The current route (hash). */
  route: () => location.hash,
};

// ──────────────────────────────────────────────────────────────── start ──

// Cancel is a plain button so that Enter in the token field means "use token".
$('#token-cancel')?.addEventListener('click', () => $('#token-dialog').close('cancel'));
$('#auth-button')?.addEventListener('click', () => {
  authDeclined = false;
  askToken(null).then(
    () => route(),
    () => {},
  );
});
window.addEventListener('hashchange', route);
route();

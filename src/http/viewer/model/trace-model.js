// @ts-check
import { arr, numOr, obj, pt, upperBound } from '../util/num.js';

/** A distinct colour for the i-th boundary region (golden-angle hues). */
function regionColor(i) {
  return `hsl(${(i * 137.508 + 200) % 360}, 72%, 60%)`;
}

/**
 * Turns a weldpath-trace JSON into arrays ready for playback: per-robot
 * motion arrays (for binary search by time), weld segments sorted by end,
 * regions with colours, occupancy intervals with overlap marks and gaps,
 * and sorted lists of waits and deadlocks. Missing fields get defaults.
 */
export function buildModel(input) {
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

// @ts-check
import { EVENT_KINDS, TRACE_VERSION } from '../constants.js';
import { arr, isNum, numOr, obj, pt } from '../util/num.js';

/** Robot colours for reach frames and weld lines. */
const ROBOT_PALETTE = [
  '#4fc3f7',
  '#aed581',
  '#fff176',
  '#ba68c8',
  '#4db6ac',
  '#f48fb1',
  '#9fa8da',
  '#dce775',
  '#80cbc4',
  '#bcaaa4',
  '#81d4fa',
  '#e6ee9c',
];

/**
 * Region colours: twelve distinct hues with no red, orange or magenta, which
 * mean deadlock, wait and overlap.
 */
const REGION_PALETTE = [
  '#4e9be6',
  '#59a14f',
  '#edc948',
  '#76b7b2',
  '#b07aa1',
  '#9c755f',
  '#a0cbe8',
  '#8cd17d',
  '#b6992d',
  '#499894',
  '#d4a6c8',
  '#bab0ac',
];

/**
 * The colour of the i-th boundary region.
 *
 * @param {number} i
 */
function regionColor(i) {
  return REGION_PALETTE[i % REGION_PALETTE.length];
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
  if (trace.version !== TRACE_VERSION)
    throw new Error(
      `This is a version ${trace.version ?? '?'} trace; the viewer reads version ${TRACE_VERSION} (events, gaps, slack and robot figures). Write it again with this weldpath: weldpath simulate LAYOUT PLAN --trace FILE.`,
    );
  /** @type {string[]} what is wrong with the file, shown above the playback */
  const warnings = [];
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
      color: ROBOT_PALETTE[robots.length % ROBOT_PALETTE.length],
      home,
      reachMin: pt(src.reach_min, null),
      reachMax: pt(src.reach_max, null),
      service: pt(src.service_position, null),
      /** @type {number[] | null} where it stands at a re-planned trace's t0, until its first motion */
      at0: null,
      /** down until then, s (−∞: available, +∞: for good) */
      downUntil: -Infinity,
      /** lifted out of the way while down */
      absent: false,
    });
    robotIndex.set(id, robots.length - 1);
    return robots.length - 1;
  };
  for (const r of arr(cell.robots)) if (r && r.id != null) addRobot(String(r.id), r);
  const declared = robots.length;
  for (const m of trace.motions) if (m && m.robot != null) addRobot(String(m.robot), { home: m.from });
  for (const o of arr(trace.occupancy)) if (o && o.robot != null) addRobot(String(o.robot), {});
  if (robots.length > declared)
    warnings.push(
      `Robots ${robots
        .slice(declared)
        .map((r) => r.id)
        .join(', ')} are not in the cell but have motions or occupancy.`,
    );

  // A re-planned trace: its t0, where the robots stand then, which are down, the welds done before.
  const start = trace.start == null ? null : obj(trace.start);
  const t0 = start && isNum(start.t0) ? start.t0 : 0;
  for (const a of arr(start?.robots)) {
    const r = a && a.id != null ? robots[robotIndex.get(String(a.id)) ?? -1] : undefined;
    if (!r) continue;
    r.at0 = pt(a.position, null);
    r.downUntil = a.available_from === 'never' ? Infinity : isNum(a.available_from) ? a.available_from : -Infinity;
    r.absent = a.when_down === 'absent';
  }
  const doneBefore = arr(start?.done)
    .filter((w) => w && w.id != null)
    .map((w) => {
      const s = pt(w.start);
      const e = pt(w.end, s);
      return { id: String(w.id), sx: s[0], sy: s[1], ex: e[0], ey: e[1] };
    });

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
        shared: arr(w.candidates).length > 1,
        candidates: arr(w.candidates).map(String),
      };
    });
  const weldIndex = new Map(welds.map((w, i) => [w.id, i]));

  // Per-robot motion arrays, sorted by start.
  /** @type {Record<string, unknown>[][]} the trace's motion records of each robot */
  const per = robots.map(() => []);
  for (const m of trace.motions) if (m && m.robot != null) per[robotIndex.get(String(m.robot))].push(m);
  const weldSegs = [];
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
    /** @type {number[]} */
    const home = r.home ?? (n ? pt(list[0].from) : [0, 0]);
    r.home = home;
    list.forEach((m, i) => {
      const s = numOr(m.start);
      const e = Math.max(s, numOr(m.end, s));
      /** @type {number[]} */
      const previous = i ? [r.tx[i - 1], r.ty[i - 1]] : home;
      const f = pt(m.from, previous);
      const t = pt(m.to, f);
      r.start[i] = s;
      r.end[i] = e;
      r.fx[i] = f[0];
      r.fy[i] = f[1];
      r.tx[i] = t[0];
      r.ty[i] = t[1];
      r.wait[i] = Math.max(0, numOr(m.wait_before));
      r.kind[i] = typeof m.kind === 'string' ? m.kind : 'approach';
      const wi = m.weld != null ? (weldIndex.get(String(m.weld)) ?? -1) : -1;
      r.weld[i] = wi;
      // The side the robot body sits on while the torch is down: perpendicular
      // to the weld, towards the robot's home.
      let nx = 0;
      let ny = 1;
      const hx = home[0] - f[0];
      const hy = home[1] - f[1];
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
      maxEnd = Math.max(maxEnd, e);
    });
  });
  weldSegs.sort((a, b) => a.end - b.end);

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
  const declaredRegions = regions.length;
  /**
   * @typedef {object} Occupancy a robot's stay in a boundary region
   * @property {number} region
   * @property {number} robot
   * @property {number} start
   * @property {number} end
   * @property {boolean} overlap another robot is in the region at the same time
   * @property {{ start: number, end: number, partner: number }[]} overlapSegs
   */
  /** @type {Occupancy[]} */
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
  if (regions.length > declaredRegions)
    warnings.push(
      `Occupancy names unknown regions ${regions
        .slice(declaredRegions)
        .map((b) => b.id)
        .join(', ')}.`,
    );
  /** @type {Occupancy[][]} */
  const occByRobot = robots.map(() => []);
  occupancy.forEach((o) => occByRobot[o.robot].push(o));
  occByRobot.forEach((l) => l.sort((a, b) => a.start - b.start));

  // Overlaps, gaps and slack as the trace states them (computed in weldpath, not here).
  /** The occupancy interval of robot ri in region gi that covers [s, e], if any. */
  const visit = (gi, ri, s, e) =>
    occByRobot[ri]?.find((o) => o.region === gi && o.start <= s + 1e-9 && e <= o.end + 1e-9) ?? null;
  const overlaps = [];
  for (const v of arr(trace.overlaps)) {
    const gi = regionIndex.get(String(v?.region));
    const pair = arr(v?.robots).map((id) => robotIndex.get(String(id)));
    if (gi == null || pair.length !== 2 || pair.some((x) => x == null)) {
      warnings.push(`An overlap names an unknown region or robot (${v?.region}, ${arr(v?.robots).join(', ')}).`);
      continue;
    }
    const ov = { region: gi, robots: pair, start: numOr(v.start), end: numOr(v.end) };
    overlaps.push(ov);
    for (let k = 0; k < 2; k++) {
      const o = visit(gi, pair[k], ov.start, ov.end);
      if (o) {
        o.overlap = true;
        o.overlapSegs.push({ start: ov.start, end: ov.end, partner: pair[1 - k] });
      }
    }
  }
  const gaps = [];
  for (const g of arr(trace.gaps)) {
    const gi = regionIndex.get(String(g?.region));
    const a = robotIndex.get(String(g?.earlier));
    const b = robotIndex.get(String(g?.later));
    if (gi == null || a == null || b == null) {
      warnings.push(`A gap names an unknown region or robot (${g?.region}).`);
      continue;
    }
    gaps.push({ region: gi, earlier: a, later: b, gap: numOr(g.gap), from: numOr(g.from), to: numOr(g.to) });
  }
  /** @type {typeof gaps[number] | null} */
  let minGap = null;
  for (const g of gaps) if (!minGap || g.gap < minGap.gap) minGap = g;
  const slack = isNum(trace.slack) ? trace.slack : null;

  // Waits and deadlocks: the trace's event list, in time order.
  const events = [];
  for (const e of arr(trace.events)) {
    const ri = robotIndex.get(String(e?.robot));
    if (ri == null) {
      warnings.push(`An event names an unknown robot ${e?.robot}.`);
      continue;
    }
    const kind = EVENT_KINDS.includes(e.kind) ? e.kind : null;
    if (!kind) {
      warnings.push(`Unknown event kind ${e.kind}; it is not shown.`);
      continue;
    }
    const time = numOr(e.time);
    const duration = Math.max(0, numOr(e.duration));
    events.push({
      kind,
      time,
      end: time + duration,
      duration,
      robot: ri,
      partners: arr(e.partners).map(String),
      weld: e.weld == null ? null : String(e.weld),
    });
  }
  events.sort((a, b) => a.time - b.time);
  events.forEach((e, i) => {
    e.index = i;
  });
  const interlocks = interlocksOf(trace, robotIndex, warnings);
  // An interlock wait names the latch that held it.
  for (const e of events)
    if (e.kind === 'interlock_wait')
      e.latch = interlocks.find((l) => l.held && l.robot === e.robot && Math.abs(l.start - e.end) <= 1e-6) ?? null;
  const waits = events.filter((e) => e.kind === 'wait' || e.kind === 'interlock_wait');
  const deadlocks = events.filter((e) => e.kind === 'deadlock');
  for (const d of deadlocks) maxEnd = Math.max(maxEnd, d.time);

  const makespan = numOr(summary.makespan, maxEnd);
  checkSummary(summary, robots, welds, weldSegs, maxEnd, warnings);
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
    overlaps,
    events,
    waits,
    waitStarts: waits.map((w) => w.time),
    eventTimes: events.map((e) => e.time),
    deadlocks,
    deadlockTimes: deadlocks.map((d) => d.time),
    execution: trace.execution === 'interlocked' ? 'interlocked' : 'free',
    replanned: start != null,
    t0,
    doneBefore,
    interlocks,
    makespan,
    duration,
    summary,
    figures: robotFigures(trace, robotIndex),
    warnings,
  };
}

/**
 * Compares the summary with the motions, and the motions with the cell, so
 * that a truncated or edited file is reported rather than shown as if whole.
 */
function checkSummary(summary, robots, welds, weldSegs, maxEnd, warnings) {
  const near = (a, b) => Math.abs(a - b) <= 1e-6 * Math.max(1, Math.abs(a), Math.abs(b));
  if (!isNum(summary.makespan)) warnings.push('The summary has no makespan.');
  else if (!near(summary.makespan, maxEnd))
    warnings.push(
      `The summary's makespan ${summary.makespan.toFixed(1)} s does not match the motions, which end at ${maxEnd.toFixed(1)} s.`,
    );
  const welded = new Set(weldSegs.map((w) => w.weld));
  const missing = welds.filter((_, i) => !welded.has(i));
  if (missing.length)
    warnings.push(
      `${missing.length} of ${welds.length} welds have no weld motion (${missing
        .slice(0, 3)
        .map((w) => w.id)
        .join(', ')}${missing.length > 3 ? ', …' : ''}): is the motions list truncated?`,
    );
  let wait = 0;
  for (const r of robots) for (let i = 0; i < r.n; i++) wait += r.wait[i];
  if (isNum(summary.total_wait) && !near(summary.total_wait, wait))
    warnings.push(
      `The summary's total wait ${summary.total_wait.toFixed(1)} s does not match the motions' ${wait.toFixed(1)} s.`,
    );
  for (const s of arr(summary.robots)) {
    const r = robots.find((x) => x.id === String(s?.id));
    if (!r) continue;
    const n = new Set(weldSegs.filter((w) => w.robot === r.idx).map((w) => w.weld)).size;
    if (isNum(s.welds) && s.welds !== n)
      warnings.push(`The summary gives ${r.id} ${s.welds} welds; its motions weld ${n}.`);
  }
}

/**
 * Each robot's completion, work, wait, welds and bottleneck flag, as the
 * trace states them, in robot order.
 */
function robotFigures(trace, robotIndex) {
  return arr(trace.robots)
    .filter((f) => f && robotIndex.has(String(f.id)))
    .map((f) => ({
      id: String(f.id),
      robot: robotIndex.get(String(f.id)),
      completion: numOr(f.completion),
      work: numOr(f.work),
      wait: numOr(f.wait),
      welds: numOr(f.welds),
      bottleneck: f.bottleneck === true,
    }));
}

/**
 * @typedef {object} TraceInterlock
 * @property {number} robot the waiting robot's index
 * @property {number} step its step: the index in its motions
 * @property {number} from the releasing robot's index
 * @property {number} fromStep the releasing robot's step
 * @property {number} progress the latch's fraction of that step
 * @property {number} released when the latch held, s
 * @property {number} start when the waiting step started, s
 * @property {boolean} held the latch held the step back
 */

/**
 * The trace's interlocks, each an arrow from the releasing step to the waiting step.
 *
 * @param {any} trace
 * @param {Map<string, number>} robotIndex
 * @param {string[]} warnings
 * @returns {TraceInterlock[]}
 */
function interlocksOf(trace, robotIndex, warnings) {
  /** @type {TraceInterlock[]} */
  const out = [];
  let unknown = 0;
  for (const l of arr(trace.interlocks)) {
    const robot = robotIndex.get(String(l?.robot));
    const from = robotIndex.get(String(l?.wait_for?.robot));
    if (robot == null || from == null || !isNum(l.released) || !isNum(l.start)) {
      unknown++;
      continue;
    }
    out.push({
      robot,
      step: numOr(l.step, 0),
      from,
      fromStep: numOr(l.wait_for.step, 0),
      progress: numOr(l.wait_for.progress, 0),
      released: l.released,
      start: l.start,
      held: l.held === true,
    });
  }
  if (unknown) warnings.push(`${unknown} interlocks name an unknown robot or lack their times; they are not drawn.`);
  return out;
}

// @ts-check
import { DEADLOCK_COLOR, DOWN_COLOR, IDLE_COLOR, KIND_COLORS, TORCH_KINDS, WAIT_COLOR } from '../constants.js';
import { upperBound } from '../util/num.js';

/** A fresh, reusable per-robot state object. */
export function newState() {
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
    down: false,
  };
}

/**
 * The state of robot r at time t, written into s (no allocation): position
 * (home, or where it stood at a re-planned trace's t0, before its first motion, linear during a motion, the previous `to`
 * while waiting or parked), the motion kind, the wait and the torch depth.
 */
export function robotStateAt(r, t, s) {
  s.wait = null;
  s.deadlock = null;
  s.partnerOf = null;
  s.torch = 0;
  s.frac = 0;
  s.down = t < r.downUntil;
  const i = upperBound(r.start, t) - 1;
  s.motion = i;
  if (i < 0) {
    const at = r.at0 ?? r.home;
    s.x = at[0];
    s.y = at[1];
    s.kind = null;
    if (r.n && r.wait[0] > 0 && t >= r.start[0] - r.wait[0]) {
      s.phase = 'wait';
      s.wait = { since: r.start[0] - r.wait[0], until: r.start[0], partners: r.motions[0].waited_for || [] };
    } else s.phase = r.at0 ? 'idle' : 'home';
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
export function applyDeadlocks(model, t, states) {
  const ds = model.deadlocks;
  for (let k = 0; k < ds.length; k++) {
    const d = ds[k];
    if (d.time > t) break;
    if (t > d.until) continue;
    states[d.robot].deadlock = d;
    for (const p of d.partners) {
      const pi = model.robotIndex.get(p);
      if (pi != null && !states[pi].deadlock) states[pi].partnerOf = d;
    }
  }
}

/** The frame colour for a robot state. */
export function frameColor(s) {
  if (s.deadlock || s.partnerOf) return DEADLOCK_COLOR;
  if (s.down) return DOWN_COLOR;
  if (s.phase === 'wait') return WAIT_COLOR;
  if (s.phase === 'move') return KIND_COLORS[s.kind] || '#ffffff';
  return IDLE_COLOR;
}

/** A short human text for a robot state (status panel). */
export function stateText(s) {
  if (s.deadlock) return `deadlock with ${s.deadlock.partners.join(', ') || '?'}`;
  if (s.down) return 'down';
  if (s.phase === 'wait') return `waits for ${s.wait.partners.join(', ') || '?'}`;
  if (s.phase === 'move') return s.kind;
  if (s.phase === 'done') return 'finished';
  if (s.phase === 'home') return 'at home';
  return 'idle';
}

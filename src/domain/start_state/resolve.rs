//! Validating a start state against a layout and building the residual
//! layout of the remaining welds, which carries the resolved [`Start`].

use std::collections::HashMap;
use std::sync::Arc;

use serde_json::Value;

use super::{Availability, RobotStart, Start, StartState, WhenDown};
use crate::domain::geometry::{Aabb, Region, Vec2, distance};
use crate::domain::layout::{Layout, LayoutLimits, RobotIndex, WeldIndex};
use crate::domain::motion::{Motion, MotionKind, NO_WELD, append_motions};
use crate::domain::plan::Plan;
use crate::domain::validation::{Collector, Problems, pointer_token};

/// Positions may lie this far outside a reach rectangle (mm): rounding.
const REACH_TOLERANCE: f64 = 1e-6;
/// A motion under way must end this close (mm) to where its weld's cycle,
/// or a return, ends: the target a controller was programmed with.
const TARGET_TOLERANCE: f64 = 1e-3;

/// The remaining problem of a start state: a layout of the welds not done,
/// carrying the state, so that every simulator and solver built on it plans
/// and simulates from `t0`.
#[derive(Debug, Clone)]
pub struct Residual {
    /// The layout of the remaining welds; `layout.start` is the state.
    pub layout: Layout,
    /// For every weld of the residual layout, its index in the full layout.
    pub welds: Vec<WeldIndex>,
    /// The state it was built from.
    pub state: StartState,
}

impl Residual {
    /// The resolved start.
    pub fn start(&self) -> &Start {
        // A residual layout is only ever built with its start.
        self.layout.start.as_deref().unwrap_or_else(|| unreachable!("a residual layout carries its start"))
    }

    /// The remaining part of a plan for the full layout: its done welds dropped.
    pub fn project(&self, full: &Layout, plan: &Plan) -> Plan {
        let to_residual: HashMap<&str, WeldIndex> =
            self.layout.welds.iter().enumerate().map(|(i, w)| (w.id.as_str(), i)).collect();
        Plan {
            sequences: plan
                .sequences
                .iter()
                .map(|seq| seq.iter().filter_map(|&w| to_residual.get(full.welds[w].id.as_str()).copied()).collect())
                .collect(),
        }
    }

    /// Reads a plan for this state: a plan of the remaining welds, or a full
    /// plan of the layout whose done welds are skipped.
    pub fn read_plan(&self, full: &Layout, doc: &Value) -> Result<Plan, Problems> {
        match Plan::from_value(&self.layout, doc) {
            Ok(plan) => Ok(plan),
            Err(remaining) => match Plan::from_value(full, doc) {
                Ok(plan) => {
                    let projected = self.project(full, &plan);
                    projected.validate(&self.layout)?;
                    Ok(projected)
                }
                Err(_) => Err(remaining),
            },
        }
    }
}

impl StartState {
    /// Validates the state against `layout`, reporting every problem with
    /// its JSON pointer, and builds the residual layout of the remaining welds.
    pub fn residual(&self, layout: &Layout) -> Result<Residual, Problems> {
        let mut c = Collector::default();
        let t0 = self.t0;
        if !(t0.is_finite() && t0 >= 0.0) {
            return Err(Problems::single("/t0", "must be a finite time ≥ 0 s"));
        }
        let weld_of: HashMap<&str, WeldIndex> =
            layout.welds.iter().enumerate().map(|(i, w)| (w.id.as_str(), i)).collect();
        let mut done_at: Vec<Option<usize>> = vec![None; layout.welds.len()];
        for (i, id) in self.done.iter().enumerate() {
            match weld_of.get(id.as_str()) {
                None => c.push(&format!("/done/{i}"), format!("unknown weld {id:?}")),
                Some(&w) => match done_at[w] {
                    Some(j) => c.push(&format!("/done/{i}"), format!("weld {id:?} is done twice (also /done/{j})")),
                    None => done_at[w] = Some(i),
                },
            }
        }
        // Robots, each once, in layout order.
        let mut entry: Vec<Option<usize>> = vec![None; layout.robots.len()];
        for (i, robot) in self.robots.iter().enumerate() {
            match layout.robot_index(&robot.id) {
                None => c.push(&format!("/robots/{i}/id"), format!("unknown robot {:?}", robot.id)),
                Some(r) if entry[r].is_some() => {
                    c.push(&format!("/robots/{i}/id"), format!("robot {:?} is listed twice", robot.id))
                }
                Some(r) => entry[r] = Some(i),
            }
        }
        for (r, e) in entry.iter().enumerate() {
            if e.is_none() {
                c.push("/robots", format!("robot {:?} is missing", layout.robots[r].id));
            }
        }
        let mut ranks: HashMap<u64, usize> = HashMap::new();
        let mut robots = Vec::with_capacity(layout.robots.len());
        for (r, e) in entry.iter().enumerate() {
            let Some(i) = *e else { continue };
            if let Some(s) = self.robot_start(layout, r, i, &weld_of, &done_at, &mut ranks, &mut c) {
                robots.push(s);
            }
        }
        // Every remaining weld needs a robot that will ever be available.
        let never = |r: RobotIndex| entry[r].is_some_and(|i| self.robots[i].available_from == Availability::Never);
        for (w, weld) in layout.welds.iter().enumerate() {
            if done_at[w].is_none() && weld.candidates().iter().all(|&r| never(r)) {
                let first = weld.candidates()[0];
                let names: Vec<&str> = weld.candidates().iter().map(|&r| layout.robots[r].id.as_str()).collect();
                c.push(
                    &format!("/robots/{}/available_from", entry[first].unwrap_or(0)),
                    format!(
                        "weld {:?} is not done and no available robot can reach it (only {}, down for good)",
                        weld.id,
                        names.join(", ")
                    ),
                );
            }
        }
        for (id, &t) in &self.not_before {
            let path = format!("/not_before/{}", pointer_token(id));
            if !weld_of.contains_key(id.as_str()) {
                c.push(&path, format!("unknown weld {id:?}"));
            } else if !t.is_finite() {
                c.push(&path, "must be a finite time in s");
            }
        }
        c.into_result()?;
        self.build(layout, robots, &done_at)
    }

    /// Validates robot `r`'s entry `i` and resolves it.
    #[allow(clippy::too_many_arguments)]
    fn robot_start(
        &self,
        layout: &Layout,
        r: RobotIndex,
        i: usize,
        weld_of: &HashMap<&str, WeldIndex>,
        done_at: &[Option<usize>],
        ranks: &mut HashMap<u64, usize>,
        c: &mut Collector,
    ) -> Option<RobotStart> {
        let t0 = self.t0;
        let at = &self.robots[i];
        let robot = &layout.robots[r];
        let path = format!("/robots/{i}");
        let mut ok = true;
        let mut fail = |c: &mut Collector, p: String, m: String| {
            c.push(&p, m);
            ok = false;
        };
        let p = at.position;
        if !robot.reach.contains(p, REACH_TOLERANCE) && p != robot.home {
            fail(c, format!("{path}/position"), format!("[{}, {}] is outside robot {:?}'s reach", p.x, p.y, robot.id));
        }
        let h = at.heading;
        if (h.length() - 1.0).abs().is_nan() || (h.length() - 1.0).abs() > 1e-6 {
            fail(c, format!("{path}/heading"), "must be a unit vector".into());
        }
        let down_until = match at.available_from {
            Availability::Available => f64::NEG_INFINITY,
            Availability::Until(u) if u <= t0 => f64::NEG_INFINITY,
            Availability::Until(u) => u,
            Availability::Never => f64::INFINITY,
        };
        let down = down_until > t0;
        let mut pending = None;
        let mut waiting_for = None;
        if let Some(pd) = &at.pending {
            if !(pd.time >= t0 && pd.time.is_finite()) {
                fail(c, format!("{path}/pending/time"), format!("must be a time ≥ t0 = {t0} s"));
            }
            if pd.rank > 1 << 53 {
                fail(c, format!("{path}/pending/rank"), "must be at most 2^53".into());
            } else if let Some(&j) = ranks.get(&pd.rank) {
                fail(c, format!("{path}/pending/rank"), format!("rank {} is also /robots/{j}/pending/rank", pd.rank));
            } else {
                ranks.insert(pd.rank, i);
            }
            if let Some(id) = &pd.waiting_for {
                match layout.robot_index(id) {
                    Some(m) if m != r => waiting_for = Some(m),
                    _ => fail(c, format!("{path}/pending/waiting_for"), format!("{id:?} is not another robot")),
                }
            }
            pending = Some((pd.time, pd.rank));
        }
        let mut s = RobotStart {
            from: p,
            to: p,
            start: t0,
            end: t0,
            moving: false,
            heading: h,
            envelope: Aabb { min: p, max: p },
            remainder: Vec::new(),
            carried: None,
            pending,
            waiting_for,
            down_until,
            absent: down && at.when_down == WhenDown::Absent,
            when_down: at.when_down,
        };
        if let Some(ip) = &at.in_progress {
            let ipath = format!("{path}/in_progress");
            if !(ip.start <= t0 && ip.start <= ip.end && ip.end.is_finite() && ip.start.is_finite()) {
                fail(c, format!("{ipath}/end"), format!("needs start ≤ t0 = {t0} s and start ≤ end"));
            }
            for (name, q) in [("from", ip.from), ("to", ip.to)] {
                if !robot.reach.contains(q, REACH_TOLERANCE) && q != robot.home {
                    fail(
                        c,
                        format!("{ipath}/{name}"),
                        format!("[{}, {}] is outside robot {:?}'s reach", q.x, q.y, robot.id),
                    );
                }
            }
            let weld = match (&ip.weld, ip.kind) {
                (None, MotionKind::Return) => None,
                (Some(id), kind) if kind != MotionKind::Return => match weld_of.get(id.as_str()) {
                    Some(&w) if layout.welds[w].candidates().contains(&r) => Some(w),
                    Some(_) => {
                        fail(c, format!("{ipath}/weld"), format!("robot {:?} cannot reach weld {id:?}", robot.id));
                        None
                    }
                    None => {
                        fail(c, format!("{ipath}/weld"), format!("unknown weld {id:?}"));
                        None
                    }
                },
                _ => {
                    fail(c, format!("{ipath}/weld"), "a weld motion names its weld; a return names none".into());
                    None
                }
            };
            let mut cycle = Vec::new();
            if let Some(w) = weld {
                append_motions(layout, r, ip.from, &[w], false, &mut cycle);
            }
            let idx = cycle.iter().position(|m| m.kind == ip.kind);
            if weld.is_some() && idx.is_none() {
                fail(
                    c,
                    format!("{ipath}/kind"),
                    format!("robot {:?}'s cycle of this weld has no {} motion", robot.id, ip.kind.as_str()),
                );
            }
            // The rest of the cycle starts where this motion ends, so a motion
            // that ends elsewhere is not this weld's (or not a return home).
            let target = match (idx, ip.kind) {
                (Some(i), _) => Some(cycle[i].to),
                (None, MotionKind::Return) if ip.weld.is_none() => Some(robot.home),
                _ => None,
            };
            if let Some(q) = target.filter(|&q| distance(ip.to, q) > TARGET_TOLERANCE) {
                let what = match &ip.weld {
                    Some(id) => format!("{} motion of weld {id:?}", ip.kind.as_str()),
                    None => "return home".to_string(),
                };
                fail(
                    c,
                    format!("{ipath}/to"),
                    format!(
                        "robot {:?}'s {what} ends at [{}, {}], not at [{}, {}]",
                        robot.id, q.x, q.y, ip.to.x, ip.to.y
                    ),
                );
            }
            if !ok {
                return None;
            }
            let weld_done = super::weld_finished(&cycle, ip.kind, ip.end <= t0);
            if let Some(w) = weld {
                let id = &layout.welds[w].id;
                let listed = done_at[w];
                if down && !weld_done {
                    if let Some(j) = listed {
                        c.push(
                            &format!("/done/{j}"),
                            format!(
                                "robot {:?} is down at t0 before its weld motion of {id:?} ended: the weld must be \
                                 welded again, so it is not done",
                                robot.id
                            ),
                        );
                    }
                } else if listed.is_none() {
                    c.push(
                        &format!("{ipath}/weld"),
                        format!("weld {id:?} is under way, so it counts as done: list it in /done"),
                    );
                }
            }
            let rest = idx.map_or(&[][..], |i| &cycle[i + 1..]);
            if down {
                if weld_done {
                    if ip.end > t0 {
                        let axis = if ip.kind.is_move() { h } else { Vec2::UNIT_X };
                        let partial =
                            Motion { kind: ip.kind, weld: NO_WELD, from: p, to: ip.to, axis, duration: ip.end - t0 };
                        if !ip.kind.is_move() || p != ip.to {
                            s.remainder.push(partial);
                        }
                    }
                    s.remainder.extend(rest.iter().map(|m| Motion { weld: NO_WELD, ..*m }));
                    s.carried = weld.map(|w| layout.welds[w].id.clone());
                }
            } else {
                s.from = ip.from;
                s.to = ip.to;
                s.start = ip.start;
                s.end = ip.end;
                s.moving = ip.kind.is_move();
                s.remainder.extend(rest.iter().map(|m| Motion { weld: NO_WELD, ..*m }));
                s.carried = weld.map(|w| layout.welds[w].id.clone());
            }
        }
        let (d1, d2) = (layout.interference.delta_along, layout.interference.delta_across);
        s.envelope = if s.moving && s.end > t0 {
            Region::sweep(s.from, s.to, s.heading, d1, d2).aabb()
        } else {
            Region::stationary(s.to, s.heading, d1, d2).aabb()
        };
        Some(s)
    }

    /// The residual layout: the layout document without the done welds, the
    /// welds of robots down for good taken from their candidates, and the start.
    fn build(&self, layout: &Layout, robots: Vec<RobotStart>, done_at: &[Option<usize>]) -> Result<Residual, Problems> {
        let mut doc = layout.document().clone();
        let done: std::collections::HashSet<&str> =
            (0..layout.welds.len()).filter(|&w| done_at[w].is_some()).map(|w| layout.welds[w].id.as_str()).collect();
        if let Some(Value::Array(pieces)) = doc.get_mut("workpieces") {
            for piece in pieces.iter_mut() {
                if let Some(Value::Array(welds)) = piece.get_mut("welds") {
                    welds.retain(|w| !w.get("id").and_then(Value::as_str).is_some_and(|id| done.contains(id)));
                }
            }
        }
        let limits = LayoutLimits { max_robots: usize::MAX, max_welds: usize::MAX, max_workpieces: usize::MAX };
        let mut residual = Layout::from_value_within(&doc, &limits)?;
        let mut never = vec![false; robots.len()];
        for (r, s) in robots.iter().enumerate() {
            never[r] = s.down_until == f64::INFINITY;
        }
        for weld in &mut residual.welds {
            weld.reachable.retain(|&r| !never[r]);
        }
        let welds: Vec<WeldIndex> = (0..layout.welds.len()).filter(|&w| done_at[w].is_none()).collect();
        let mut not_before = Vec::new();
        if !self.not_before.is_empty() {
            not_before = residual
                .welds
                .iter()
                .map(|w| self.not_before.get(&w.id).copied().unwrap_or(f64::NEG_INFINITY))
                .collect();
        }
        let done = (0..layout.welds.len()).filter(|&w| done_at[w].is_some()).map(|w| layout.welds[w].clone()).collect();
        residual.start = Some(Arc::new(Start { t0: self.t0, robots, not_before, done }));
        Ok(Residual { layout: residual, welds, state: self.clone() })
    }
}

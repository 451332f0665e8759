//! A start state: where the shop floor stands at a time `t0` (the welds done,
//! every robot's position, motion in progress, pending start and
//! availability), for re-planning the remaining work from there.
//!
//! It is the simulator's snapshot written as a document: [`StartState::residual`]
//! validates it against a layout and turns it into a [`Residual`] layout of the
//! remaining welds that carries the snapshot ([`Start`]), from which every
//! simulator built on that layout starts; `Simulator::state_at` takes one from
//! a nominal simulation. With the pending starts and their ranks, simulating
//! the rest of a plan from its state at T reproduces the original run from T.

mod continuation;
mod document;
mod resolve;

pub use continuation::{
    Replan, ReplanFigures, add_comparison, continuation_plan, lower_bound_from_t0, replan, replan_warm_start,
};
pub use document::{Availability, InProgress, Pending, RobotAt, StartState, WhenDown};
pub use resolve::Residual;

use super::geometry::{Aabb, Region, Vec2};
use super::layout::{Layout, RobotIndex, Weld, WeldIndex};
use super::motion::{Motion, append_motions};

/// A start state resolved against a layout: what the simulator needs to
/// begin from it. Carried by a residual layout (`Layout::start`).
#[derive(Debug, Clone, PartialEq)]
pub struct Start {
    /// The time the state describes, s.
    pub(crate) t0: f64,
    /// Every robot, in layout order.
    pub(crate) robots: Vec<RobotStart>,
    /// The earliest approach of every weld of the residual layout (−∞ when
    /// free); empty when no weld is held back.
    pub(crate) not_before: Vec<f64>,
    /// The welds done at `t0`, as the full layout has them, in its order.
    pub(crate) done: Vec<Weld>,
}

impl Start {
    /// The time the state describes, s.
    pub fn t0(&self) -> f64 {
        self.t0
    }

    /// Robot `r`'s motions before its remaining sequence: the rest of the weld
    /// cycle under way at `t0`.
    pub fn remainder(&self, r: RobotIndex) -> &[Motion] {
        &self.robots[r].remainder
    }

    /// The weld whose cycle robot `r` finishes first, by id.
    pub fn carried(&self, r: RobotIndex) -> Option<&str> {
        self.robots[r].carried.as_deref()
    }

    /// Robot `r`'s motions from `t0` for its remaining `sequence`, replacing
    /// `out`: the rest of its cycle under way, the sequence from where that
    /// leaves it, and the return home when anything is left to do (or a
    /// start is pending away from home). None for a robot down for good.
    pub fn motions(&self, layout: &Layout, r: RobotIndex, sequence: &[WeldIndex], out: &mut Vec<Motion>) {
        out.clear();
        let s = &self.robots[r];
        if s.down_until == f64::INFINITY {
            return;
        }
        out.extend_from_slice(&s.remainder);
        let from = self.free_position(r);
        let finish =
            !(s.remainder.is_empty() && sequence.is_empty()) || (s.pending.is_some() && from != layout.robots[r].home);
        append_motions(layout, r, from, sequence, finish, out);
    }

    /// The direction of robot `r`'s last move before `t0`.
    pub fn heading(&self, r: RobotIndex) -> Vec2 {
        self.robots[r].heading
    }

    /// The region robot `r` occupies from `t0` until its first start: the
    /// rest of its move's sweep, or its standing rectangle; nothing while absent.
    pub fn region_at_t0(&self, r: RobotIndex, delta_along: f64, delta_across: f64) -> Region {
        let s = &self.robots[r];
        if s.absent {
            return Region::stationary(s.to, s.heading, 0.0, 0.0);
        }
        if s.moving && s.end > self.t0 {
            let f = ((self.t0 - s.start) / (s.end - s.start)).clamp(0.0, 1.0);
            Region::sweep(s.from.lerp(s.to, f), s.to, s.heading, delta_along, delta_across)
        } else {
            Region::stationary(s.to, s.heading, delta_along, delta_across)
        }
    }

    /// The welds done at `t0` (with those of the cycles under way), in the
    /// full layout's order; their workpiece and robot indices are the
    /// residual layout's too.
    pub fn done(&self) -> &[Weld] {
        &self.done
    }

    /// Robot `r`'s availability at `t0`: down until a time after `t0`, for
    /// good, or available (a time at or before `t0` is available).
    pub fn availability(&self, r: RobotIndex) -> Availability {
        match self.robots[r].down_until {
            t if t == f64::INFINITY => Availability::Never,
            t if t > self.t0 => Availability::Until(t),
            _ => Availability::Available,
        }
    }

    /// Robot `r`'s torch position at `t0`.
    pub fn position_at_t0(&self, r: RobotIndex) -> Vec2 {
        let s = &self.robots[r];
        if s.end > s.start {
            s.from.lerp(s.to, ((self.t0 - s.start) / (s.end - s.start)).clamp(0.0, 1.0))
        } else {
            s.to
        }
    }

    /// Where robot `r` is while down, as its state says.
    pub fn when_down(&self, r: RobotIndex) -> WhenDown {
        self.robots[r].when_down
    }

    /// Whether robot `r` is down for good.
    pub fn never_available(&self, r: RobotIndex) -> bool {
        self.robots[r].down_until == f64::INFINITY
    }

    /// Where robot `r` is once the rest of its cycle is done: where its
    /// remaining sequence starts.
    pub fn free_position(&self, r: RobotIndex) -> Vec2 {
        let s = &self.robots[r];
        s.remainder.last().map_or(s.to, |m| m.to)
    }

    /// The earliest time robot `r` can start its remaining sequence.
    pub fn free_time(&self, r: RobotIndex) -> f64 {
        let s = &self.robots[r];
        let first = s.pending.map_or(self.t0.max(s.end), |(t, _)| t).max(s.down_until.max(self.t0));
        first + s.remainder.iter().map(|m| m.duration).sum::<f64>()
    }
}

/// Whether a robot whose last started motion of a weld cycle (`cycle`) is of
/// `kind` has finished welding: its weld motion (a spot weld's sense) ended.
pub(crate) fn weld_finished(cycle: &[Motion], kind: super::motion::MotionKind, ended: bool) -> bool {
    use super::motion::MotionKind;
    let Some(i) = cycle.iter().position(|m| m.kind == kind) else { return true };
    match cycle.iter().rposition(|m| m.kind.cycle_index() <= MotionKind::Weld.cycle_index()) {
        Some(j) => i > j || (i == j && ended),
        None => true,
    }
}

/// One robot's part of a [`Start`]: the simulator's robot state at `t0`.
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct RobotStart {
    /// The current (or last) motion: start point, end point, times, whether it
    /// moves; a robot without one stands at `to` with `start = end = t0`.
    pub(crate) from: Vec2,
    pub(crate) to: Vec2,
    pub(crate) start: f64,
    pub(crate) end: f64,
    pub(crate) moving: bool,
    /// Direction of the last move started.
    pub(crate) heading: Vec2,
    /// Bounding box of the region at the current motion's start.
    pub(crate) envelope: Aabb,
    /// The rest of the cycle under way, done before the remaining sequence.
    pub(crate) remainder: Vec<Motion>,
    /// The id of that cycle's weld.
    pub(crate) carried: Option<String>,
    /// The pending start: time and queue rank.
    pub(crate) pending: Option<(f64, u64)>,
    /// The robot it waits for.
    pub(crate) waiting_for: Option<RobotIndex>,
    /// Down until then (−∞: available; +∞: never).
    pub(crate) down_until: f64,
    /// Lifted out of the way while down.
    pub(crate) absent: bool,
    /// Where it is while down, as the state says.
    pub(crate) when_down: WhenDown,
}

#[cfg(test)]
mod tests;

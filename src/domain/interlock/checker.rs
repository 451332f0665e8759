//! An independent check of an executed run of a controller program.
//!
//! It reads only the program document, the layout's robots and margins and
//! the run's start and end times, and rebuilds every region from them with
//! the plain geometry; it shares no code with the graph construction. It
//! reports every step that never started (a wait cycle), every start before
//! the robot's previous step ended or before a latch held, and every start
//! whose region interferes with another robot's region at that instant.
//! When another robot starts a step at the very same instant, and that
//! start is not a prerequisite of this one (reached through latches on
//! starts at that instant), its region just before the instant counts too.
//!
//! Regions interfere when their penetration depth exceeds the simulator's
//! 1e-6 mm threshold by more than [`ROUNDING_TOLERANCE`]: a latch's progress
//! read back from drifted times differs from the program's by a few ulps,
//! which near the threshold moves the depth by about 1e-13 mm. The depth is
//! parry's cuboid contact, not the simulator's separating-axis code, so the
//! check shares no geometry with what it checks either
//! (`tests/geometry_oracle.rs` shows the two agree).

use parry2d_f64::math::{Pose, Rotation, Vector};
use parry2d_f64::query;
use parry2d_f64::shape::Cuboid;

use crate::domain::geometry::{INTERFERENCE_EPSILON, Region, Vec2};
use crate::domain::layout::Layout;

use super::executor::StepRun;
use super::program::{Interlock, ProgramStep};

/// How far beyond the interference threshold a depth may be before the
/// checker reports it, mm: far above floating-point rounding at table
/// scale, far below any physical overlap.
pub const ROUNDING_TOLERANCE: f64 = 1e-9;

fn regions_interfere(a: &Region, b: &Region) -> bool {
    depth(a, b) > INTERFERENCE_EPSILON + ROUNDING_TOLERANCE
}

/// The penetration depth of two regions by parry's contact query: minus the
/// signed distance of their contact, −∞ when they are apart. parry supports
/// every pair of cuboids; were one refused, it counts as interfering, so the
/// check reports it rather than passing it.
fn depth(a: &Region, b: &Region) -> f64 {
    let pose = |r: &Region| {
        Pose::from_parts(Vector::new(r.center.x, r.center.y), Rotation::from_cos_sin_unchecked(r.axis.x, r.axis.y))
    };
    let cuboid = |r: &Region| Cuboid::new(Vector::new(r.half_along, r.half_across));
    match query::contact(&pose(a), &cuboid(a), &pose(b), &cuboid(b), 0.0) {
        Ok(Some(contact)) => -contact.dist,
        Ok(None) => f64::NEG_INFINITY,
        Err(_) => f64::INFINITY,
    }
}

/// Something an executed run did wrong.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum Violation {
    /// The program does not list the layout's robots in layout order, or the run has another shape.
    #[error("the program or the run does not match the layout's robots")]
    Shape,
    /// A step never started: the robots were stuck in a cycle of waits.
    #[error("{robot}'s step {step} never started")]
    NotStarted {
        /// The robot.
        robot: String,
        /// Its first step that did not start.
        step: usize,
    },
    /// A step started before the robot's previous step ended.
    #[error("{robot}'s step {step} started at {time} s, before its previous step ended")]
    Overlap {
        /// The robot.
        robot: String,
        /// The step.
        step: usize,
        /// Its start, s.
        time: f64,
    },
    /// A step started before one of its latches held.
    #[error("{robot}'s step {step} started at {time} s before {other} reached step {other_step} at {progress}")]
    LatchNotHeld {
        /// The robot.
        robot: String,
        /// The step.
        step: usize,
        /// Its start, s.
        time: f64,
        /// The robot waited for.
        other: String,
        /// The step waited for.
        other_step: usize,
        /// The progress waited for.
        progress: f64,
    },
    /// A step's region interfered with another robot's region at its start.
    #[error("{robot}'s step {step} started at {time} s into {other}'s region")]
    Interference {
        /// The robot.
        robot: String,
        /// The step.
        step: usize,
        /// Its start, s.
        time: f64,
        /// The other robot.
        other: String,
    },
}

/// One robot's steps with the geometry rebuilt from the program.
struct Track<'a> {
    steps: &'a [ProgramStep],
    runs: &'a [StepRun],
    home: Vec2,
    /// `heading[s]`: the direction of the last move up to and including step `s`.
    heading: Vec<Vec2>,
}

impl Track<'_> {
    fn heading_before(&self, s: usize) -> Vec2 {
        s.checked_sub(1).map_or(Vec2::UNIT_X, |p| self.heading[p])
    }

    /// How many steps had started by `t`, inclusive.
    fn started_by(&self, t: f64) -> usize {
        self.runs.partition_point(|r| r.start <= t)
    }

    /// The robot's region at `t` when exactly its first `count` steps have started.
    fn region(&self, count: usize, t: f64, d1: f64, d2: f64) -> Region {
        let Some(c) = count.checked_sub(1) else {
            return Region::stationary(self.home, Vec2::UNIT_X, d1, d2);
        };
        let (step, run) = (&self.steps[c], &self.runs[c]);
        if t < run.end {
            if step.kind.is_move() {
                let f = ((t - run.start) / (run.end - run.start)).clamp(0.0, 1.0);
                return Region::sweep(step.from.lerp(step.to, f), step.to, self.heading[c], d1, d2);
            }
            return Region::stationary(step.from, self.heading_before(c), d1, d2);
        }
        Region::stationary(step.to, self.heading[c], d1, d2)
    }

    /// Whether the robot had reached `progress` of `step` (or a later step) at `t`.
    fn reached(&self, step: usize, progress: f64, t: f64) -> bool {
        let count = self.started_by(t);
        if count > step + 1 {
            return true;
        }
        if count < step + 1 {
            return false;
        }
        let run = &self.runs[step];
        progress <= 0.0 || t >= run.end || (t - run.start) / (run.end - run.start) >= progress
    }
}

/// Checks an executed run of `program` on `layout`: `runs[r]` lists robot
/// `r`'s executed steps in order. Returns every violation found; none means
/// the run finished with no interference and no wait cycle.
pub fn check(layout: &Layout, program: &Interlock, runs: &[Vec<StepRun>]) -> Vec<Violation> {
    let (d1, d2) = (layout.interference.delta_along, layout.interference.delta_across);
    let n = layout.robots.len();
    if program.robots.len() != n
        || runs.len() != n
        || program.robots.iter().zip(&layout.robots).any(|(p, r)| p.id != r.id)
        || program.robots.iter().zip(runs).any(|(p, r)| r.len() > p.steps.len())
    {
        return vec![Violation::Shape];
    }
    let tracks: Vec<Track<'_>> = program
        .robots
        .iter()
        .zip(runs)
        .zip(&layout.robots)
        .map(|((p, runs), robot)| {
            let mut heading = Vec2::UNIT_X;
            let heading = p
                .steps
                .iter()
                .map(|s| {
                    if s.kind.is_move() {
                        let d = s.to.minus(s.from);
                        heading = d.scale(1.0 / d.length());
                    }
                    heading
                })
                .collect();
            Track { steps: &p.steps, runs, home: robot.home, heading }
        })
        .collect();
    let mut violations = Vec::new();
    let id = |r: usize| layout.robots[r].id.clone();
    for (r, t) in tracks.iter().enumerate() {
        if t.runs.len() < t.steps.len() {
            violations.push(Violation::NotStarted { robot: id(r), step: t.runs.len() });
        }
    }
    let mut prerequisites = Vec::new();
    for (k, track) in tracks.iter().enumerate() {
        for (b, run) in track.runs.iter().enumerate() {
            let t = run.start;
            let step = &track.steps[b];
            if b > 0 && t < track.runs[b - 1].end {
                violations.push(Violation::Overlap { robot: id(k), step: b, time: t });
            }
            for w in &step.wait_for {
                let Some(m) = layout.robot_index(&w.robot) else {
                    return vec![Violation::Shape];
                };
                if !tracks[m].reached(w.step, w.progress, t) {
                    violations.push(Violation::LatchNotHeld {
                        robot: id(k),
                        step: b,
                        time: t,
                        other: w.robot.clone(),
                        other_step: w.step,
                        progress: w.progress,
                    });
                }
            }
            if !layout.interference.enabled {
                continue;
            }
            same_instant_prerequisites(layout, &tracks, k, b, t, &mut prerequisites);
            let mine = track.region(b + 1, t, d1, d2);
            for (j, other) in tracks.iter().enumerate().filter(|&(j, _)| j != k) {
                let count = other.started_by(t);
                let fresh = count > 0 && other.runs[count - 1].start == t;
                let mut interferes = regions_interfere(&mine, &other.region(count, t, d1, d2));
                if fresh && !prerequisites.contains(&(j, count - 1)) {
                    interferes |= regions_interfere(&mine, &other.region(count - 1, t, d1, d2));
                }
                if interferes {
                    violations.push(Violation::Interference { robot: id(k), step: b, time: t, other: id(j) });
                }
            }
        }
    }
    violations
}

/// Fills `out` with the steps started at exactly `t` that step `b` of robot
/// `k` needed: reached through latches on the start (progress 0) of steps
/// that started at `t`.
fn same_instant_prerequisites(
    layout: &Layout,
    tracks: &[Track<'_>],
    k: usize,
    b: usize,
    t: f64,
    out: &mut Vec<(usize, usize)>,
) {
    out.clear();
    let mut stack = vec![(k, b)];
    while let Some((r, s)) = stack.pop() {
        for w in &tracks[r].steps[s].wait_for {
            let Some(m) = layout.robot_index(&w.robot) else { continue };
            let starts_now = tracks[m].runs.get(w.step).is_some_and(|run| run.start == t);
            if w.progress <= 0.0 && starts_now && !out.contains(&(m, w.step)) {
                out.push((m, w.step));
                stack.push((m, w.step));
            }
        }
    }
}

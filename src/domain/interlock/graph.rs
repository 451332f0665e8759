//! The action dependency graph: from a plan's nominal simulation, the
//! interlocks that keep the order in which robots pass each other and let
//! the timing float.
//!
//! Take step `b` of robot j, started at `t_b` in the nominal simulation, and
//! another robot i. "Before b" means earlier in the simulator's processing
//! order, which breaks time ties. For every step `a` of i started before `b`
//! whose region interferes with `b`'s, a candidate:
//! - if i started `a + 1` before `b`: (a + 1, 0);
//! - else, if `a` was in progress at `t_b` (it is then a move):
//!   (a, min(p_clear, (t_b − start_a) / duration_a)), p_clear being the
//!   fraction at which `a`'s shrinking region stops interfering with `b`'s;
//! - else: (a, 1).
//!
//! If i's home rectangle interferes with `b`'s region: (0, 0), "i has left
//! home". `b` waits for the lexicographic maximum of its candidates on i.
//! Each candidate of a later `a` is at least (a, 0), and each of an earlier
//! one at most (a, 0), so the maximum is the candidate of the latest
//! interfering step, or of home when none interferes.

use crate::domain::broad_phase::Neighbours;
use crate::domain::layout::{Layout, RobotIndex};
use crate::domain::plan::Plan;
use crate::domain::simulator::{DEFAULT_LAMBDA, SimulationError, Simulator, Span, neighbour_lists};

use super::latch::{Latch, Position};
use super::reduction::reduce;
use super::steps::Steps;
use crate::domain::geometry::regions_interfere;

/// Why no interlocks could be built for a plan.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum InterlockError {
    /// The plan's nominal simulation has a deadlock: no order of passing exists to keep.
    #[error(
        "the plan deadlocks in its nominal simulation: first at t = {time} s, robot {robot} blocked by {}",
        involved.join(", ")
    )]
    Deadlock {
        /// When the first deadlock happened, s.
        time: f64,
        /// The robot whose start was blocked.
        robot: String,
        /// The robots involved: the chain of waits that closed, or the parked robot.
        involved: Vec<String>,
    },
    /// The simulator could not run the plan.
    #[error(transparent)]
    Simulation(#[from] SimulationError),
    /// The nominal simulation and the steps disagree; a defect, never expected.
    #[error("the nominal simulation disagrees with the steps: {0}")]
    Inconsistent(String),
}

/// A step's times in the nominal simulation.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Nominal {
    /// Start time, s.
    pub start: f64,
    /// End time, s.
    pub end: f64,
    /// Position in the simulator's processing order.
    pub order: usize,
}

/// The dependency graph of one plan.
#[derive(Debug, Clone, PartialEq)]
pub struct DependencyGraph {
    /// Every robot's steps.
    pub steps: Steps,
    /// `nominal[r][s]`: step `s` of robot `r` in the nominal simulation.
    pub nominal: Vec<Vec<Nominal>>,
    /// Every step as (robot, step), in the simulator's processing order.
    pub order: Vec<(RobotIndex, usize)>,
    /// `wait_for[r][s]`: the latches step `s` of robot `r` waits for, after
    /// reduction, by robot in layout order.
    pub wait_for: Vec<Vec<Vec<Latch>>>,
    /// Dependencies after the per-robot maximum, before reduction.
    pub before_reduction: usize,
    /// The nominal simulation's makespan, s.
    pub nominal_makespan: f64,
}

impl DependencyGraph {
    /// Builds the graph of `plan` on the layout of `sim`. A plan whose
    /// nominal simulation has a deadlock is an [`InterlockError::Deadlock`]
    /// naming the first one.
    pub fn build(sim: &mut Simulator<'_>, plan: &Plan) -> Result<DependencyGraph, InterlockError> {
        let layout = sim.layout();
        let mut spans = Vec::new();
        let outcome = sim.timeline(plan, &mut spans)?;
        if outcome.deadlocks > 0 {
            let trace = sim.trace(plan)?;
            let first =
                trace.deadlocks.into_iter().next().ok_or_else(|| {
                    InterlockError::Inconsistent("a deadlock was counted but none recorded".to_string())
                })?;
            return Err(InterlockError::Deadlock { time: first.time, robot: first.robot, involved: first.involved });
        }
        let steps = Steps::new(layout, plan);
        let (nominal, order) = nominal_times(&steps, &spans)?;
        let mut wait_for = candidates(layout, &steps, &nominal, &order)?;
        let before_reduction = count(&wait_for);
        reduce(&order, &mut wait_for, layout.robots.len());
        Ok(DependencyGraph { steps, nominal, order, wait_for, before_reduction, nominal_makespan: outcome.makespan })
    }

    /// Builds the graph with a fresh simulator.
    pub fn for_plan(layout: &Layout, plan: &Plan) -> Result<DependencyGraph, InterlockError> {
        DependencyGraph::build(&mut Simulator::new(layout, DEFAULT_LAMBDA), plan)
    }

    /// The number of dependencies after reduction.
    pub fn dependencies(&self) -> usize {
        count(&self.wait_for)
    }
}

fn count(wait_for: &[Vec<Vec<Latch>>]) -> usize {
    wait_for.iter().flatten().map(Vec::len).sum()
}

type NominalTimes = (Vec<Vec<Nominal>>, Vec<(RobotIndex, usize)>);

/// Matches the simulator's executed motions to the steps, in processing order.
fn nominal_times(steps: &Steps, spans: &[Span]) -> Result<NominalTimes, InterlockError> {
    let mut nominal: Vec<Vec<Nominal>> = steps.robots.iter().map(|s| Vec::with_capacity(s.len())).collect();
    let mut order = Vec::with_capacity(spans.len());
    for (position, span) in spans.iter().enumerate() {
        let r = span.robot;
        let s = nominal[r].len();
        let step = steps.robots[r].get(s).ok_or_else(|| {
            InterlockError::Inconsistent(format!("robot {r} executed more motions than it has steps"))
        })?;
        if step.motion.from != span.from || step.motion.to != span.to {
            return Err(InterlockError::Inconsistent(format!("robot {r}'s motion {s} is not its step {s}")));
        }
        nominal[r].push(Nominal { start: span.start, end: span.end, order: position });
        order.push((r, s));
    }
    if nominal.iter().zip(&steps.robots).any(|(n, s)| n.len() != s.len()) {
        return Err(InterlockError::Inconsistent("a robot did not execute all of its steps".to_string()));
    }
    Ok((nominal, order))
}

/// Every step's latches: one per other robot, the maximum of its candidates.
fn candidates(
    layout: &Layout,
    steps: &Steps,
    nominal: &[Vec<Nominal>],
    order: &[(RobotIndex, usize)],
) -> Result<Vec<Vec<Vec<Latch>>>, InterlockError> {
    let n = layout.robots.len();
    let neighbours = if layout.interference.enabled { neighbour_lists(layout) } else { Neighbours::none(n) };
    let mut wait_for: Vec<Vec<Vec<Latch>>> = steps.robots.iter().map(|s| Vec::with_capacity(s.len())).collect();
    // started[i]: how many of robot i's steps started before the current one.
    let mut started = vec![0usize; n];
    for &(j, k) in order {
        let b = &steps.robots[j][k];
        let t_b = nominal[j][k].start;
        let mut latches = Vec::new();
        for i in neighbours.of(j) {
            let n_i = started[i];
            let latest = (0..n_i).rev().find(|&a| {
                let a = &steps.robots[i][a];
                !b.bounds.disjoint(&a.bounds) && regions_interfere(&b.region, &a.region)
            });
            let at = match latest {
                Some(a) if a + 1 < n_i => Position { step: a + 1, progress: 0.0 },
                Some(a) => {
                    let na = nominal[i][a];
                    let progress = if t_b < na.end {
                        if !steps.robots[i][a].motion.is_move() {
                            return Err(inconsistent(j, k, i, "a static step in progress"));
                        }
                        let fraction = ((t_b - na.start) / (na.end - na.start)).clamp(0.0, 1.0);
                        steps.clear_progress(i, a, &b.region, fraction)
                    } else {
                        1.0
                    };
                    if regions_interfere(&b.region, &steps.region_at(i, a, progress)) {
                        return Err(inconsistent(j, k, i, "an interfering region at its start"));
                    }
                    Position { step: a, progress }
                }
                None if regions_interfere(&b.region, &steps.homes[i]) => {
                    if n_i == 0 {
                        return Err(inconsistent(j, k, i, "a robot still at home"));
                    }
                    Position { step: 0, progress: 0.0 }
                }
                None => continue,
            };
            latches.push(Latch { robot: i, at });
        }
        wait_for[j].push(latches);
        started[j] += 1;
    }
    Ok(wait_for)
}

fn inconsistent(j: RobotIndex, k: usize, i: RobotIndex, what: &str) -> InterlockError {
    InterlockError::Inconsistent(format!("robot {j}'s step {k} started beside {what} of robot {i}"))
}

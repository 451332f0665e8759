//! Keeping the program against re-planning: the greedy continuation of the
//! current plan from a start state, the lower bound from `t0`, and the
//! comparison of the two.

use serde::{Deserialize, Serialize};
use serde_json::Value;

use super::Residual;
use crate::domain::layout::Layout;
use crate::domain::optimizer::bound::lower_bound;
use crate::domain::optimizer::params::Parameters;
use crate::domain::optimizer::proxy::Proxy;
use crate::domain::optimizer::solver::{BaselineSource, Elitism, Observer, SolveResult, Solver, SolverError};
use crate::domain::plan::Plan;
use std::sync::atomic::AtomicBool;

/// The continuation of `current` (a plan of the full layout or of the
/// remaining welds) from the state: its remaining part, with each weld of a
/// robot down for good given to the reachable robot where its cheapest
/// insertion (on the travel-time proxy) is, in that robot's order.
pub fn continuation_plan(residual: &Residual, current: &Plan) -> Plan {
    let mut plan = current.clone();
    let start = residual.start();
    let proxy = Proxy::new(&residual.layout);
    let mut orphans = Vec::new();
    for (r, seq) in plan.sequences.iter_mut().enumerate() {
        if start.never_available(r) {
            orphans.append(seq);
        }
    }
    for w in orphans {
        let mut best: Option<(f64, usize, usize)> = None;
        for &r in residual.layout.welds[w].candidates() {
            let (i, cost) = proxy.cheapest_insertion(r, &plan.sequences[r], w);
            if best.is_none_or(|(c, _, _)| cost < c) {
                best = Some((cost, r, i));
            }
        }
        // Validation guarantees a candidate; without one the weld stays out
        // and the plan fails its own validation.
        if let Some((_, r, i)) = best {
            plan.sequences[r].insert(i, w);
        }
    }
    plan
}

/// A lower bound on the remaining makespan from `t0`: the optimizer's bound
/// on the remaining welds with every robot starting where its cycle under
/// way leaves it and no return home, and no less than any robot's free time
/// (the rest of its cycle under way, its outage) plus the work, without
/// travel, of the welds only it can do.
pub fn lower_bound_from_t0(residual: &Residual) -> f64 {
    let start = residual.start();
    let t0 = start.t0();
    // Each available robot: from its free time (after the rest of its cycle,
    // and its outage), at least the work of the welds only it can do.
    let proxy = Proxy::new(&residual.layout);
    let floor = (0..residual.layout.robots.len())
        .filter(|&r| !start.never_available(r))
        .map(|r| {
            let own: f64 = (0..residual.layout.welds.len())
                .filter(|&w| residual.layout.welds[w].candidates() == [r])
                .map(|w| proxy.fixed(r, w))
                .sum();
            let busy = !start.remainder(r).is_empty() || own > 0.0;
            if busy { start.free_time(r) - t0 + own } else { 0.0 }
        })
        .fold(0.0, f64::max);
    let mut doc = residual.layout.document().clone();
    if let Some(Value::Array(robots)) = doc.get_mut("robots") {
        for (r, robot) in robots.iter_mut().enumerate() {
            let p = start.free_position(r);
            if let Value::Object(map) = robot {
                map.insert("home".into(), serde_json::json!([p.x, p.y]));
                map.insert("return_home".into(), Value::Bool(false));
            }
        }
    }
    let limits = crate::domain::layout::LayoutLimits {
        max_robots: usize::MAX,
        max_welds: usize::MAX,
        max_workpieces: usize::MAX,
    };
    let Ok(mut layout) = Layout::from_value_within(&doc, &limits) else { return floor };
    for weld in &mut layout.welds {
        weld.reachable.retain(|&r| !start.never_available(r));
    }
    if layout.welds.is_empty() {
        return floor;
    }
    floor.max(lower_bound(&layout, &Proxy::new(&layout)))
}

/// One plan's figures from `t0`.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[cfg_attr(feature = "openapi", derive(utoipa::ToSchema))]
pub struct ReplanFigures {
    /// Remaining makespan: the last completion − t0, s.
    pub makespan: f64,
    /// The last completion, s.
    pub end: f64,
    /// Deadlocks after t0.
    pub deadlocks: u32,
    /// Remaining makespan + λ·deadlocks.
    pub objective: f64,
}

impl ReplanFigures {
    /// The figures of a simulation from the state at `t0` that ends at
    /// `end` with `deadlocks`, with penalty `lambda`.
    pub fn of(end: f64, deadlocks: u32, t0: f64, lambda: f64) -> ReplanFigures {
        let makespan = (end - t0).max(0.0);
        ReplanFigures { makespan, end: end.max(t0), deadlocks, objective: makespan + lambda * f64::from(deadlocks) }
    }
}

/// Keeping the program against re-planning, from `t0`.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[cfg_attr(feature = "openapi", derive(utoipa::ToSchema))]
pub struct Replan {
    /// The state's time, s.
    pub t0: f64,
    /// The greedy continuation of the current plan.
    pub continuation: ReplanFigures,
    /// The re-optimised plan.
    pub replanned: ReplanFigures,
    /// continuation − re-planned remaining makespan, s (what re-planning gains).
    pub difference: f64,
    /// Lower bound on the remaining makespan from t0, s.
    pub lower_bound: f64,
    /// Search time until the best plan first beat the continuation's J, s;
    /// null when it never did.
    pub beat_continuation_after_s: Option<f64>,
    /// The generation in which it did (0: the initial population); null when it never did.
    pub beat_continuation_generation: Option<u64>,
}

impl Replan {
    /// The comparison of the two plans' figures.
    pub fn new(
        t0: f64,
        continuation: ReplanFigures,
        replanned: ReplanFigures,
        lower_bound: f64,
        beat: Option<(f64, u64)>,
    ) -> Replan {
        Replan {
            t0,
            continuation,
            replanned,
            difference: continuation.makespan - replanned.makespan,
            lower_bound,
            beat_continuation_after_s: beat.map(|b| b.0),
            beat_continuation_generation: beat.map(|b| b.1),
        }
    }
}

/// The warm start of a re-plan: the greedy continuation of `current` (a
/// plan of the remaining welds), checked against the residual layout.
pub fn replan_warm_start(residual: &Residual, current: &Plan) -> Result<Plan, SolverError> {
    let continuation = continuation_plan(residual, current);
    continuation.validate(&residual.layout).map_err(|e| SolverError::InvalidPlan(e.to_string()))?;
    Ok(continuation)
}

/// Adds to `result` (of a search on the residual layout that was
/// warm-started with the continuation, [`replan_warm_start`], whose baseline
/// is therefore the continuation) its comparison from `t0` in `replan`.
pub fn add_comparison(residual: &Residual, solver: &Solver<'_>, result: &mut SolveResult) -> Result<(), SolverError> {
    let state = solver.state();
    if state.baseline.source != BaselineSource::WarmStart {
        return Err(SolverError::BadState("a re-plan is warm-started with its continuation".into()));
    }
    let t0 = residual.start().t0();
    let lambda = state.parameters.lambda;
    result.replan = Some(Replan::new(
        t0,
        ReplanFigures::of(state.baseline.makespan, state.baseline.deadlocks, t0, lambda),
        ReplanFigures::of(result.makespan, result.deadlocks, t0, lambda),
        lower_bound_from_t0(residual),
        state.beat_baseline,
    ));
    result.check_finite()?;
    Ok(())
}

/// Re-optimises the remaining work of a start state: the greedy continuation
/// of `current` (a plan of the remaining welds) warm-starts the search, so it
/// is in the initial population and J_replan ≤ J_continuation; returns the
/// search's result with its comparison from `t0` in `replan`. The search
/// keeps up to `recordings` bytes of recorded runs
/// ([`Solver::limit_recordings`]).
pub fn replan(
    residual: &Residual,
    current: &Plan,
    params: Parameters,
    recordings: usize,
    observer: &mut dyn Observer<Elitism>,
    cancel: &AtomicBool,
) -> Result<SolveResult, SolverError> {
    let warm = replan_warm_start(residual, current)?;
    let mut solver = Solver::new(&residual.layout, params, Some(warm))?;
    solver.limit_recordings(recordings);
    let reason = solver.run(observer, cancel)?;
    let mut result = solver.result(reason)?;
    add_comparison(residual, &solver, &mut result)?;
    Ok(result)
}

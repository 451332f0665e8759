//! The result of a makespan run: the typed document `weldpath solve` prints
//! and the service stores and serves as it is.

use serde::{Deserialize, Serialize};

use super::solver::{Baseline, StopReason};
use crate::domain::finite::{self, NonFinite};
use crate::domain::plan::PlanDocument;
use crate::domain::start_state::Replan;

/// Per-robot figures of the final plan.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[cfg_attr(feature = "openapi", derive(utoipa::ToSchema))]
pub struct RobotResult {
    /// Robot id.
    pub id: String,
    /// Completion time, s.
    #[serde(serialize_with = "finite::number")]
    pub completion_time: f64,
    /// Wait time, s.
    #[serde(serialize_with = "finite::number")]
    pub wait_time: f64,
    /// Number of welds.
    pub welds: usize,
    /// Length of every xy move apart from welding (approach, retreat, return), mm.
    #[serde(serialize_with = "finite::number")]
    pub travel_distance: f64,
}

/// The outcome of a makespan run: the best plan and its figures against the
/// baseline and the lower bound.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[cfg_attr(feature = "openapi", derive(utoipa::ToSchema))]
pub struct SolveResult {
    /// J of the best plan.
    #[serde(serialize_with = "finite::number")]
    pub objective: f64,
    /// Its makespan, s.
    #[serde(serialize_with = "finite::number")]
    pub makespan: f64,
    /// Its deadlocks.
    pub deadlocks: u32,
    /// The makespan lower bound, s.
    #[serde(serialize_with = "finite::number")]
    pub lower_bound: f64,
    /// (makespan − bound) / bound; null when the bound is 0.
    #[serde(serialize_with = "finite::option")]
    pub gap: Option<f64>,
    /// The baseline's figures.
    pub baseline: Baseline,
    /// 1 − makespan / baseline makespan; null when the baseline's is 0.
    #[serde(serialize_with = "finite::option")]
    pub improvement: Option<f64>,
    /// Generations completed.
    pub generations: u64,
    /// Simulator evaluations.
    pub evaluations: u64,
    /// Of `evaluations`, the simulations resumed from a recorded run of a
    /// parent plan (`Simulator::evaluate_from`); the rest ran from the start.
    /// 0 in results stored before it was counted.
    #[serde(default)]
    pub incremental_evaluations: u64,
    /// Of `evaluations`, the runs of the bottleneck search given up once the
    /// candidate's J was certain to exceed the current plan's: each decided
    /// its candidate without running to the end. 0 in results stored before
    /// it was counted.
    #[serde(default)]
    pub abandoned_evaluations: u64,
    /// Rounds of the bottleneck search whose candidate (the best of three by
    /// the interference-free proxy) the simulator never saw: the proxy found
    /// its touched robots' longest route longer than before, or it was the
    /// current plan. Not in `evaluations`. 0 in results stored before it was
    /// counted.
    #[serde(default)]
    pub screened_candidates: u64,
    /// Restarts of the population: after every 40 generations without
    /// improvement, where robots interfere, all but its best tenth were
    /// replaced by fresh plans. 0 in results stored before they existed.
    #[serde(default)]
    pub restarts: u64,
    /// Wall time, s.
    #[serde(serialize_with = "finite::number")]
    pub elapsed_s: f64,
    /// The seed.
    pub seed: u64,
    /// Why the run stopped.
    pub stop_reason: StopReason,
    /// The best plan.
    pub plan: PlanDocument,
    /// Per-robot figures of the best plan, in layout order.
    pub robots: Vec<RobotResult>,
    /// A re-plan from a start state: the continuation of the current plan
    /// against the re-planned one, from `t0`; absent for a plan from scratch.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub replan: Option<Replan>,
}

impl SolveResult {
    /// An error naming the first figure that is not finite, so a result is
    /// never written with a `null` where a number is promised.
    pub fn check_finite(&self) -> Result<(), NonFinite> {
        finite::check(&[
            ("objective", self.objective),
            ("makespan", self.makespan),
            ("lower_bound", self.lower_bound),
            ("gap", self.gap.unwrap_or(0.0)),
            ("baseline.objective", self.baseline.objective),
            ("baseline.makespan", self.baseline.makespan),
            ("improvement", self.improvement.unwrap_or(0.0)),
            ("elapsed_s", self.elapsed_s),
        ])?;
        if let Some(r) = &self.replan {
            for (name, f) in [("replan.continuation", &r.continuation), ("replan.replanned", &r.replanned)] {
                finite::check(&[(name, f.makespan), (name, f.end), (name, f.objective)])?;
            }
            finite::check(&[
                ("replan.t0", r.t0),
                ("replan.difference", r.difference),
                ("replan.lower_bound", r.lower_bound),
                ("replan.beat_continuation_after_s", r.beat_continuation_after_s.unwrap_or(0.0)),
            ])?;
        }
        for robot in &self.robots {
            finite::check(&[
                ("robots.completion_time", robot.completion_time),
                ("robots.wait_time", robot.wait_time),
                ("robots.travel_distance", robot.travel_distance),
            ])?;
        }
        Ok(())
    }
}

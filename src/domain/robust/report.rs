//! The result of a robust run: the typed document `weldpath solve
//! --objective robust` prints and the service stores and serves as it is.

use serde::{Deserialize, Serialize};

use super::monte_carlo::MonteCarloFigures;
use super::pareto::Point;
use crate::domain::finite::{self, NonFinite};
use crate::domain::optimizer::params::Robustness;
use crate::domain::optimizer::solver::{Baseline, StopReason};
use crate::domain::plan::PlanDocument;

/// Marks a robust result on the wire.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[cfg_attr(feature = "openapi", derive(utoipa::ToSchema))]
#[serde(rename_all = "snake_case")]
pub enum ResultMode {
    /// A two-objective run.
    Robust,
}

/// One point of the final front, without its plan.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[cfg_attr(feature = "openapi", derive(utoipa::ToSchema))]
pub struct FrontPoint {
    /// Its number: the position in the front sorted by makespan, from 0
    /// (`/v1/jobs/{id}/schedules/{schedule_id}`).
    pub schedule_id: usize,
    /// Makespan, s.
    #[serde(serialize_with = "finite::number")]
    pub makespan: f64,
    /// Deadlocks.
    pub deadlocks: u32,
    /// J = makespan + λ · deadlocks.
    #[serde(serialize_with = "finite::number")]
    pub objective: f64,
    /// The robustness in the run's measure: slack in s (larger is more
    /// robust), or a p95 makespan figure (smaller is more robust).
    #[serde(serialize_with = "finite::number")]
    pub robustness: f64,
    /// Monte Carlo figures with `final_samples` scenarios. `null` only on a
    /// run cancelled during its final Monte Carlo phase, for the points it
    /// had not yet evaluated (points are evaluated in front order).
    pub monte_carlo: Option<MonteCarloFigures>,
}

/// One point of the final front with its plan: a stored schedule.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[cfg_attr(feature = "openapi", derive(utoipa::ToSchema))]
pub struct FrontSchedule {
    /// The point's figures.
    #[serde(flatten)]
    pub point: FrontPoint,
    /// Its plan; `weldpath simulate` and `POST /v1/simulate` accept it.
    pub plan: PlanDocument,
}

/// The outcome of a robust run.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[cfg_attr(feature = "openapi", derive(utoipa::ToSchema))]
pub struct RobustResult {
    /// Always `robust`.
    pub mode: ResultMode,
    /// The robustness measure.
    pub robustness: Robustness,
    /// Points in the final front.
    pub front_size: usize,
    /// The front's hypervolume against `reference`.
    #[serde(serialize_with = "finite::number")]
    pub hypervolume: f64,
    /// The hypervolume's reference point as (J, robustness loss): the worst
    /// value of each objective in the initial population; the loss is
    /// −slack for `slack`, the robustness itself otherwise.
    #[serde(serialize_with = "finite::pair")]
    #[cfg_attr(feature = "openapi", schema(value_type = [f64; 2]))]
    pub reference: Point,
    /// The best schedule: the fastest deadlock-free one, or the lowest-J one
    /// when none is deadlock-free.
    pub fastest: Option<FrontSchedule>,
    /// The knee point of the front.
    pub knee: Option<FrontSchedule>,
    /// The most robust schedule.
    pub most_robust: Option<FrontSchedule>,
    /// The whole front, sorted by makespan, without plans.
    pub front: Vec<FrontPoint>,
    /// The baseline's figures.
    pub baseline: Baseline,
    /// The makespan lower bound, s.
    #[serde(serialize_with = "finite::number")]
    pub lower_bound: f64,
    /// Generations completed.
    pub generations: u64,
    /// Simulations (a Monte Carlo scenario counts as one).
    pub evaluations: u64,
    /// Wall time, s.
    #[serde(serialize_with = "finite::number")]
    pub elapsed_s: f64,
    /// The seed.
    pub seed: u64,
    /// Why the run stopped.
    pub stop_reason: StopReason,
    /// The best (`fastest`) schedule's plan, so the result works as a plan file.
    pub plan: Option<PlanDocument>,
}

impl RobustResult {
    /// An error naming the first figure that is not finite.
    pub fn check_finite(&self) -> Result<(), NonFinite> {
        finite::check(&[
            ("hypervolume", self.hypervolume),
            ("reference.0", self.reference[0]),
            ("reference.1", self.reference[1]),
            ("baseline.objective", self.baseline.objective),
            ("baseline.makespan", self.baseline.makespan),
            ("lower_bound", self.lower_bound),
            ("elapsed_s", self.elapsed_s),
        ])?;
        for p in &self.front {
            finite::check(&[("makespan", p.makespan), ("objective", p.objective), ("robustness", p.robustness)])?;
        }
        Ok(())
    }
}

/// The index of the best of `(makespan, deadlocks, objective)` figures: the
/// fastest deadlock-free one, or the lowest-J one when none is deadlock-free;
/// the first on ties. `None` for no figures.
pub fn best_index(figures: impl IntoIterator<Item = (f64, u32, f64)>) -> Option<usize> {
    let all: Vec<(f64, u32, f64)> = figures.into_iter().collect();
    // The first index of the smallest key among those that have one.
    let first_min = |key: fn(&(f64, u32, f64)) -> Option<f64>| {
        all.iter()
            .enumerate()
            .filter_map(|(i, f)| key(f).map(|k| (i, k)))
            .reduce(|a, b| if b.1 < a.1 { b } else { a })
            .map(|(i, _)| i)
    };
    first_min(|f| (f.1 == 0).then_some(f.0)).or_else(|| first_min(|f| Some(f.2)))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_best_is_the_fastest_deadlock_free_else_the_lowest_objective() {
        assert_eq!(best_index([(5.0, 1, 105.0), (7.0, 0, 7.0), (6.0, 0, 6.0), (6.0, 0, 6.0)]), Some(2));
        assert_eq!(best_index([(5.0, 2, 205.0), (9.0, 1, 109.0)]), Some(1));
        assert_eq!(best_index([]), None);
    }
}

//! What a run reports as it goes, in the one shape that is stored, served
//! and streamed: a [`Generation`] per generation (the `generations` rows,
//! `GET …/generations` items and the `progress` events) and a job's
//! [`Progress`], the latest generation's headline figures.
//!
//! The engine's observer records ([`GenerationRecord`], [`RobustRecord`])
//! hold everything at full precision; these are what is kept of them.

use serde::{Deserialize, Serialize};

use super::solver::GenerationRecord;
use crate::domain::robust::solver::{RobustRecord, RobustState};

/// One generation's record. For robust runs, `best_objective` is the best J
/// in the Pareto archive and `best_makespan`/`best_deadlocks` describe its
/// fastest deadlock-free schedule (the lowest-J one when none is
/// deadlock-free); `front_size` and `hypervolume` are present.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[cfg_attr(feature = "openapi", derive(utoipa::ToSchema))]
pub struct Generation {
    /// The generation number (0 is the initial population).
    pub generation: u64,
    /// Wall time since the start, s.
    #[serde(serialize_with = "crate::domain::finite::number")]
    pub elapsed_s: f64,
    /// Simulator evaluations so far.
    pub evaluations: u64,
    /// J of the best plan so far.
    #[serde(serialize_with = "crate::domain::finite::number")]
    pub best_objective: f64,
    /// Its makespan, s.
    #[serde(serialize_with = "crate::domain::finite::number")]
    pub best_makespan: f64,
    /// Its deadlocks.
    pub best_deadlocks: u32,
    /// Mean J of the population.
    #[serde(serialize_with = "crate::domain::finite::number")]
    pub mean_objective: f64,
    /// Worst J of the population.
    #[serde(serialize_with = "crate::domain::finite::number")]
    pub worst_objective: f64,
    /// Every individual's J in rank order (f32 precision); null when not kept
    /// (when 2000 generations hold it, every second one is dropped, so at
    /// most 2000 evenly spaced generations keep it) and in `progress` events,
    /// which leave it to `GET /v1/jobs/{id}/generations`.
    pub ranked: Option<Vec<f32>>,
    /// Robust runs only: the archive's Pareto front as `[J, robustness]`
    /// pairs sorted by J; absent when not kept for this generation (thinned
    /// with `ranked`: at most 2000 evenly spaced generations keep it).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub front: Option<Vec<[f64; 2]>>,
    /// Robust runs only: the number of points in the front.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub front_size: Option<u32>,
    /// Robust runs only: the front's hypervolume against the reference point fixed at generation 0.
    #[serde(default, skip_serializing_if = "Option::is_none", serialize_with = "crate::domain::finite::option")]
    pub hypervolume: Option<f64>,
}

/// A job's latest generation's figures (see [`Generation`] for what "best"
/// means in a robust run).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[cfg_attr(feature = "openapi", derive(utoipa::ToSchema))]
pub struct Progress {
    /// Generations completed.
    pub generation: u64,
    /// J of the best plan so far.
    #[serde(serialize_with = "crate::domain::finite::number")]
    pub best_objective: f64,
    /// Its makespan, s.
    #[serde(serialize_with = "crate::domain::finite::number")]
    pub best_makespan: f64,
    /// Its deadlocks.
    pub best_deadlocks: u32,
    /// Simulator evaluations so far.
    pub evaluations: u64,
    /// Wall time spent so far, s.
    #[serde(serialize_with = "crate::domain::finite::number")]
    pub elapsed_s: f64,
    /// Robust runs only: points in the archive's Pareto front.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub front_size: Option<u32>,
    /// Robust runs only: the front's hypervolume against the reference point fixed at generation 0.
    #[serde(default, skip_serializing_if = "Option::is_none", serialize_with = "crate::domain::finite::option")]
    pub hypervolume: Option<f64>,
}

impl Generation {
    /// A makespan run's generation; `keep_ranked` keeps every J in rank order.
    pub fn of_makespan_run(r: &GenerationRecord, keep_ranked: bool) -> Generation {
        Generation {
            generation: r.generation,
            elapsed_s: r.elapsed_s,
            evaluations: r.evaluations,
            best_objective: r.best_objective,
            best_makespan: r.best_makespan,
            best_deadlocks: r.best_deadlocks,
            mean_objective: r.mean_objective,
            worst_objective: r.worst_objective,
            ranked: keep_ranked.then(|| r.ranked.iter().map(|&v| v as f32).collect()),
            front: None,
            front_size: None,
            hypervolume: None,
        }
    }

    /// A robust run's generation; `keep` keeps the ranked J and the front.
    /// Its "best" is the archive's best schedule.
    pub fn of_robust_run(r: &RobustRecord, state: &RobustState, keep: bool) -> Generation {
        let (best_makespan, best_deadlocks) = state.best().map_or((f64::INFINITY, 0), |m| (m.makespan, m.deadlocks));
        Generation {
            generation: r.generation,
            elapsed_s: r.elapsed_s,
            evaluations: r.evaluations,
            best_objective: r.best_objective,
            best_makespan,
            best_deadlocks,
            mean_objective: r.mean_objective,
            worst_objective: r.worst_objective,
            ranked: keep.then(|| state.population.iter().map(|m| m.objective as f32).collect()),
            front: keep.then(|| r.front.clone()),
            front_size: Some(u32::try_from(r.front.len()).unwrap_or(u32::MAX)),
            hypervolume: Some(r.hypervolume),
        }
    }

    /// The job's progress once this is its latest generation.
    pub fn progress(&self) -> Progress {
        Progress {
            generation: self.generation,
            best_objective: self.best_objective,
            best_makespan: self.best_makespan,
            best_deadlocks: self.best_deadlocks,
            evaluations: self.evaluations,
            elapsed_s: self.elapsed_s,
            front_size: self.front_size,
            hypervolume: self.hypervolume,
        }
    }

    /// What a `progress` event carries: all but the ranked values.
    pub fn without_ranked(self) -> Generation {
        Generation { ranked: None, ..self }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn record() -> GenerationRecord {
        GenerationRecord {
            generation: 7,
            elapsed_s: 1.5,
            evaluations: 70,
            best_objective: 1100.0,
            best_makespan: 100.0,
            best_deadlocks: 1,
            mean_objective: 1200.0,
            worst_objective: 1300.0,
            ranked: vec![1100.0, 1200.0, 1300.0],
        }
    }

    #[test]
    fn a_makespan_generation_keeps_ranked_only_when_asked_and_its_progress_is_its_headline() {
        let kept = Generation::of_makespan_run(&record(), true);
        assert_eq!(kept.ranked, Some(vec![1100.0, 1200.0, 1300.0]));
        assert_eq!((&kept.front, kept.front_size, kept.hypervolume), (&None, None, None));
        assert_eq!(Generation::of_makespan_run(&record(), false).ranked, None);
        let p = kept.progress();
        assert_eq!(
            (p.generation, p.best_objective, p.best_makespan, p.best_deadlocks, p.evaluations, p.elapsed_s),
            (7, 1100.0, 100.0, 1, 70, 1.5)
        );
        let wire = serde_json::to_value(kept.clone().without_ranked()).unwrap();
        assert_eq!(wire["ranked"], serde_json::Value::Null);
        assert!(wire.get("front").is_none() && wire.get("hypervolume").is_none());
        let back: Generation = serde_json::from_value(serde_json::to_value(&kept).unwrap()).unwrap();
        assert_eq!(back, kept);
    }

    #[test]
    fn a_non_finite_figure_is_an_error_on_the_wire_not_a_null() {
        let mut g = Generation::of_makespan_run(&record(), false);
        g.best_makespan = f64::INFINITY;
        assert!(serde_json::to_string(&g).is_err());
        assert!(serde_json::to_string(&g.progress()).is_err());
    }
}

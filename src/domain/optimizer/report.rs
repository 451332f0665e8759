//! The JSON shape of a solve result, shared by the CLI and the service.

use serde_json::{Value, json};

use super::solver::{BaselineSource, SolveResult};
use crate::domain::finite::{self, NonFinite};
use crate::domain::layout::Layout;

impl BaselineSource {
    /// The name used in JSON.
    pub fn as_str(self) -> &'static str {
        match self {
            BaselineSource::Naive => "naive",
            BaselineSource::WarmStart => "warm_start",
        }
    }
}

/// The summary of a run, as `weldpath solve` prints it; an error if a
/// figure is not finite.
pub fn result_summary(layout: &Layout, r: &SolveResult) -> Result<Value, NonFinite> {
    finite::check(&[
        ("objective", r.objective),
        ("makespan", r.makespan),
        ("lower_bound", r.lower_bound),
        ("gap", r.gap.unwrap_or(0.0)),
        ("baseline.objective", r.baseline.objective),
        ("baseline.makespan", r.baseline.makespan),
        ("improvement", r.improvement.unwrap_or(0.0)),
        ("elapsed_s", r.elapsed_s),
    ])?;
    for robot in &r.robots {
        finite::check(&[
            ("robots.completion_time", robot.completion_time),
            ("robots.wait_time", robot.wait_time),
            ("robots.travel_distance", robot.travel_distance),
        ])?;
    }
    Ok(json!({
        "objective": r.objective,
        "makespan": r.makespan,
        "deadlocks": r.deadlocks,
        "lower_bound": r.lower_bound,
        "gap": r.gap,
        "baseline": {
            "source": r.baseline.source.as_str(),
            "objective": r.baseline.objective,
            "makespan": r.baseline.makespan,
            "deadlocks": r.baseline.deadlocks,
        },
        "improvement": r.improvement,
        "generations": r.generations,
        "evaluations": r.evaluations,
        "elapsed_s": r.elapsed_s,
        "seed": r.seed,
        "stop_reason": r.stop_reason.as_str(),
        "plan": r.plan.to_value(layout),
    }))
}

/// The summary plus each robot's completion, wait, welds and travel distance.
pub fn result_details(layout: &Layout, r: &SolveResult) -> Result<Value, NonFinite> {
    let mut v = result_summary(layout, r)?;
    v["robots"] = serde_json::to_value(&r.robots).unwrap_or(Value::Null);
    Ok(v)
}

//! The JSON shape of a robust result, shared by the CLI and the service.

use serde_json::{Value, json};

use super::solver::{FrontPoint, RobustResult};
use crate::domain::finite::{self, NonFinite};
use crate::domain::layout::Layout;
use crate::domain::optimizer::params::Robustness;

impl Robustness {
    /// The name used in JSON.
    pub fn as_str(self) -> &'static str {
        match self {
            Robustness::Slack => "slack",
            Robustness::MonteCarlo => "monte_carlo",
            Robustness::Interlocked => "interlocked",
        }
    }
}

/// One front point as JSON; with `plan`, its schedule too. An error if a
/// figure is not finite.
pub fn front_point(layout: &Layout, p: &FrontPoint, plan: bool) -> Result<Value, NonFinite> {
    finite::check(&[("makespan", p.makespan), ("objective", p.objective), ("robustness", p.robustness)])?;
    let monte_carlo = p
        .monte_carlo
        .as_ref()
        .map(serde_json::to_value)
        .transpose()
        .map_err(|_| NonFinite { field: "monte_carlo".into(), value: f64::NAN })?;
    let mut v = json!({
        "schedule_id": p.index,
        "makespan": p.makespan,
        "deadlocks": p.deadlocks,
        "objective": p.objective,
        "robustness": p.robustness,
        "monte_carlo": monte_carlo,
    });
    if plan {
        v["plan"] = p.plan.to_value(layout);
    }
    Ok(v)
}

/// The summary of a robust run. Its `plan` is the fastest deadlock-free
/// schedule, so `weldpath simulate` accepts the result as it is.
pub fn robust_summary(layout: &Layout, r: &RobustResult) -> Result<Value, NonFinite> {
    finite::check(&[
        ("hypervolume", r.hypervolume),
        ("reference.0", r.reference[0]),
        ("reference.1", r.reference[1]),
        ("baseline.objective", r.baseline.objective),
        ("baseline.makespan", r.baseline.makespan),
        ("lower_bound", r.lower_bound),
        ("elapsed_s", r.elapsed_s),
    ])?;
    let pick = |i: usize| r.front.get(i).map(|p| front_point(layout, p, true)).transpose();
    let front = r.front.iter().map(|p| front_point(layout, p, false)).collect::<Result<Vec<_>, _>>()?;
    Ok(json!({
        "mode": "robust",
        "robustness": r.measure.as_str(),
        "front_size": r.front.len(),
        "hypervolume": r.hypervolume,
        "reference": r.reference,
        "fastest": pick(r.fastest)?,
        "knee": pick(r.knee)?,
        "most_robust": pick(r.most_robust)?,
        "front": front,
        "baseline": {
            "source": r.baseline.source.as_str(),
            "objective": r.baseline.objective,
            "makespan": r.baseline.makespan,
            "deadlocks": r.baseline.deadlocks,
        },
        "lower_bound": r.lower_bound,
        "generations": r.generations,
        "evaluations": r.evaluations,
        "elapsed_s": r.elapsed_s,
        "seed": r.seed,
        "stop_reason": r.stop_reason.as_str(),
        "plan": r.front.get(r.fastest).map(|p| p.plan.to_value(layout)),
    }))
}

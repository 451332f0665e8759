//! The JSON shape of a robust result, shared by the CLI and the service.

use serde_json::{Value, json};

use super::solver::{FrontPoint, RobustResult};
use crate::domain::layout::Layout;
use crate::domain::optimizer::params::Robustness;

impl Robustness {
    /// The name used in JSON.
    pub fn as_str(self) -> &'static str {
        match self {
            Robustness::Slack => "slack",
            Robustness::MonteCarlo => "monte_carlo",
        }
    }
}

/// One front point as JSON; with `plan`, its schedule too.
pub fn front_point(layout: &Layout, p: &FrontPoint, plan: bool) -> Value {
    let mut v = json!({
        "schedule_id": p.index,
        "makespan": p.makespan,
        "deadlocks": p.deadlocks,
        "objective": p.objective,
        "robustness": p.robustness,
        "monte_carlo": p.monte_carlo,
    });
    if plan {
        v["plan"] = p.plan.to_value(layout);
    }
    v
}

/// The summary of a robust run. Its `plan` is the fastest deadlock-free
/// schedule, so `weldpath simulate` accepts the result as it is.
pub fn robust_summary(layout: &Layout, r: &RobustResult) -> Value {
    let pick = |i: usize| r.front.get(i).map(|p| front_point(layout, p, true));
    json!({
        "mode": "robust",
        "robustness": r.measure.as_str(),
        "front_size": r.front.len(),
        "hypervolume": r.hypervolume,
        "reference": r.reference,
        "fastest": pick(r.fastest),
        "knee": pick(r.knee),
        "most_robust": pick(r.most_robust),
        "front": r.front.iter().map(|p| front_point(layout, p, false)).collect::<Vec<_>>(),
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
    })
}

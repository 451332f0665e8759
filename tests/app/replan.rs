//! Re-planning jobs' reference: the result `weldpath solve --from` computes
//! in-process, and the comparison of a job's result with it.

use std::sync::atomic::AtomicBool;

use serde_json::Value;
use weldpath::domain::layout::Layout;
use weldpath::domain::optimizer::params::ParameterRequest;
use weldpath::domain::optimizer::solver::NoObserver;
use weldpath::domain::start_state::{StartState, replan};

/// The result `weldpath solve --from STATE --plan PLAN` computes in-process, as JSON.
pub fn reference(layout: &Value, plan: &Value, state: &Value, population: usize, generations: u64, seed: u64) -> Value {
    let layout = Layout::from_value(layout).unwrap();
    let residual = StartState::from_value(state).unwrap().residual(&layout).unwrap();
    let current = residual.read_plan(&layout, plan).unwrap();
    let params = ParameterRequest {
        population: Some(population),
        generations: Some(generations),
        stagnation_generations: Some(1_000_000),
        seed: Some(seed),
        threads: Some(1),
        ..Default::default()
    }
    .resolve(0, 1)
    .unwrap();
    let result = replan(
        &residual,
        &current,
        params,
        weldpath::domain::optimizer::recordings::BUDGET_BYTES,
        &mut NoObserver,
        &AtomicBool::new(false),
    )
    .unwrap();
    serde_json::to_value(result).unwrap()
}

/// The figures of a result that a run reproduces exactly (wall times aside).
pub fn assert_same_run(result: &Value, reference: &Value) {
    for key in ["plan", "objective", "makespan", "deadlocks", "generations", "evaluations", "stop_reason", "robots"] {
        assert_eq!(result[key], reference[key], "{key}");
    }
    for key in ["t0", "continuation", "replanned", "difference", "lower_bound", "beat_continuation_generation"] {
        assert_eq!(result["replan"][key], reference["replan"][key], "replan.{key}");
    }
    assert_eq!(
        result["replan"]["beat_continuation_after_s"].is_null(),
        reference["replan"]["beat_continuation_generation"].is_null()
    );
}

//! A start state taken at T from a plan, simulated forward with the rest of
//! that plan, reproduces the original simulation from T: every motion's
//! start and end, on the bundled cells and on random layouts.

mod support;

use proptest::prelude::*;
use support::{random_layout, random_plan};
use weldpath::domain::layout::Layout;
use weldpath::domain::plan::Plan;
use weldpath::domain::simulator::{DEFAULT_LAMBDA, Simulator};
use weldpath::domain::start_state::StartState;
use weldpath::domain::trace::MotionRecord;

/// Checks the continuation of `plan` from its state at `at`; returns the
/// number of motions compared.
fn check_exact(layout: &Layout, plan: &Plan, at: f64) -> Result<usize, String> {
    let mut sim = Simulator::new(layout, DEFAULT_LAMBDA);
    let original = sim.trace(plan).map_err(|e| e.to_string())?;
    let state = sim.state_at(plan, at, &[]).map_err(|e| e.to_string())?;
    // Through its JSON form, as the CLI and the API pass it.
    let text = serde_json::to_string(&state).map_err(|e| e.to_string())?;
    let state = StartState::from_json_str(&text).map_err(|e| format!("{e:?}"))?;
    let residual = state.residual(layout).map_err(|e| format!("{e:?}"))?;
    let rest = residual.project(layout, plan);
    rest.validate(&residual.layout).map_err(|e| format!("{e:?}"))?;
    let mut from = Simulator::new(&residual.layout, DEFAULT_LAMBDA);
    let trace = from.trace_from_start(&rest).map_err(|e| e.to_string())?;
    let n = layout.robots.len();
    let per_robot = |ms: &[MotionRecord], filter: &dyn Fn(&MotionRecord) -> bool| -> Vec<Vec<MotionRecord>> {
        let mut out = vec![Vec::new(); n];
        for m in ms.iter().filter(|m| filter(m)) {
            out[m.robot_index].push(m.clone());
        }
        out
    };
    let want = per_robot(&original.motions, &|m| m.start >= at);
    let got = per_robot(&trace.motions, &|_| true);
    let mut compared = 0;
    for r in 0..n {
        if want[r].len() != got[r].len() {
            return Err(format!("robot {r}: {} motions after {at}, {} from the state", want[r].len(), got[r].len()));
        }
        for (a, b) in want[r].iter().zip(&got[r]) {
            if (a.start - b.start).abs() > 1e-9 || (a.end - b.end).abs() > 1e-9 || a.kind != b.kind || a.weld != b.weld
            {
                return Err(format!("robot {r} at {at}: {a:?} became {b:?}"));
            }
            compared += 1;
        }
    }
    let deadlocks_after = original.deadlocks.iter().filter(|d| d.time >= at).count() as u32;
    if trace.summary.deadlocks != deadlocks_after {
        return Err(format!("{} deadlocks after {at}, {} from the state", deadlocks_after, trace.summary.deadlocks));
    }
    if (trace.summary.makespan.max(at) - original.summary.makespan.max(at)).abs() > 1e-9 {
        return Err(format!(
            "makespan {} from the state, {} originally",
            trace.summary.makespan, original.summary.makespan
        ));
    }
    Ok(compared)
}

fn bundled(name: &str, plan: &str) -> (Layout, Plan) {
    let dir = concat!(env!("CARGO_MANIFEST_DIR"), "/examples/");
    let layout = Layout::from_json_str(&std::fs::read_to_string(format!("{dir}{name}")).unwrap()).unwrap();
    let plan = Plan::from_json_str(&layout, &std::fs::read_to_string(format!("{dir}{plan}")).unwrap()).unwrap();
    (layout, plan)
}

#[test]
fn the_state_at_t_and_the_rest_of_the_plan_reproduce_the_bundled_cells_runs() {
    for (cell, plan) in [
        ("tiny-wait.json", "tiny-wait.plan.json"),
        ("tiny-deadlock.json", "tiny-deadlock.plan.json"),
        ("trans-panel.json", "trans-panel.plan.json"),
        ("trans-panel.json", "trans-panel.best.plan.json"),
        ("trans-panel-C10R4.json", "trans-panel-C10R4.plan.json"),
        ("trans-panel-C15R4-dense.json", "trans-panel-C15R4-dense.plan.json"),
        ("trans-panel-wide.json", "trans-panel-wide.best.plan.json"),
    ] {
        let (layout, plan) = bundled(cell, plan);
        let makespan = Simulator::new(&layout, DEFAULT_LAMBDA).evaluate(&plan).unwrap().makespan;
        let mut compared = 0;
        for f in [0.0, 0.013, 0.25, 0.5, 0.61, 0.9, 1.0, 1.2] {
            compared += check_exact(&layout, &plan, f * makespan).unwrap_or_else(|e| panic!("{cell} {f}: {e}"));
        }
        assert!(compared > 0, "{cell}");
    }
}

#[test]
fn a_state_taken_at_a_motion_start_or_end_reproduces_the_run() {
    // The hardest instants: exactly when motions start and end.
    let (layout, plan) = bundled("trans-panel.json", "trans-panel.best.plan.json");
    let trace = Simulator::new(&layout, DEFAULT_LAMBDA).trace(&plan).unwrap();
    for m in trace.motions.iter().step_by(97) {
        for at in [m.start, m.end] {
            check_exact(&layout, &plan, at).unwrap_or_else(|e| panic!("at {at}: {e}"));
        }
    }
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(200))]

    #[test]
    fn the_state_at_t_reproduces_the_run_on_random_layouts(seed in any::<u64>(), f in 0.0..1.1f64) {
        let layout = random_layout(seed, true);
        let plan = random_plan(&layout, seed);
        let makespan = Simulator::new(&layout, DEFAULT_LAMBDA).evaluate(&plan).unwrap().makespan;
        let r = check_exact(&layout, &plan, f * makespan);
        prop_assert!(r.is_ok(), "{:?}", r);
    }
}

//! The bundled example cells and plans, for the domain's unit tests.

use super::layout::Layout;
use super::plan::Plan;

/// `examples/LAYOUT` and `examples/PLAN`, parsed.
pub fn example(layout: &str, plan: &str) -> (Layout, Plan) {
    let dir = env!("CARGO_MANIFEST_DIR");
    let read = |n: &str| std::fs::read_to_string(format!("{dir}/examples/{n}")).expect("the example exists");
    let layout = Layout::from_json_str(&read(layout)).expect("the example layout is valid");
    let plan = Plan::from_json_str(&layout, &read(plan)).expect("the example plan is valid");
    (layout, plan)
}

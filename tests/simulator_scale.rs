//! The simulator on the scaled trans-panel cells (10 to 60 robots): the heap
//! start queue and the grid broad phase give exactly the figures of the
//! simulator before them, pinned here, and exactly the traces of the
//! scanned-queue, all-pairs reference.

use weldpath::domain::layout::Layout;
use weldpath::domain::plan::Plan;
mod support;

use weldpath::domain::simulator::{DEFAULT_LAMBDA, Simulator, SimulatorOptions, Snapshots};
use weldpath::domain::start_queue::QueueKind;

/// Cell, makespan, deadlocks, total wait and queue events of the naive plan,
/// printed by the simulator before the heap queue (commit 9c3ac83,
/// `examples/scaling simulate` and `weldpath simulate`).
const PINNED: [(&str, f64, u32, f64, u64); 5] = [
    ("trans-panel", 3865.5495823421797, 3, 2885.7720944933944, 1379),
    ("trans-panel-C10R2", 4089.8106399933404, 1, 5584.825112501499, 2746),
    ("trans-panel-C10R4", 4567.449541379693, 5, 6044.447849127577, 5328),
    ("trans-panel-C15R4", 4872.400525058859, 8, 10037.050729855871, 8041),
    ("trans-panel-C15R4-dense", 8155.551013156907, 28, 21959.74777031713, 16336),
];

fn load(name: &str) -> (Layout, Plan) {
    let dir = concat!(env!("CARGO_MANIFEST_DIR"), "/examples");
    let layout = Layout::from_json_str(&std::fs::read_to_string(format!("{dir}/{name}.json")).unwrap()).unwrap();
    let plan =
        Plan::from_json_str(&layout, &std::fs::read_to_string(format!("{dir}/{name}.plan.json")).unwrap()).unwrap();
    (layout, plan)
}

#[test]
fn naive_plans_on_the_scaled_cells_keep_their_figures_bit_for_bit() {
    for (name, makespan, deadlocks, wait, events) in PINNED {
        let (layout, plan) = load(name);
        let mut sim = Simulator::new(&layout, DEFAULT_LAMBDA);
        let out = sim.evaluate(&plan).unwrap();
        assert_eq!(out.makespan.to_bits(), makespan.to_bits(), "{name}: makespan {}", out.makespan);
        assert_eq!(out.total_wait.to_bits(), wait.to_bits(), "{name}: total wait {}", out.total_wait);
        assert_eq!(out.deadlocks, deadlocks, "{name}");
        assert_eq!(sim.last_events(), events, "{name}");
    }
}

#[test]
fn the_heap_queue_traces_equal_the_scanned_reference_on_the_scaled_cells() {
    let reference = SimulatorOptions { all_pairs: true, queue: QueueKind::Scan, check_static_motions: true };
    for (name, ..) in PINNED {
        let (layout, plan) = load(name);
        let heap = Simulator::new(&layout, DEFAULT_LAMBDA).trace(&plan).unwrap();
        let scan = Simulator::with_options(&layout, DEFAULT_LAMBDA, reference).trace(&plan).unwrap();
        assert!(heap.motions.iter().any(|m| m.wait_before > 0.0), "{name}: no waits to compare");
        assert_eq!(heap, scan, "{name}");
    }
}

#[test]
fn bounded_runs_of_children_give_up_early_and_only_above_the_bound() {
    // The bottleneck search's use: children of the naive plan, each bounded
    // by the naive plan's J. Those that finish are the full runs; those that
    // give up are worse, and they give up before their last event.
    for name in ["trans-panel", "trans-panel-C10R4"] {
        let (layout, naive) = load(name);
        let mut sim = Simulator::new(&layout, DEFAULT_LAMBDA);
        let mut full = Simulator::new(&layout, DEFAULT_LAMBDA);
        let mut snapshots = Snapshots::new();
        let bound = sim.evaluate_recording(&naive, &mut snapshots).unwrap().objective;
        let (mut abandoned, mut handled, mut events) = (0, 0, 0);
        for seed in 0..40 {
            let child = support::mutated_plan(&layout, &naive, seed);
            let expected = full.evaluate(&child).unwrap();
            match sim.evaluate_from_within(&child, &snapshots, bound).unwrap() {
                Some(o) => assert_eq!(o, expected, "{name}, child {seed}"),
                None => {
                    assert!(expected.objective > bound, "{name}, child {seed}");
                    abandoned += 1;
                    handled += sim.last_events();
                    events += full.last_events();
                }
            }
        }
        assert!(abandoned > 0, "{name}: no child gave up");
        assert!(handled < events, "{name}: the abandoned runs handled all {events} events");
    }
}

#[test]
fn an_incremental_load_after_a_perturbed_run_rebuilds_the_motions() {
    // A perturbed run scales the loaded motions' durations; the next
    // incremental evaluation of the same plan must not reuse them.
    let (layout, naive) = load("trans-panel");
    let mut sim = Simulator::new(&layout, DEFAULT_LAMBDA);
    let nominal = sim.evaluate(&naive).unwrap();
    let slow = sim.evaluate_perturbed(&naive, &mut |_, _| 1.5).unwrap();
    assert!(slow.makespan > nominal.makespan);
    let mut snapshots = Snapshots::new();
    assert_eq!(sim.evaluate_recording(&naive, &mut snapshots).unwrap(), nominal);
    sim.evaluate_perturbed(&naive, &mut |_, _| 1.5).unwrap();
    assert_eq!(sim.evaluate_from(&naive, &snapshots).unwrap(), nominal);
    // Nor may a bounded run reuse the lower bounds of perturbed durations.
    assert_eq!(sim.evaluate_from_within(&naive, &snapshots, nominal.objective).unwrap(), Some(nominal));
    sim.evaluate_perturbed(&naive, &mut |_, _| 1.5).unwrap();
    assert_eq!(sim.evaluate_from_within(&naive, &snapshots, nominal.objective).unwrap(), Some(nominal));
}

#[test]
fn children_of_the_naive_plans_resume_bit_for_bit_and_skip_events() {
    for name in ["trans-panel", "trans-panel-C10R4"] {
        let (layout, naive) = load(name);
        let mut sim = Simulator::new(&layout, DEFAULT_LAMBDA);
        let mut full = Simulator::new(&layout, DEFAULT_LAMBDA);
        let mut snapshots = Snapshots::new();
        sim.evaluate_recording(&naive, &mut snapshots).unwrap();
        assert!(snapshots.len() > 10, "{name}: {} snapshots", snapshots.len());
        let (mut skipped, mut events) = (0, 0);
        for seed in 0..40 {
            let child = support::mutated_plan(&layout, &naive, seed);
            let resumed = sim.evaluate_from(&child, &snapshots).unwrap();
            assert_eq!(resumed, full.evaluate(&child).unwrap(), "{name}, child {seed}");
            assert_eq!(sim.robot_outcomes(), full.robot_outcomes(), "{name}, child {seed}");
            assert_eq!(sim.last_events(), full.last_events());
            skipped += sim.last_resumed_at();
            events += sim.last_events();
        }
        // A change to one robot's sequence leaves the run's start alone.
        assert!(skipped * 4 > events, "{name}: only {skipped} of {events} events skipped");
    }
}

#[test]
fn a_recording_of_another_layout_gives_a_full_run() {
    let (layout, naive) = load("trans-panel");
    let copy = layout.clone();
    let mut snapshots = Snapshots::new();
    Simulator::new(&layout, DEFAULT_LAMBDA).evaluate_recording(&naive, &mut snapshots).unwrap();
    let child = support::mutated_plan(&layout, &naive, 3);
    let mut sim = Simulator::new(&copy, DEFAULT_LAMBDA);
    let resumed = sim.evaluate_from(&child, &snapshots).unwrap();
    assert_eq!(sim.last_resumed_at(), 0);
    assert_eq!(resumed, Simulator::new(&layout, DEFAULT_LAMBDA).evaluate(&child).unwrap());
    // On the recorded layout itself the same child does resume.
    let mut same = Simulator::new(&layout, DEFAULT_LAMBDA);
    assert_eq!(same.evaluate_from(&child, &snapshots).unwrap(), resumed);
    assert!(same.last_resumed_at() > 0);
}

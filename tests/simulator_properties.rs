//! Property tests of the simulator on random small layouts.

mod support;

use proptest::prelude::*;
use support::{mutated_plan, random_layout, random_plan};
use weldpath::domain::geometry::{Region, Vec2, regions_interfere};
use weldpath::domain::layout::Layout;
use weldpath::domain::motion::build_motions;
use weldpath::domain::simulator::{DEFAULT_LAMBDA, Simulator, SimulatorOptions, Snapshots};
use weldpath::domain::start_queue::QueueKind;
use weldpath::domain::trace::{MotionRecord, Trace};

/// The region of robot `r` at time `t`, rebuilt from the trace records that
/// were started before record `before` (later records at the same time had
/// not happened yet when that start was decided).
fn region_from_trace(layout: &Layout, trace: &Trace, r: usize, t: f64, before: usize) -> Region {
    let (d1, d2) = (layout.interference.delta_along, layout.interference.delta_across);
    let mut heading = Vec2::UNIT_X;
    let mut last: Option<&MotionRecord> = None;
    for m in trace.motions[..before].iter().filter(|m| m.robot_index == r) {
        if m.kind.is_move() {
            heading = m.to.minus(m.from).scale(1.0 / m.to.minus(m.from).length());
        }
        last = Some(m);
    }
    match last {
        Some(m) if t < m.end && m.kind.is_move() => {
            let f = ((t - m.start) / (m.end - m.start)).clamp(0.0, 1.0);
            Region::sweep(m.from.lerp(m.to, f), m.to, heading, d1, d2)
        }
        Some(m) => Region::stationary(m.to, heading, d1, d2),
        None => Region::stationary(layout.robots[r].home, heading, d1, d2),
    }
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(300))]

    #[test]
    fn without_interference_completion_is_the_sum_of_motion_durations(seed in any::<u64>()) {
        let layout = random_layout(seed, false);
        let plan = random_plan(&layout, seed);
        let mut sim = Simulator::new(&layout, DEFAULT_LAMBDA);
        let out = sim.evaluate(&plan).unwrap();
        prop_assert_eq!(out.deadlocks, 0);
        prop_assert_eq!(out.total_wait, 0.0);
        let mut motions = Vec::new();
        for (r, seq) in plan.sequences.iter().enumerate() {
            build_motions(&layout, r, seq, &mut motions);
            let expected: f64 = motions.iter().map(|m| m.duration).sum();
            let got = sim.robot_outcomes()[r].completion;
            prop_assert!((got - expected).abs() <= 1e-9 * expected.max(1.0), "robot {r}: {got} vs {expected}");
        }
    }

    #[test]
    fn every_normal_start_is_free_of_interference(seed in any::<u64>()) {
        let layout = random_layout(seed, true);
        let plan = random_plan(&layout, seed);
        let trace = Simulator::new(&layout, DEFAULT_LAMBDA).trace(&plan).unwrap();
        let (d1, d2) = (layout.interference.delta_along, layout.interference.delta_across);
        for (i, m) in trace.motions.iter().enumerate() {
            if m.deadlock {
                continue;
            }
            let k = m.robot_index;
            let dk = if m.kind.is_move() {
                let axis = m.to.minus(m.from).scale(1.0 / m.to.minus(m.from).length());
                Region::sweep(m.from, m.to, axis, d1, d2)
            } else {
                region_from_trace(&layout, &trace, k, m.start, i)
            };
            for other in (0..layout.robots.len()).filter(|&o| o != k) {
                let rm = region_from_trace(&layout, &trace, other, m.start, i);
                prop_assert!(!regions_interfere(&dk, &rm), "motion {i} of robot {k} at {} overlaps robot {other}", m.start);
            }
        }
        // Each record's timing is consistent.
        for m in &trace.motions {
            prop_assert!(m.end > m.start && m.wait_before >= 0.0);
            prop_assert_eq!(m.wait_before > 0.0, !m.waited_for.is_empty() && m.wait_before > 0.0);
        }
    }

    #[test]
    fn evaluation_and_trace_modes_agree_bit_for_bit(seed in any::<u64>()) {
        let layout = random_layout(seed, true);
        let plan = random_plan(&layout, seed);
        let mut sim = Simulator::new(&layout, DEFAULT_LAMBDA);
        let summary = sim.summarize(&plan).unwrap();
        let trace = sim.trace(&plan).unwrap();
        prop_assert_eq!(&summary, &trace.summary);
        prop_assert_eq!(trace.deadlocks.len() as u32, summary.deadlocks);
        prop_assert_eq!(trace.motions.iter().filter(|m| m.deadlock).count() as u32, summary.deadlocks);
        let wait: f64 = trace.motions.iter().map(|m| m.wait_before).sum();
        prop_assert!((wait - summary.total_wait).abs() <= 1e-9 * wait.max(1.0));
    }

    #[test]
    fn the_same_input_gives_the_same_output(seed in any::<u64>()) {
        let layout = random_layout(seed, true);
        let plan = random_plan(&layout, seed);
        let a = Simulator::new(&layout, DEFAULT_LAMBDA).summarize(&plan).unwrap();
        let mut sim = Simulator::new(&layout, DEFAULT_LAMBDA);
        let other = random_plan(&layout, seed.wrapping_add(1));
        sim.evaluate(&other).unwrap();
        let b = sim.summarize(&plan).unwrap();
        prop_assert_eq!(a, b);
    }

    #[test]
    fn the_broad_phase_never_changes_a_result(seed in any::<u64>()) {
        let layout = random_layout(seed, true);
        let plan = random_plan(&layout, seed);
        let fast = Simulator::new(&layout, DEFAULT_LAMBDA).trace(&plan).unwrap();
        let all = Simulator::with_options(&layout, DEFAULT_LAMBDA, SimulatorOptions { all_pairs: true, ..SimulatorOptions::default() })
            .trace(&plan)
            .unwrap();
        prop_assert_eq!(fast, all);
    }

    #[test]
    fn the_heap_queue_gives_the_scanned_queues_results(seed in any::<u64>()) {
        // The scanned queue with every pair checked is the simulator as it was
        // before the heap and the grid broad phase.
        let layout = random_layout(seed, true);
        let plan = random_plan(&layout, seed);
        let mut sim = Simulator::new(&layout, DEFAULT_LAMBDA);
        let reference = SimulatorOptions { all_pairs: true, queue: QueueKind::Scan, check_static_motions: true };
        let mut old = Simulator::with_options(&layout, DEFAULT_LAMBDA, reference);
        prop_assert_eq!(sim.trace(&plan).unwrap(), old.trace(&plan).unwrap());
        prop_assert_eq!(sim.last_events(), old.last_events());
        let other = random_plan(&layout, seed ^ 0x5555);
        prop_assert_eq!(sim.evaluate(&other).unwrap(), old.evaluate(&other).unwrap());
    }

    #[test]
    fn a_bounded_run_gives_up_only_on_plans_above_its_bound(seed in any::<u64>(), slack in -0.05f64..0.05) {
        // A chain of children, each resumed from its parent's recording with
        // a bound near the parent's J: a run that finishes is the full run,
        // and one that gives up is of a plan whose J is above the bound.
        let layout = random_layout(seed, true);
        let mut parent = random_plan(&layout, seed);
        let mut sim = Simulator::new(&layout, DEFAULT_LAMBDA);
        let mut full = Simulator::new(&layout, DEFAULT_LAMBDA);
        let mut snapshots = Snapshots::with_interval(2);
        for step in 0..6u64 {
            let recorded = sim.evaluate_recording(&parent, &mut snapshots).unwrap();
            let child = mutated_plan(&layout, &parent, seed.wrapping_add(step));
            let bound = recorded.objective * (1.0 + slack);
            let expected = full.evaluate(&child).unwrap();
            match sim.evaluate_from_within(&child, &snapshots, bound).unwrap() {
                Some(o) => {
                    prop_assert_eq!(o, expected, "step {}", step);
                    prop_assert_eq!(sim.robot_outcomes(), full.robot_outcomes());
                    prop_assert_eq!(sim.last_events(), full.last_events());
                    prop_assert_eq!(sim.last_abandoned_at(), f64::INFINITY);
                }
                None => {
                    prop_assert!(expected.objective > bound, "step {}: J {} gave up at bound {}", step, expected.objective, bound);
                    prop_assert!(sim.last_events() <= full.last_events());
                    // It gave up at an attempt of the run, so before its end.
                    let at = sim.last_abandoned_at();
                    prop_assert!((0.0..=expected.makespan).contains(&at), "step {}: gave up at {}", step, at);
                }
            }
            // The unbounded run after a bounded one is the full run.
            prop_assert_eq!(sim.evaluate_from(&child, &snapshots).unwrap(), expected);
            prop_assert_eq!(sim.last_abandoned_at(), f64::INFINITY);
            parent = child;
        }
    }

    #[test]
    fn resuming_a_parents_run_equals_a_full_run(seed in any::<u64>(), interval in 1u64..4) {
        // Snapshots before nearly every event, so that resumption is tried at
        // every kind of point, then a chain of children each from the last.
        let layout = random_layout(seed, true);
        let mut parent = random_plan(&layout, seed);
        let mut sim = Simulator::new(&layout, DEFAULT_LAMBDA);
        let mut full = Simulator::new(&layout, DEFAULT_LAMBDA);
        let mut snapshots = Snapshots::with_interval(interval);
        for step in 0..6u64 {
            let recorded = sim.evaluate_recording(&parent, &mut snapshots).unwrap();
            prop_assert_eq!(recorded, full.evaluate(&parent).unwrap());
            let child = mutated_plan(&layout, &parent, seed.wrapping_add(step));
            prop_assert!(child.validate(&layout).is_ok());
            let resumed = sim.evaluate_from(&child, &snapshots).unwrap();
            prop_assert_eq!(resumed, full.evaluate(&child).unwrap(), "step {}", step);
            prop_assert_eq!(sim.robot_outcomes(), full.robot_outcomes());
            prop_assert_eq!(sim.last_events(), full.last_events());
            prop_assert!(sim.last_resumed_at() <= sim.last_events());
            parent = child;
        }
    }
}

#[test]
fn resumption_really_skips_events_on_random_cells() {
    // Guards the property above: it is only meaningful if children resume
    // from a later point than the start.
    let (mut skipped, mut events) = (0, 0);
    for seed in 0..200 {
        let layout = random_layout(seed, true);
        let parent = random_plan(&layout, seed);
        let mut sim = Simulator::new(&layout, DEFAULT_LAMBDA);
        let mut snapshots = Snapshots::with_interval(1);
        sim.evaluate_recording(&parent, &mut snapshots).unwrap();
        sim.evaluate_from(&mutated_plan(&layout, &parent, seed), &snapshots).unwrap();
        skipped += sim.last_resumed_at();
        events += sim.last_events();
    }
    assert!(skipped * 5 > events, "only {skipped} of {events} events skipped");
}

#[test]
fn random_layouts_do_exercise_waits_and_deadlocks() {
    // Guards the generator itself: the properties above are only meaningful
    // if the random cells really make robots wait and deadlock.
    let (mut waits, mut deadlocks) = (0, 0);
    for seed in 0..300 {
        let layout = random_layout(seed, true);
        let plan = random_plan(&layout, seed);
        let trace = Simulator::new(&layout, DEFAULT_LAMBDA).trace(&plan).unwrap();
        waits += trace.motions.iter().filter(|m| m.wait_before > 0.0).count();
        deadlocks += trace.deadlocks.len();
    }
    assert!(waits > 50, "only {waits} waits");
    assert!(deadlocks > 20, "only {deadlocks} deadlocks");
}

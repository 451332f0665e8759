//! Hand-computed simulator scenarios. Each derives its expected figures in a
//! comment from the normative rules. Unless noted, δ1 = δ2 = 100 mm and
//! travel is 100 mm/s, so regions are easy to draw on paper.

use serde_json::{Value, json};

use super::*;
use crate::domain::motion::MotionKind;

/// Tolerance for release times, which sit within ~1e-8 s of the exact value
/// because the threshold is a 1e-6 mm penetration at 100 mm/s.
const TOL: f64 = 1e-6;

fn cell(robots: Value, welds: Value, statics: [f64; 4]) -> Layout {
    let [descend, sense, ascend, service] = statics;
    Layout::from_value(&json!({
        "table": {"width": 2000, "height": 1000},
        "defaults": {"travel_speed": 100, "weld_speed": 10, "descend_time": descend, "sense_time": sense,
                     "ascend_time": ascend, "service_time": service},
        "interference": {"delta_along": 100, "delta_across": 100},
        "robots": robots,
        "workpieces": [{"id": "P", "origin": [0, 0], "welds": welds}]
    }))
    .unwrap()
}

fn plan(layout: &Layout, doc: Value) -> Plan {
    Plan::from_value(layout, &json!({ "sequences": doc })).unwrap()
}

fn near(a: f64, b: f64) -> bool {
    (a - b).abs() <= TOL
}

fn full_reach() -> Value {
    json!({"min": [0, 0], "max": [2000, 1000]})
}

#[test]
fn single_robot_runs_all_seven_motions_with_a_service_position() {
    // R1 at (0,0), service position (600,0), statics 1/2/3/4 s, return home.
    // W1 (300,400)->(600,400):
    //   approach 500 mm / 100 = 5, descend 1, sense 2, weld 300 / 10 = 30,
    //   ascend 3, retreat (600,400)->(600,0) 400 / 100 = 4, service 4   => 49
    // W2 (600,300)->(600,100):
    //   approach (600,0)->(600,300) 3, descend 1, sense 2, weld 200 / 10 = 20,
    //   ascend 3, retreat 100 / 100 = 1, service 4                      => 34
    // return (600,0)->(0,0) 6.                           makespan = 49 + 34 + 6 = 89
    let layout = cell(
        json!([{"id": "R1", "home": [0, 0], "reach": full_reach(), "service_position": [600, 0], "return_home": true}]),
        json!([{"id": "W1", "start": [300, 400], "end": [600, 400]},
               {"id": "W2", "start": [600, 300], "end": [600, 100]}]),
        [1.0, 2.0, 3.0, 4.0],
    );
    let p = plan(&layout, json!({"R1": ["W1", "W2"]}));
    let mut sim = Simulator::new(&layout, DEFAULT_LAMBDA);
    let out = sim.evaluate(&p).unwrap();
    assert_eq!(out.makespan, 89.0);
    assert_eq!(out.deadlocks, 0);
    assert_eq!(out.objective, 89.0);
    assert_eq!(out.total_wait, 0.0);
    let trace = sim.trace(&p).unwrap();
    assert_eq!(trace.motions.len(), 15);
    let durations: Vec<f64> = trace.motions.iter().map(|m| m.end - m.start).collect();
    assert_eq!(durations, [5.0, 1.0, 2.0, 30.0, 3.0, 4.0, 4.0, 3.0, 1.0, 2.0, 20.0, 3.0, 1.0, 4.0, 6.0]);
    let last = trace.motions.last().unwrap();
    assert_eq!(last.kind, MotionKind::Return);
    assert_eq!(last.weld, None);
    assert_eq!(last.to, Vec2::new(0.0, 0.0));
}

#[test]
fn robot_waits_for_a_moving_neighbours_shrinking_region() {
    // R1 approaches (0,0)->(1000,0), t in [0,10]; its region spans
    // x in [100t - 100, 1100], y in [-100, 100].
    // R2 at (300,400) wants to approach (300,150): D2 spans x in [200,400],
    // y in [50,500], overlapping R1's region by 50 mm in y. R2 (second in layout
    // order) waits until R1's rear edge passes x = 400: 100t - 100 = 400, t = 5.
    // It then approaches 250 mm in 2.5 s, ending at 7.5. R1 ends at 10.
    // Static times are 0 and the welds are spots, so approaches are all there is.
    let layout = cell(
        json!([{"id": "R1", "home": [0, 0], "reach": full_reach()},
               {"id": "R2", "home": [300, 400], "reach": full_reach()}]),
        json!([{"id": "W1", "start": [1000, 0], "end": [1000, 0]},
               {"id": "W2", "start": [300, 150], "end": [300, 150]}]),
        [0.0; 4],
    );
    let p = plan(&layout, json!({"R1": ["W1"], "R2": ["W2"]}));
    let mut sim = Simulator::new(&layout, DEFAULT_LAMBDA);
    let s = sim.summarize(&p).unwrap();
    assert_eq!(s.makespan, 10.0);
    assert_eq!(s.deadlocks, 0);
    assert!(near(s.robots[1].wait_time, 5.0), "{s:?}");
    assert!(near(s.robots[1].completion_time, 7.5), "{s:?}");
    assert!(s.robots[1].wait_time <= 5.0, "release must be the earliest clear time");
    let trace = sim.trace(&p).unwrap();
    let r2 = trace.motions.iter().find(|m| m.robot == "R2").unwrap();
    assert_eq!(r2.waited_for, ["R1"]);
    assert!(near(r2.wait_before, 5.0));
    assert!(!r2.deadlock);
}

#[test]
fn robot_waits_through_a_neighbours_static_motions() {
    // R1 (statics 2/3/1/4) sits at (0,0), region [-100,100]². Its first weld is a
    // spot at its home, so it descends [0,2], senses [2,5], ascends [5,6] and
    // services [6,10] in place, then approaches W1b at (0,400) during [10,14].
    // R2 (statics 0) at (400,0) wants to approach (150,0): D2 spans x in [50,500],
    // overlapping R1's region by 50 mm. It retries at 2, 5, 6 and 10 (each the
    // end of R1's static motion). At 10 R1 moves +y, its region's rear edge at
    // y = 100(t - 10) - 100 clears D2's y = 100 at t = 12.
    // R2 waits 12 s in all, approaches 250 mm in 2.5 s and ends at 14.5.
    // R1 then descends [14,16], senses [16,19], ascends [19,20], services [20,24].
    let layout = cell(
        json!([{"id": "R1", "home": [0, 0], "reach": full_reach(),
                "descend_time": 2, "sense_time": 3, "ascend_time": 1, "service_time": 4},
               {"id": "R2", "home": [400, 0], "reach": full_reach()}]),
        json!([{"id": "W1a", "start": [0, 0], "end": [0, 0]},
               {"id": "W1b", "start": [0, 400], "end": [0, 400]},
               {"id": "W2", "start": [150, 0], "end": [150, 0]}]),
        [0.0; 4],
    );
    let p = plan(&layout, json!({"R1": ["W1a", "W1b"], "R2": ["W2"]}));
    let mut sim = Simulator::new(&layout, DEFAULT_LAMBDA);
    let s = sim.summarize(&p).unwrap();
    assert_eq!(s.makespan, 24.0);
    assert_eq!(s.deadlocks, 0);
    assert!(near(s.robots[1].wait_time, 12.0), "{s:?}");
    assert!(near(s.robots[1].completion_time, 14.5), "{s:?}");
    assert_eq!(s.robots[0].wait_time, 0.0);
}

#[test]
fn two_robots_swapping_places_deadlock_once() {
    // R1 at (200,0) must go to (1000,0); R2 at (1000,0) must go to (0,0).
    // t = 0, R1 first: D1 spans x in [100,1100] and meets R2's region
    //   [900,1100]; R2 has not moved, so R1 waits for it (W(R1) = R2, T' = 0).
    // t = 0, R2: D2 spans x in [-100,1100] and meets R1's region [100,300];
    //   the chain R1 -> W(R1) = R2 closes on R2 itself: deadlock 1, R2 starts
    //   anyway and moves during [0,10].
    // t = 0, R1 again: R2's region shrinks to x in [-100, 1100 - 100t] and
    //   clears D1 (from x = 100) at t = 10 - 1e-8; R1 then moves 800 mm in 8 s.
    // N_D = 1, makespan 18, J = 18 + 1000.
    let layout = cell(
        json!([{"id": "R1", "home": [200, 0], "reach": full_reach()},
               {"id": "R2", "home": [1000, 0], "reach": full_reach()}]),
        json!([{"id": "W1", "start": [1000, 0], "end": [1000, 0]},
               {"id": "W2", "start": [0, 0], "end": [0, 0]}]),
        [0.0; 4],
    );
    let p = plan(&layout, json!({"R1": ["W1"], "R2": ["W2"]}));
    let mut sim = Simulator::new(&layout, DEFAULT_LAMBDA);
    let out = sim.evaluate(&p).unwrap();
    assert_eq!(out.deadlocks, 1);
    assert!(near(out.makespan, 18.0), "{out:?}");
    assert!(near(out.objective, 1018.0), "{out:?}");
    let trace = sim.trace(&p).unwrap();
    assert_eq!(trace.deadlocks.len(), 1);
    let d = &trace.deadlocks[0];
    assert_eq!((d.time, d.robot.as_str(), d.involved.clone()), (0.0, "R2", vec!["R1".to_string()]));
    let r2 = trace.motions.iter().find(|m| m.robot == "R2").unwrap();
    assert!(r2.deadlock);
    assert_eq!(r2.waited_for, ["R1"]);
    let r1 = trace.motions.iter().find(|m| m.robot == "R1").unwrap();
    assert!(!r1.deadlock);
    assert!(near(r1.wait_before, 10.0));
    assert_eq!(r1.waited_for, ["R2"]);
}

#[test]
fn a_parked_robot_blocks_with_a_deadlock_at_every_start() {
    // R1 has no welds: it is parked at (500,0) from t = 0, region [400,600] x [-100,100].
    // R2 at (1000,0) approaches (600,0): D2 spans x in [500,1100] -> blocked by a
    // parked robot: deadlock 1 at t = 0, override, approach [0,4].
    // Then its descend (1 s) at (600,0), heading -x, region [500,700]: deadlock 2
    // at t = 4, override, descend [4,5]. Makespan 5, J = 5 + 2·1000.
    let layout = cell(
        json!([{"id": "R1", "home": [500, 0], "reach": full_reach()},
               {"id": "R2", "home": [1000, 0], "reach": full_reach(), "descend_time": 1}]),
        json!([{"id": "W2", "start": [600, 0], "end": [600, 0]}]),
        [0.0; 4],
    );
    let p = plan(&layout, json!({"R2": ["W2"]}));
    let mut sim = Simulator::new(&layout, DEFAULT_LAMBDA);
    let out = sim.evaluate(&p).unwrap();
    assert_eq!(out.deadlocks, 2);
    assert_eq!(out.makespan, 5.0);
    assert_eq!(out.objective, 2005.0);
    assert_eq!(sim.robot_outcomes()[0].completion, 0.0);
    let trace = sim.trace(&p).unwrap();
    let times: Vec<f64> = trace.deadlocks.iter().map(|d| d.time).collect();
    assert_eq!(times, [0.0, 4.0]);
    assert!(trace.deadlocks.iter().all(|d| d.involved == ["R1"] && d.robot == "R2"));
}

#[test]
fn diagonal_moves_use_oriented_regions() {
    // R1 moves along u = (0.8, 0.6) from (400,300) to (1200,900), 1000 mm in 10 s.
    // R2 at (0,0) follows on the same line to (400,300). In coordinates along u
    // (s = 0 at the origin), R1's start is at s = 500, D2 spans s in [-100, 600],
    // R1's region spans s in [400 + 100t, 1600]; both are ±100 across the line.
    // The overlap along u is 600 - (400 + 100t), which reaches 0 at t = 2.
    // (Axis-aligned boxes around the same rectangles would still overlap then.)
    // R2 then moves 500 mm in 5 s and ends at 7; R1 ends at 10.
    let layout = cell(
        json!([{"id": "R1", "home": [400, 300], "reach": full_reach()},
               {"id": "R2", "home": [0, 0], "reach": full_reach()}]),
        json!([{"id": "W1", "start": [1200, 900], "end": [1200, 900]},
               {"id": "W2", "start": [400, 300], "end": [400, 300]}]),
        [0.0; 4],
    );
    let p = plan(&layout, json!({"R1": ["W1"], "R2": ["W2"]}));
    let mut sim = Simulator::new(&layout, DEFAULT_LAMBDA);
    let s = sim.summarize(&p).unwrap();
    assert!(near(s.makespan, 10.0));
    assert_eq!(s.deadlocks, 0);
    assert!(near(s.robots[1].wait_time, 2.0), "{s:?}");
    assert!(near(s.robots[1].completion_time, 7.0), "{s:?}");
}

#[test]
fn rotated_workpiece_welds_in_world_coordinates() {
    // Workpiece at (1000,500) rotated 90° CCW: local (0,0)->(300,0) becomes world
    // (1000,500)->(1000,800). R1 at (1000,100): approach 400 mm = 4 s, weld
    // 300 mm at 10 mm/s = 30 s. Makespan 34.
    let layout = Layout::from_value(&json!({
        "table": {"width": 2000, "height": 1000},
        "defaults": {"travel_speed": 100, "weld_speed": 10, "descend_time": 0, "sense_time": 0,
                     "ascend_time": 0, "service_time": 0},
        "interference": {"delta_along": 100, "delta_across": 100},
        "robots": [{"id": "R1", "home": [1000, 100], "reach": full_reach()}],
        "workpieces": [{"id": "P", "origin": [1000, 500], "rotation_deg": 90,
                        "welds": [{"id": "W1", "start": [0, 0], "end": [300, 0]}]}]
    }))
    .unwrap();
    let p = plan(&layout, json!({"R1": ["W1"]}));
    let mut sim = Simulator::new(&layout, DEFAULT_LAMBDA);
    let trace = sim.trace(&p).unwrap();
    assert_eq!(trace.summary.makespan, 34.0);
    let weld = &trace.motions[1];
    assert_eq!(weld.kind, MotionKind::Weld);
    assert_eq!((weld.from, weld.to), (Vec2::new(1000.0, 500.0), Vec2::new(1000.0, 800.0)));
}

#[test]
fn interference_disabled_means_no_waits() {
    // The swap scenario without interference: R1 800 mm = 8 s, R2 1000 mm = 10 s.
    let mut doc = json!({
        "table": {"width": 2000, "height": 1000},
        "defaults": {"travel_speed": 100, "weld_speed": 10, "descend_time": 0, "sense_time": 0,
                     "ascend_time": 0, "service_time": 0},
        "interference": {"enabled": false},
        "robots": [{"id": "R1", "home": [200, 0], "reach": full_reach()},
                   {"id": "R2", "home": [1000, 0], "reach": full_reach()}],
        "workpieces": [{"id": "P", "origin": [0, 0], "welds": [
            {"id": "W1", "start": [1000, 0], "end": [1000, 0]},
            {"id": "W2", "start": [0, 0], "end": [0, 0]}]}]
    });
    let layout = Layout::from_value(&doc).unwrap();
    let p = plan(&layout, json!({"R1": ["W1"], "R2": ["W2"]}));
    let out = Simulator::new(&layout, DEFAULT_LAMBDA).evaluate(&p).unwrap();
    assert_eq!((out.makespan, out.deadlocks, out.total_wait), (10.0, 0, 0.0));
    doc["interference"] = json!({"enabled": true, "delta_along": 100, "delta_across": 100});
    let layout = Layout::from_value(&doc).unwrap();
    let out = Simulator::new(&layout, DEFAULT_LAMBDA).evaluate(&p).unwrap();
    assert_eq!(out.deadlocks, 1);
}

#[test]
fn lambda_scales_the_deadlock_penalty() {
    let layout = cell(
        json!([{"id": "R1", "home": [500, 0], "reach": full_reach()},
               {"id": "R2", "home": [1000, 0], "reach": full_reach(), "descend_time": 1}]),
        json!([{"id": "W2", "start": [600, 0], "end": [600, 0]}]),
        [0.0; 4],
    );
    let p = plan(&layout, json!({"R2": ["W2"]}));
    assert_eq!(Simulator::new(&layout, 0.0).evaluate(&p).unwrap().objective, 5.0);
    assert_eq!(Simulator::new(&layout, 10.0).evaluate(&p).unwrap().objective, 25.0);
}

#[test]
fn a_perturbed_trace_has_the_summary_of_the_perturbed_evaluation() {
    // The naive trans-panel plan under ±30 % drift: waits and deadlocks move,
    // and the trace's summary and motions must follow the same simulation.
    let dir = env!("CARGO_MANIFEST_DIR");
    let read = |n: &str| std::fs::read_to_string(format!("{dir}/examples/{n}")).unwrap();
    let layout = Layout::from_json_str(&read("trans-panel.json")).unwrap();
    let plan = Plan::from_json_str(&layout, &read("trans-panel.plan.json")).unwrap();
    let mut sim = Simulator::new(&layout, DEFAULT_LAMBDA);
    let nominal = sim.trace(&plan).unwrap();
    let factor = |r: RobotIndex, m: &Motion| {
        1.0 + 0.3 * (((r * 7 + m.kind.cycle_index() as usize * 3 + m.weld as usize) % 11) as f64 / 5.0 - 1.0)
    };
    let evaluated = sim.evaluate_perturbed(&plan, &mut |r, m| factor(r, m)).unwrap();
    let summary = sim.summary();
    let trace = sim.trace_perturbed(&plan, &mut |r, m| factor(r, m)).unwrap();
    assert_eq!(trace.summary, summary);
    assert_eq!(trace.summary.makespan, evaluated.makespan);
    assert_eq!(trace.summary.deadlocks as usize, trace.deadlocks.len());
    assert_ne!(trace.summary.makespan, nominal.summary.makespan);
    let last = trace.motions.iter().map(|m| m.end).fold(0.0, f64::max);
    assert_eq!(last, trace.summary.makespan);
    assert!(matches!(
        sim.trace_perturbed(&plan, &mut |_, _| f64::NAN),
        Err(SimulationError::BadFactor(f)) if f.is_nan()
    ));
}

#[test]
fn a_static_first_motion_next_to_an_interfering_home_is_still_checked() {
    // R1's home (100,500) is 150 mm from R2's home (250,500): with δ = 100 mm
    // their standing regions overlap by 50 mm. R1's spot weld W1 starts at its
    // home, so its first motion is the descend there (no approach), a static
    // motion: R1 holds no region checked against R2's, so the descend is
    // checked, finds R2 parked at home and is a deadlock. The override leaves
    // R1 unclean, so its sense and ascend are checked too: three deadlocks.
    // A simulator that started every robot clean would skip every check.
    let layout = cell(
        json!([{"id": "R1", "home": [100, 500], "reach": full_reach()},
               {"id": "R2", "home": [250, 500], "reach": full_reach()}]),
        json!([{"id": "W1", "start": [100, 500], "end": [100, 500]}]),
        [1.0, 1.0, 1.0, 0.0],
    );
    let p = plan(&layout, json!({"R1": ["W1"]}));
    let mut sim = Simulator::new(&layout, DEFAULT_LAMBDA);
    let trace = sim.trace(&p).unwrap();
    assert_eq!(trace.motions[0].kind, MotionKind::Descend);
    assert_eq!(trace.motions.len(), 3);
    assert!(trace.motions.iter().all(|m| m.deadlock));
    assert_eq!(trace.summary.deadlocks, 3);
    let reference = SimulatorOptions { check_static_motions: true, ..SimulatorOptions::default() };
    assert_eq!(trace, Simulator::with_options(&layout, DEFAULT_LAMBDA, reference).trace(&p).unwrap());
}

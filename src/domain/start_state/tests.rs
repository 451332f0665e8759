use serde_json::json;

use super::*;
use crate::domain::examples::example;
use crate::domain::geometry::Vec2;
use crate::domain::layout::Layout;
use crate::domain::motion::MotionKind;
use crate::domain::plan::Plan;
use crate::domain::simulator::{DEFAULT_LAMBDA, Simulator};

/// R1 at the left end of a 2 m row, R2 in the middle; δ = 100 mm.
fn row() -> Layout {
    Layout::from_value(&json!({
        "table": {"width": 2000, "height": 1000},
        "defaults": {"travel_speed": 100, "weld_speed": 10, "descend_time": 1, "sense_time": 1,
                     "ascend_time": 1, "service_time": 0},
        "interference": {"delta_along": 100, "delta_across": 100},
        "robots": [{"id": "R1", "home": [0, 500], "reach": {"min": [0, 0], "max": [2000, 1000]}},
                   {"id": "R2", "home": [1000, 500], "reach": {"min": [0, 0], "max": [2000, 1000]}}],
        "workpieces": [{"id": "P", "origin": [0, 0], "welds": [
            {"id": "W1", "start": [1800, 500], "end": [1800, 900], "robot": "R1"},
            {"id": "W2", "start": [1000, 100], "end": [1500, 100], "robot": "R2"}]}]
    }))
    .unwrap()
}

fn state(doc: serde_json::Value) -> StartState {
    StartState::from_value(&doc).unwrap()
}

fn paths(p: &crate::domain::validation::Problems) -> Vec<&str> {
    p.0.iter().map(|p| p.path.as_str()).collect()
}

#[test]
fn every_bad_state_gets_its_pointer() {
    let layout = row();
    let s = state(json!({"t0": 10, "done": ["W9", "W2", "W2"], "robots": [
        {"id": "R1", "position": [0, 500], "heading": [1, 0]},
        {"id": "R2", "position": [5000, 500], "heading": [1, 0]}]}));
    let err = s.residual(&layout).unwrap_err();
    assert_eq!(paths(&err), ["/done/0", "/done/2", "/robots/1/position"], "{err:?}");
    assert!(err.0[0].message.contains("unknown weld \"W9\""));
    assert!(err.0[1].message.contains("done twice (also /done/1)"));
    // A missing robot, an unknown one, a mistyped value.
    let s = state(json!({"t0": 0, "robots": [{"id": "R7", "position": [0, 500], "heading": [1, 0]}]}));
    let err = s.residual(&layout).unwrap_err();
    assert_eq!(paths(&err), ["/robots/0/id", "/robots", "/robots"]);
    let err = StartState::from_value(&json!({"t0": 0, "robots": [{"id": "R1", "position": [0, 500],
        "heading": [1, 0], "available_from": "soon"}]}))
    .unwrap_err();
    assert_eq!(paths(&err), ["/robots/0/available_from"]);
}

#[test]
fn a_robot_down_for_good_lists_every_weld_nobody_else_can_reach() {
    // trans-panel: most welds have one candidate; R5 down for good strands its own.
    let (layout, plan) = example("trans-panel.json", "trans-panel.best.plan.json");
    let r5 = layout.robot_index("R5").unwrap();
    let mut sim = Simulator::new(&layout, DEFAULT_LAMBDA);
    let s = sim.state_at(&plan, 1200.0, &[(r5, Availability::Never, WhenDown::InPlace)]).unwrap();
    let err = s.residual(&layout).unwrap_err();
    let done: std::collections::HashSet<&str> = s.done.iter().map(String::as_str).collect();
    let stranded: Vec<&str> = layout
        .welds
        .iter()
        .filter(|w| w.candidates() == [r5] && !done.contains(w.id.as_str()))
        .map(|w| w.id.as_str())
        .collect();
    assert!(stranded.len() > 1);
    assert_eq!(err.0.len(), stranded.len(), "{err:?}");
    for (p, id) in err.0.iter().zip(&stranded) {
        assert_eq!(p.path, format!("/robots/{r5}/available_from"));
        assert!(p.message.contains(&format!("weld {id:?}")), "{p:?}");
    }
}

#[test]
fn a_block_by_a_robot_down_in_place_is_a_deadlock_and_an_absent_one_blocks_nothing() {
    let layout = row();
    // R2 stands down in the middle of R1's way to W1 until t = 100 s.
    let doc = |how: &str| {
        json!({"t0": 0, "robots": [
            {"id": "R1", "position": [0, 500], "heading": [1, 0]},
            {"id": "R2", "position": [1000, 500], "heading": [1, 0], "available_from": 100, "when_down": how}]})
    };
    let plan = |r: &Residual| Plan::from_value(&r.layout, &json!({"sequences": {"R1": ["W1"], "R2": ["W2"]}})).unwrap();
    let in_place = state(doc("in_place")).residual(&layout).unwrap();
    let absent = state(doc("absent")).residual(&layout).unwrap();
    let blocked = Simulator::new(&in_place.layout, DEFAULT_LAMBDA).trace_from_start(&plan(&in_place)).unwrap();
    let free = Simulator::new(&absent.layout, DEFAULT_LAMBDA).trace_from_start(&plan(&absent)).unwrap();
    assert_eq!(blocked.summary.deadlocks, 1);
    assert_eq!(blocked.deadlocks[0].involved, ["R2"]);
    assert_eq!(free.summary.deadlocks, 0);
    // Either way R2 starts its approach at 100 s, not before.
    for t in [&blocked, &free] {
        let first = t.motions.iter().find(|m| m.robot == "R2").unwrap();
        assert_eq!(first.start, 100.0);
    }
}

#[test]
fn a_robot_down_before_its_weld_motion_ended_welds_it_again() {
    let layout = row();
    let plan = Plan::from_value(&layout, &json!({"sequences": {"R1": ["W1"], "R2": ["W2"]}})).unwrap();
    let mut sim = Simulator::new(&layout, DEFAULT_LAMBDA);
    let trace = sim.trace(&plan).unwrap();
    let weld = trace.motions.iter().find(|m| m.kind == MotionKind::Weld && m.robot == "R2").unwrap().clone();
    let mid = 0.5 * (weld.start + weld.end);
    let s = sim.state_at(&plan, mid, &[(1, Availability::Until(mid + 50.0), WhenDown::InPlace)]).unwrap();
    assert!(!s.done.contains(&"W2".to_string()), "{:?}", s.done);
    assert!(s.robots[1].in_progress.is_none());
    assert_eq!(s.robots[1].position, Vec2::new(1250.0, 100.0));
    // Welded again from where it stopped, once it is back.
    let residual = s.residual(&layout).unwrap();
    let rest = residual.project(&layout, &plan);
    assert_eq!(rest.sequences[1].len(), 1);
    let again = Simulator::new(&residual.layout, DEFAULT_LAMBDA).trace_from_start(&rest).unwrap();
    let kinds: Vec<_> = again.motions.iter().filter(|m| m.robot == "R2").map(|m| m.kind).collect();
    assert_eq!(kinds[..4], [MotionKind::Approach, MotionKind::Descend, MotionKind::Sense, MotionKind::Weld]);
    let first = again.motions.iter().find(|m| m.robot == "R2").unwrap();
    assert_eq!(first.start, mid + 50.0);
    assert_eq!(first.from, Vec2::new(1250.0, 100.0));
    // Listing it as done anyway, with its weld motion under way, is an error at its pointer.
    let mut wrong = s.clone();
    wrong.robots[1].in_progress = Some(InProgress {
        kind: MotionKind::Weld,
        weld: Some("W2".into()),
        from: weld.from,
        to: weld.to,
        start: weld.start,
        end: weld.end,
    });
    wrong.done.push("W2".into());
    let err = wrong.residual(&layout).unwrap_err();
    assert_eq!(paths(&err), [format!("/done/{}", wrong.done.len() - 1).as_str()]);
}

#[test]
fn a_robot_down_after_its_weld_ended_finishes_the_cycle_when_back_and_the_weld_is_done() {
    let layout = row();
    let plan = Plan::from_value(&layout, &json!({"sequences": {"R1": ["W1"], "R2": ["W2"]}})).unwrap();
    let mut sim = Simulator::new(&layout, DEFAULT_LAMBDA);
    let trace = sim.trace(&plan).unwrap();
    let ascend = trace.motions.iter().find(|m| m.kind == MotionKind::Ascend && m.robot == "R2").unwrap().clone();
    let at = 0.5 * (ascend.start + ascend.end);
    let s = sim.state_at(&plan, at, &[(1, Availability::Until(at + 20.0), WhenDown::InPlace)]).unwrap();
    assert!(s.done.contains(&"W2".to_string()));
    let residual = s.residual(&layout).unwrap();
    let rest = residual.project(&layout, &plan);
    let again = Simulator::new(&residual.layout, DEFAULT_LAMBDA).trace_from_start(&rest).unwrap();
    let r2: Vec<_> = again.motions.iter().filter(|m| m.robot == "R2").collect();
    // The rest of the ascend (half of it), and nothing else.
    assert_eq!(r2.len(), 1);
    assert_eq!(r2[0].kind, MotionKind::Ascend);
    assert_eq!(r2[0].weld.as_deref(), Some("W2"));
    assert!((r2[0].start - (at + 20.0)).abs() < 1e-12 && (r2[0].end - r2[0].start - 0.5).abs() < 1e-9);
}

/// A later weld's `not_before` holds back its approach too, not only a
/// robot's first one: the loop reads it when the motion before ends.
#[test]
fn not_before_holds_back_a_later_approach() {
    let mut doc = row().document().clone();
    doc["workpieces"][0]["welds"]
        .as_array_mut()
        .unwrap()
        .push(json!({"id": "W3", "start": [1000, 900], "end": [1400, 900], "robot": "R2"}));
    let layout = Layout::from_value(&doc).unwrap();
    let s = state(json!({"t0": 5, "robots": [
        {"id": "R1", "position": [0, 500], "heading": [1, 0]},
        {"id": "R2", "position": [1000, 500], "heading": [1, 0]}], "not_before": {"W3": 200}}));
    let residual = s.residual(&layout).unwrap();
    let plan = Plan::from_value(&residual.layout, &json!({"sequences": {"R1": ["W1"], "R2": ["W2", "W3"]}})).unwrap();
    let trace = Simulator::new(&residual.layout, DEFAULT_LAMBDA).trace_from_start(&plan).unwrap();
    let approach = |w: &str| {
        trace.motions.iter().find(|m| m.weld.as_deref() == Some(w) && m.kind == MotionKind::Approach).unwrap()
    };
    assert_eq!(approach("W2").start, 5.0);
    assert!(approach("W2").end < 100.0);
    assert_eq!(approach("W3").start, 200.0);
}

#[test]
fn not_before_holds_back_the_approach() {
    let layout = row();
    let s = state(json!({"t0": 5, "robots": [
        {"id": "R1", "position": [0, 500], "heading": [1, 0]},
        {"id": "R2", "position": [1000, 500], "heading": [1, 0]}], "not_before": {"W2": 40}}));
    let residual = s.residual(&layout).unwrap();
    let plan = Plan::from_value(&residual.layout, &json!({"sequences": {"R1": ["W1"], "R2": ["W2"]}})).unwrap();
    let trace = Simulator::new(&residual.layout, DEFAULT_LAMBDA).trace_from_start(&plan).unwrap();
    let first = |r: &str| trace.motions.iter().find(|m| m.robot == r).unwrap().start;
    assert_eq!(first("R2"), 40.0);
    let free = state(json!({"t0": 5, "robots": [
        {"id": "R1", "position": [0, 500], "heading": [1, 0]},
        {"id": "R2", "position": [1000, 500], "heading": [1, 0]}]}))
    .residual(&layout)
    .unwrap();
    let trace = Simulator::new(&free.layout, DEFAULT_LAMBDA).trace_from_start(&plan).unwrap();
    assert_eq!(trace.motions.iter().find(|m| m.robot == "R2").unwrap().start, 5.0);
    let bad = state(json!({"t0": 5, "robots": [
        {"id": "R1", "position": [0, 500], "heading": [1, 0]},
        {"id": "R2", "position": [1000, 500], "heading": [1, 0]}], "not_before": {"W7": 40}}));
    assert_eq!(paths(&bad.residual(&layout).unwrap_err()), ["/not_before/W7"]);
}

#[test]
fn the_continuation_gives_a_robot_down_for_good_its_welds_by_cheapest_insertion() {
    let mut doc = row().document().clone();
    doc["workpieces"][0]["welds"][1].as_object_mut().unwrap().remove("robot");
    let layout = Layout::from_value(&doc).unwrap();
    let plan = Plan::from_value(&layout, &json!({"sequences": {"R1": ["W1"], "R2": ["W2"]}})).unwrap();
    let s = state(json!({"t0": 0, "robots": [
        {"id": "R1", "position": [0, 500], "heading": [1, 0]},
        {"id": "R2", "position": [1000, 500], "heading": [1, 0], "available_from": "never", "when_down": "absent"}]}));
    let residual = s.residual(&layout).unwrap();
    let cont = continuation_plan(&residual, &residual.project(&layout, &plan));
    cont.validate(&residual.layout).unwrap();
    // W2 lies on R1's way to W1: cheapest before it.
    assert_eq!(cont.sequences, [vec![1, 0], vec![]]);
    let out = Simulator::new(&residual.layout, DEFAULT_LAMBDA).evaluate(&cont).unwrap();
    let lb = lower_bound_from_t0(&residual);
    assert!(lb > 0.0 && lb <= out.makespan + 1e-9, "{lb} vs {}", out.makespan);
    // R2 can weld nothing in the residual layout.
    assert!(residual.layout.welds.iter().all(|w| !w.candidates().contains(&1)));
}

#[test]
fn availability_is_null_a_time_or_never_and_the_down_flag_parses_both_forms() {
    for (text, want) in
        [("null", Availability::Available), ("1800", Availability::Until(1800.0)), ("\"never\"", Availability::Never)]
    {
        let a: Availability = serde_json::from_str(text).unwrap();
        assert_eq!(a, want);
        assert_eq!(serde_json::to_string(&a).unwrap().replace(".0", ""), text);
    }
    assert_eq!(Availability::parse_down("R3"), Ok(("R3".into(), Availability::Never)));
    assert_eq!(Availability::parse_down("R3:1800"), Ok(("R3".into(), Availability::Until(1800.0))));
    assert!(Availability::parse_down("R3:soon").is_err());
}

/// A motion under way must end where its weld's cycle (or a return home)
/// ends: the rest of the cycle starts there. Any other end is an error at
/// its pointer, and the state exported mid-motion resolves as it is.
#[test]
fn a_motion_under_way_must_end_where_its_cycle_does() {
    let mut doc = row().document().clone();
    doc["robots"][1]["return_home"] = json!(true);
    let layout = Layout::from_value(&doc).unwrap();
    let plan = Plan::from_value(&layout, &json!({"sequences": {"R1": ["W1"], "R2": ["W2"]}})).unwrap();
    let mut sim = Simulator::new(&layout, DEFAULT_LAMBDA);
    let trace = sim.trace(&plan).unwrap();
    let r2 = |kind| trace.motions.iter().find(|m| m.robot == "R2" && m.kind == kind).unwrap().clone();
    for kind in [MotionKind::Approach, MotionKind::Weld, MotionKind::Return] {
        let m = r2(kind);
        let at = 0.5 * (m.start + m.end);
        let s = sim.state_at(&plan, at, &[]).unwrap();
        let ip = s.robots[1].in_progress.clone().unwrap();
        assert_eq!(ip.kind, kind);
        s.residual(&layout).unwrap();
        // Off by 1 µm: still its target.
        let mut near = s.clone();
        near.robots[1].in_progress.as_mut().unwrap().to.x += 1e-3 * 0.999;
        near.residual(&layout).unwrap();
        // Off by 5 mm, or at the other weld's start.
        for to in [Vec2::new(ip.to.x + 5.0, ip.to.y), Vec2::new(1800.0, 500.0)] {
            let mut wrong = s.clone();
            wrong.robots[1].in_progress.as_mut().unwrap().to = to;
            let err = wrong.residual(&layout).unwrap_err();
            assert_eq!(paths(&err), ["/robots/1/in_progress/to"], "{kind:?} to {to:?}: {err:?}");
            let what = if kind == MotionKind::Return {
                "return home".to_string()
            } else {
                format!("{} motion of weld \"W2\"", kind.as_str())
            };
            assert!(err.0[0].message.contains(&what), "{}", err.0[0].message);
        }
    }
}

/// A state is taken from a nominal run of the full layout: from a residual
/// layout (itself made from a state) the simulator refuses, and so it does a
/// time that is no time; the layout it refused keeps working.
#[test]
fn a_state_is_not_taken_from_a_state_or_at_no_time() {
    use crate::domain::simulator::StateError;
    let (layout, plan) = example("trans-panel.json", "trans-panel.plan.json");
    let mut sim = Simulator::new(&layout, DEFAULT_LAMBDA);
    for at in [f64::NAN, -1.0, f64::INFINITY] {
        assert!(matches!(sim.state_at(&plan, at, &[]), Err(StateError::BadTime(_))), "{at}");
    }
    let residual = sim.state_at(&plan, 1200.0, &[]).unwrap().residual(&layout).unwrap();
    let rest = residual.project(&layout, &plan);
    let mut from_state = Simulator::new(&residual.layout, DEFAULT_LAMBDA);
    let err = from_state.state_at(&rest, 100.0, &[]).unwrap_err();
    assert_eq!(err, StateError::FromState);
    assert!(err.to_string().contains("not from another state"), "{err}");
    assert!(from_state.evaluate(&rest).unwrap().makespan > 1200.0);
}

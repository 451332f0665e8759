//! The native JSON trace: the simulator's trace plus everything a viewer
//! needs to draw the cell and judge the schedule.

use serde::{Deserialize, Serialize};

use super::analysis::{Execution, TraceAnalysis};
use super::interlocks::{TraceInterlock, trace_interlocks};
use crate::domain::boundary::{BoundaryRegion, Occupancy, boundary_regions, occupancy};
use crate::domain::geometry::Vec2;
use crate::domain::interlock::{DependencyGraph, Executor};
use crate::domain::layout::{Layout, Weld};
use crate::domain::plan::Plan;
use crate::domain::start_state::{Availability, Start, WhenDown};
use crate::domain::trace::Trace;

/// Identifies the format in the file.
pub const FORMAT: &str = "weldpath-trace";
/// The format's version. 2 added the analysis (`events`, `gaps`,
/// `overlaps`, `slack`, `robots`), each weld's `candidates`, the
/// `execution` and the `interlocks`.
pub const VERSION: u32 = 2;

/// The table's extent.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[cfg_attr(feature = "openapi", derive(utoipa::ToSchema))]
pub struct TableView {
    /// Extent along x, mm.
    #[serde(serialize_with = "crate::domain::finite::number")]
    pub width: f64,
    /// Extent along y, mm.
    #[serde(serialize_with = "crate::domain::finite::number")]
    pub height: f64,
}

/// A robot as drawn.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[cfg_attr(feature = "openapi", derive(utoipa::ToSchema))]
pub struct RobotView {
    /// Id.
    pub id: String,
    /// Home position.
    #[cfg_attr(feature = "openapi", schema(value_type = [f64; 2]))]
    pub home: Vec2,
    /// Reach rectangle, lower-left corner.
    #[cfg_attr(feature = "openapi", schema(value_type = [f64; 2]))]
    pub reach_min: Vec2,
    /// Reach rectangle, upper-right corner.
    #[cfg_attr(feature = "openapi", schema(value_type = [f64; 2]))]
    pub reach_max: Vec2,
    /// Service position, if any.
    #[cfg_attr(feature = "openapi", schema(value_type = Option<[f64; 2]>))]
    pub service_position: Option<Vec2>,
}

/// A workpiece as drawn.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[cfg_attr(feature = "openapi", derive(utoipa::ToSchema))]
pub struct WorkpieceView {
    /// Id.
    pub id: String,
    /// Placement origin.
    #[cfg_attr(feature = "openapi", schema(value_type = [f64; 2]))]
    pub origin: Vec2,
    /// Rotation, degrees counter-clockwise.
    #[serde(serialize_with = "crate::domain::finite::number")]
    pub rotation_deg: f64,
    /// Bounding box of its welds, lower-left corner.
    #[cfg_attr(feature = "openapi", schema(value_type = [f64; 2]))]
    pub min: Vec2,
    /// Bounding box of its welds, upper-right corner.
    #[cfg_attr(feature = "openapi", schema(value_type = [f64; 2]))]
    pub max: Vec2,
}

/// A weld line in world coordinates.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[cfg_attr(feature = "openapi", derive(utoipa::ToSchema))]
pub struct WeldView {
    /// Id.
    pub id: String,
    /// The workpiece's id.
    pub workpiece: String,
    /// World start.
    #[cfg_attr(feature = "openapi", schema(value_type = [f64; 2]))]
    pub start: Vec2,
    /// World end.
    #[cfg_attr(feature = "openapi", schema(value_type = [f64; 2]))]
    pub end: Vec2,
    /// Unit welding direction; (0, 0) for a spot weld.
    #[cfg_attr(feature = "openapi", schema(value_type = [f64; 2]))]
    pub direction: Vec2,
    /// Length, mm.
    #[serde(serialize_with = "crate::domain::finite::number")]
    pub length: f64,
    /// The robot the plan gives it to.
    pub robot: Option<String>,
    /// Every robot that may do it (it lies in their reach and is not pinned
    /// elsewhere); more than one for a shared weld in a boundary band.
    pub candidates: Vec<String>,
}

/// The cell as drawn.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[cfg_attr(feature = "openapi", derive(utoipa::ToSchema))]
pub struct CellView {
    /// The layout's name.
    pub name: Option<String>,
    /// The table.
    pub table: TableView,
    /// δ1, mm.
    #[serde(serialize_with = "crate::domain::finite::number")]
    pub delta_along: f64,
    /// δ2, mm.
    #[serde(serialize_with = "crate::domain::finite::number")]
    pub delta_across: f64,
    /// Robots in layout order.
    pub robots: Vec<RobotView>,
    /// Workpieces in layout order.
    pub workpieces: Vec<WorkpieceView>,
    /// Weld lines in layout order.
    pub welds: Vec<WeldView>,
}

/// A robot's availability at a re-planned trace's `t0`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[cfg_attr(feature = "openapi", derive(utoipa::ToSchema))]
pub struct RobotAvailability {
    /// The robot's id.
    pub id: String,
    /// Its torch position at `t0`, mm: where it stands until its first motion.
    #[cfg_attr(feature = "openapi", schema(value_type = [f64; 2]))]
    pub position: Vec2,
    /// null: available at `t0`; a time: down until then, s; `"never"`: down for good.
    #[cfg_attr(feature = "openapi", schema(value_type = Option<serde_json::Value>, required = true))]
    pub available_from: Availability,
    /// Where it is while down: `in_place` (it stands and blocks) or `absent` (lifted out of the way).
    pub when_down: WhenDown,
}

/// Where the playback of a re-planned trace starts: its start state's
/// time, the welds done by then and which robots are down.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[cfg_attr(feature = "openapi", derive(utoipa::ToSchema))]
pub struct TraceStart {
    /// The start state's time, s: the trace's motions start at or after it.
    #[serde(serialize_with = "crate::domain::finite::number")]
    pub t0: f64,
    /// The welds done at `t0`, in layout order, drawn done (not in `cell.welds`,
    /// which lists the remaining ones); `robot` is null, `candidates` lists the robots that reach it.
    pub done: Vec<WeldView>,
    /// Every robot's availability, in layout order.
    pub robots: Vec<RobotAvailability>,
}

/// The native JSON trace.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[cfg_attr(feature = "openapi", derive(utoipa::ToSchema))]
#[cfg_attr(feature = "openapi", schema(as = TraceFile))]
pub struct ViewerTrace {
    /// Always `weldpath-trace` ([`FORMAT`]).
    pub format: String,
    /// Always 2 ([`VERSION`]).
    pub version: u32,
    /// The cell.
    pub cell: CellView,
    /// Boundary regions.
    pub boundary_regions: Vec<BoundaryRegion>,
    /// Occupancy intervals per region and robot.
    pub occupancy: Vec<Occupancy>,
    /// How the robots were run: free (the simulator) or interlocked.
    pub execution: Execution,
    /// The plan's interlocks in this execution's times, by waiting robot and
    /// step: for a nominal trace its program's (none when the plan deadlocks
    /// nominally), for an interlocked execution the executed ones, none for
    /// a free-running execution under drift.
    pub interlocks: Vec<TraceInterlock>,
    /// For a trace of a re-plan from a start state: where it starts.
    /// Absent for a trace from t = 0.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub start: Option<TraceStart>,
    /// Events, region gaps and overlaps, slack, per-robot figures.
    #[serde(flatten)]
    pub analysis: TraceAnalysis,
    /// The simulator's trace: summary, motions and deadlocks.
    #[serde(flatten)]
    pub trace: Trace,
}

impl WeldView {
    /// Weld `w` of `layout` (or, for a done weld, of the full layout its residual was made from) as drawn.
    fn new(layout: &Layout, w: &Weld, robot: Option<String>) -> WeldView {
        let length = w.length();
        let direction = if length > 0.0 { w.end.minus(w.start).scale(1.0 / length) } else { Vec2::default() };
        WeldView {
            id: w.id.clone(),
            workpiece: layout.workpieces[w.workpiece].id.clone(),
            start: w.start,
            end: w.end,
            direction,
            length,
            robot,
            candidates: w.candidates().iter().map(|&r| layout.robots[r].id.clone()).collect(),
        }
    }
}

impl TraceStart {
    /// The start of a residual `layout`'s trace, from the state it carries.
    pub fn new(layout: &Layout, start: &Start) -> TraceStart {
        let robots = (0..layout.robots.len())
            .map(|r| RobotAvailability {
                id: layout.robots[r].id.clone(),
                position: start.position_at_t0(r),
                available_from: start.availability(r),
                when_down: start.when_down(r),
            })
            .collect();
        let done = start.done().iter().map(|w| WeldView::new(layout, w, None)).collect();
        TraceStart { t0: start.t0(), done, robots }
    }
}

impl CellView {
    /// The cell of `layout`, with welds labelled by the robot `plan` gives them to.
    pub fn new(layout: &Layout, plan: &Plan) -> CellView {
        let robots = layout
            .robots
            .iter()
            .map(|r| RobotView {
                id: r.id.clone(),
                home: r.home,
                reach_min: r.reach.min,
                reach_max: r.reach.max,
                service_position: r.service_position,
            })
            .collect();
        let workpieces = layout
            .workpieces
            .iter()
            .map(|wp| {
                let mut min = Vec2::new(f64::INFINITY, f64::INFINITY);
                let mut max = Vec2::new(f64::NEG_INFINITY, f64::NEG_INFINITY);
                for w in &layout.welds[wp.welds.clone()] {
                    for p in [w.start, w.end] {
                        min = Vec2::new(min.x.min(p.x), min.y.min(p.y));
                        max = Vec2::new(max.x.max(p.x), max.y.max(p.y));
                    }
                }
                if wp.welds.is_empty() {
                    (min, max) = (wp.origin, wp.origin);
                }
                WorkpieceView { id: wp.id.clone(), origin: wp.origin, rotation_deg: wp.rotation_deg, min, max }
            })
            .collect();
        let welds = layout
            .welds
            .iter()
            .enumerate()
            .map(|(i, w)| WeldView::new(layout, w, plan.robot_of(i).map(|r| layout.robots[r].id.clone())))
            .collect();
        CellView {
            name: layout.name.clone(),
            table: TableView { width: layout.table.width, height: layout.table.height },
            delta_along: layout.interference.delta_along,
            delta_across: layout.interference.delta_across,
            robots,
            workpieces,
            welds,
        }
    }
}

impl ViewerTrace {
    /// The full trace of `plan` on `layout`, from its nominal simulator
    /// trace, with the interlocks of its program when it has one.
    pub fn new(layout: &Layout, plan: &Plan, trace: Trace) -> ViewerTrace {
        let interlocks = if trace.summary.deadlocks > 0 { Vec::new() } else { nominal_interlocks(layout, plan) };
        ViewerTrace::of_execution(layout, plan, trace, Execution::Free, interlocks)
    }

    /// The full trace of one execution of `plan` on `layout`, with the interlocks in its times.
    pub fn of_execution(
        layout: &Layout,
        plan: &Plan,
        trace: Trace,
        execution: Execution,
        interlocks: Vec<TraceInterlock>,
    ) -> ViewerTrace {
        let regions = boundary_regions(layout);
        let occupancy = occupancy(layout, &regions, &trace);
        let analysis = TraceAnalysis::new(layout, &regions, &occupancy, &trace, execution);
        ViewerTrace {
            format: FORMAT.to_string(),
            version: VERSION,
            cell: CellView::new(layout, plan),
            boundary_regions: regions,
            occupancy,
            execution,
            interlocks,
            start: layout.start.as_deref().map(|s| TraceStart::new(layout, s)),
            analysis,
            trace,
        }
    }
}

/// The interlocks of `plan`'s program at nominal durations, whose replay
/// gives the simulator's start times; none when the plan has no program.
fn nominal_interlocks(layout: &Layout, plan: &Plan) -> Vec<TraceInterlock> {
    let Ok(graph) = DependencyGraph::for_plan(layout, plan) else { return Vec::new() };
    let mut executor = Executor::new();
    match executor.run(&graph, &mut |_, _| 1.0) {
        Ok(out) if !out.stuck => trace_interlocks(layout, &graph, executor.runs()),
        _ => Vec::new(),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::domain::examples::example;
    use crate::domain::simulator::{DEFAULT_LAMBDA, Simulator};
    use serde_json::Value;

    #[test]
    fn a_replanned_trace_starts_at_t0_with_the_done_welds_and_the_down_robots() {
        let (layout, plan) = example("trans-panel.json", "trans-panel.best.plan.json");
        let r5 = layout.robot_index("R5").unwrap();
        let mut sim = Simulator::new(&layout, DEFAULT_LAMBDA);
        let state = sim.state_at(&plan, 1200.0, &[(r5, Availability::Until(1800.0), WhenDown::Absent)]).unwrap();
        let residual = state.residual(&layout).unwrap();
        let rest = residual.project(&layout, &plan);
        let trace = Simulator::new(&residual.layout, DEFAULT_LAMBDA).trace(&rest).unwrap();
        let t = ViewerTrace::new(&residual.layout, &rest, trace);
        let start = t.start.as_ref().expect("a re-planned trace has its start");
        assert_eq!(start.t0, 1200.0);
        // The done welds are the state's, with the full layout's geometry, and not among the remaining ones.
        let done: Vec<&str> = start.done.iter().map(|w| w.id.as_str()).collect();
        let mut listed: Vec<&str> = state.done.iter().map(String::as_str).collect();
        listed.sort_by_key(|id| layout.welds.iter().position(|w| w.id == *id));
        assert_eq!(done, listed);
        assert!(!done.is_empty() && done.len() + t.cell.welds.len() == layout.welds.len());
        for v in &start.done {
            let w = layout.welds.iter().find(|w| w.id == v.id).unwrap();
            assert_eq!((v.start, v.end, &v.workpiece), (w.start, w.end, &layout.workpieces[w.workpiece].id));
            assert!(v.robot.is_none() && !v.candidates.is_empty());
            assert!(t.cell.welds.iter().all(|c| c.id != v.id));
        }
        // R5 is down until 1 800 s and absent; the others are available.
        assert_eq!(start.robots.len(), layout.robots.len());
        for (r, a) in start.robots.iter().enumerate() {
            assert_eq!(a.id, layout.robots[r].id);
            let expected = if r == r5 { Availability::Until(1800.0) } else { Availability::Available };
            assert_eq!(a.available_from, expected, "{}", a.id);
        }
        assert_eq!(start.robots[r5].when_down, WhenDown::Absent);
        let r5_at = state.robots.iter().find(|a| a.id == "R5").unwrap().position;
        assert_eq!(start.robots[r5].position, r5_at);
        // A robot moving at t0 stands where its motion has got to, on its first motion's path.
        for (r, a) in start.robots.iter().enumerate() {
            if let Some(first) = t.trace.motions.iter().find(|m| m.robot_index == r) {
                assert!(a.position.minus(first.from).length() < 1e-6 || first.start > 1200.0, "{}", a.id);
            }
        }
        assert!(t.trace.motions.iter().all(|m| m.start >= 1200.0 - 1e-9));
        // As JSON: `available_from` as in the state document; round-trips.
        let text = serde_json::to_string(&t).unwrap();
        let v: Value = serde_json::from_str(&text).unwrap();
        assert_eq!(v["start"]["robots"][r5]["available_from"], 1800.0);
        assert_eq!(v["start"]["robots"][r5]["when_down"], "absent");
        assert_eq!(v["start"]["robots"][0]["available_from"], Value::Null);
        let back: ViewerTrace = serde_json::from_str(&text).unwrap();
        assert_eq!(back.start, t.start);
        assert_eq!(serde_json::to_string(&back).unwrap(), text);
    }

    #[test]
    fn a_trace_from_zero_has_no_start_and_a_robot_down_for_good_says_never() {
        let (layout, plan) = example("trans-panel.json", "trans-panel.plan.json");
        let trace = Simulator::new(&layout, DEFAULT_LAMBDA).trace(&plan).unwrap();
        let t = ViewerTrace::new(&layout, &plan, trace);
        assert!(t.start.is_none());
        assert!(serde_json::to_value(&t).unwrap().get("start").is_none());

        let (layout, plan) = example("trans-panel.json", "trans-panel.best.plan.json");
        let mut sim = Simulator::new(&layout, DEFAULT_LAMBDA);
        // R2 has finished its welds by 3 270 s (its last return ends at 3 265 s).
        let r = layout.robot_index("R2").unwrap();
        let state = sim.state_at(&plan, 3270.0, &[(r, Availability::Never, WhenDown::InPlace)]).unwrap();
        let residual = state.residual(&layout).unwrap();
        let rest = crate::domain::start_state::replan_warm_start(&residual, &residual.project(&layout, &plan)).unwrap();
        let trace = Simulator::new(&residual.layout, DEFAULT_LAMBDA).trace(&rest).unwrap();
        let t = ViewerTrace::new(&residual.layout, &rest, trace);
        let v = serde_json::to_value(&t).unwrap();
        assert_eq!(v["start"]["robots"][r]["available_from"], "never");
        assert_eq!(v["start"]["robots"][r]["when_down"], "in_place");
    }
}

//! The native JSON trace: the simulator's trace plus everything a viewer
//! needs to draw the cell and judge the schedule.

use serde::{Deserialize, Serialize};

use super::analysis::{Execution, TraceAnalysis};
use super::interlocks::{TraceInterlock, trace_interlocks};
use crate::domain::boundary::{BoundaryRegion, Occupancy, boundary_regions, occupancy};
use crate::domain::geometry::Vec2;
use crate::domain::interlock::{DependencyGraph, Executor};
use crate::domain::layout::Layout;
use crate::domain::plan::Plan;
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
    /// Events, region gaps and overlaps, slack, per-robot figures.
    #[serde(flatten)]
    pub analysis: TraceAnalysis,
    /// The simulator's trace: summary, motions and deadlocks.
    #[serde(flatten)]
    pub trace: Trace,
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
            .map(|(i, w)| {
                let length = w.length();
                let direction = if length > 0.0 { w.end.minus(w.start).scale(1.0 / length) } else { Vec2::default() };
                WeldView {
                    id: w.id.clone(),
                    workpiece: layout.workpieces[w.workpiece].id.clone(),
                    start: w.start,
                    end: w.end,
                    direction,
                    length,
                    robot: plan.robot_of(i).map(|r| layout.robots[r].id.clone()),
                    candidates: w.candidates().iter().map(|&r| layout.robots[r].id.clone()).collect(),
                }
            })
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

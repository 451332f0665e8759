//! The controller program: a versioned JSON document of every robot's steps
//! and the interlocks each step waits for, and a CSV with one row per
//! interlock for people.
//!
//! Format `weldpath-interlocks`, version 1:
//! - `layout`: the layout's name or null; `nominal_makespan`: the nominal
//!   simulation's makespan, s; `dependencies`: the number of `wait_for`
//!   entries; `dependencies_before_reduction`: the same before the exact
//!   transitive reduction (after the per-robot maximum).
//! - `robots`: every robot in layout order, `{id, steps}`. `steps` lists
//!   every step in order, `step` being its 0-based index: the trace's
//!   motions without the zero-duration ones. A robot without welds has none.
//! - A step: `kind` (approach, descend, sense, weld, ascend, retreat, service
//!   or return), `weld` (null on return), `from`, `to` (mm), `duration` and
//!   `nominal_start` (s, the simulator's), and `wait_for`: latches
//!   `{robot, step, progress}`, each holding once that robot has reached at
//!   least fraction `progress` of its step `step` (indexing that robot's
//!   list), or any later step. On a move, progress is the fraction of the
//!   path; a static step only ever gets 0 or 1. Progress is written at full
//!   precision (shortest round trip); rounding it down breaks safety.

use serde::{Deserialize, Serialize};

use crate::domain::export::csv::field;
use crate::domain::geometry::Vec2;
use crate::domain::layout::Layout;
use crate::domain::motion::MotionKind;

use super::executor::{Executor, StepRun, reached_at};
use super::graph::{DependencyGraph, InterlockError};
use crate::domain::plan::Plan;

/// The `format` of the document.
pub const FORMAT: &str = "weldpath-interlocks";
/// The `version` of the document.
pub const VERSION: u32 = 1;
/// The header of the CSV.
pub const CSV_HEADER: &str = "robot,step,kind,weld,waits_for_robot,waits_for_step,progress,nominal_wait";

/// The controller program of one plan.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[cfg_attr(feature = "openapi", derive(utoipa::ToSchema))]
pub struct Interlock {
    /// Always [`FORMAT`].
    pub format: String,
    /// Always [`VERSION`].
    pub version: u32,
    /// The layout's name, if it has one.
    pub layout: Option<String>,
    /// The nominal simulation's makespan, s.
    #[serde(serialize_with = "crate::domain::finite::number")]
    pub nominal_makespan: f64,
    /// The number of `wait_for` entries.
    pub dependencies: usize,
    /// The number before the transitive reduction, after the per-robot maximum.
    pub dependencies_before_reduction: usize,
    /// Every robot, in layout order.
    pub robots: Vec<RobotProgram>,
}

/// One robot's steps.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[cfg_attr(feature = "openapi", derive(utoipa::ToSchema))]
pub struct RobotProgram {
    /// The robot's id.
    pub id: String,
    /// Every step, in order.
    pub steps: Vec<ProgramStep>,
}

/// One step of a robot's program.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[cfg_attr(feature = "openapi", derive(utoipa::ToSchema))]
pub struct ProgramStep {
    /// The 0-based index in the robot's list.
    pub step: usize,
    /// The kind of motion: approach, descend, sense, weld, ascend, retreat, service or return.
    #[cfg_attr(feature = "openapi", schema(value_type = String))]
    pub kind: MotionKind,
    /// The weld's id; null for `return`.
    pub weld: Option<String>,
    /// Position at the start, mm.
    #[cfg_attr(feature = "openapi", schema(value_type = [f64; 2]))]
    pub from: Vec2,
    /// Position at the end, mm.
    #[cfg_attr(feature = "openapi", schema(value_type = [f64; 2]))]
    pub to: Vec2,
    /// Nominal duration, s.
    #[serde(serialize_with = "crate::domain::finite::number")]
    pub duration: f64,
    /// Start in the nominal simulation, s.
    #[serde(serialize_with = "crate::domain::finite::number")]
    pub nominal_start: f64,
    /// The latches that must hold before the step starts.
    pub wait_for: Vec<WaitFor>,
}

/// A latch: holds once `robot` has reached at least fraction `progress` of
/// its step `step`, or any later step.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[cfg_attr(feature = "openapi", derive(utoipa::ToSchema))]
pub struct WaitFor {
    /// The robot waited for.
    pub robot: String,
    /// The step of that robot, indexing its list.
    pub step: usize,
    /// The fraction of that step, in [0, 1].
    #[serde(serialize_with = "crate::domain::finite::number")]
    pub progress: f64,
}

/// The file format of a program.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum ProgramFormat {
    /// The versioned `weldpath-interlocks` document.
    #[default]
    Json,
    /// One row per interlock, for people.
    Csv,
}

impl ProgramFormat {
    /// The MIME type of the format.
    pub fn content_type(self) -> &'static str {
        match self {
            ProgramFormat::Json => "application/json",
            ProgramFormat::Csv => "text/csv; charset=utf-8",
        }
    }
}

impl std::str::FromStr for ProgramFormat {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, Self::Err> {
        match s {
            "json" => Ok(ProgramFormat::Json),
            "csv" => Ok(ProgramFormat::Csv),
            other => Err(format!("unknown program format {other:?}: expected json or csv")),
        }
    }
}

/// The program of `plan` on `layout` in `format`: builds the dependency
/// graph (a plan whose nominal simulation deadlocks is
/// [`InterlockError::Deadlock`], naming the first deadlock) and renders it.
pub fn render_program(layout: &Layout, plan: &Plan, format: ProgramFormat) -> Result<String, InterlockError> {
    let graph = DependencyGraph::for_plan(layout, plan)?;
    match format {
        ProgramFormat::Json => serde_json::to_string(&Interlock::new(layout, &graph))
            .map_err(|e| InterlockError::Inconsistent(format!("cannot serialise the program: {e}"))),
        ProgramFormat::Csv => {
            let mut executor = Executor::new();
            executor.run(&graph, &mut |_, _| 1.0)?;
            Ok(interlocks_csv(layout, &graph, executor.runs()))
        }
    }
}

impl Interlock {
    /// The program of `graph`, built for a plan on `layout`.
    pub fn new(layout: &Layout, graph: &DependencyGraph) -> Interlock {
        let robots = layout
            .robots
            .iter()
            .enumerate()
            .map(|(r, robot)| RobotProgram {
                id: robot.id.clone(),
                steps: graph.steps.robots[r]
                    .iter()
                    .enumerate()
                    .map(|(s, step)| ProgramStep {
                        step: s,
                        kind: step.motion.kind,
                        weld: step.motion.weld_index().map(|w| layout.welds[w].id.clone()),
                        from: step.motion.from,
                        to: step.motion.to,
                        duration: step.motion.duration,
                        nominal_start: graph.nominal[r][s].start,
                        wait_for: graph.wait_for[r][s]
                            .iter()
                            .map(|l| WaitFor {
                                robot: layout.robots[l.robot].id.clone(),
                                step: l.at.step,
                                progress: l.at.progress,
                            })
                            .collect(),
                    })
                    .collect(),
            })
            .collect();
        Interlock {
            format: FORMAT.to_string(),
            version: VERSION,
            layout: layout.name.clone(),
            nominal_makespan: graph.nominal_makespan,
            dependencies: graph.dependencies(),
            dependencies_before_reduction: graph.before_reduction,
            robots,
        }
    }
}

/// The CSV of `graph`'s interlocks: the header, then one row per
/// dependency, by robot in layout order and step. `nominal_wait` is max(0, the time the latch held − the time
/// the robot became free) in `replay`, the interlocked execution at nominal
/// durations. Progress is written at full precision.
pub fn interlocks_csv(layout: &Layout, graph: &DependencyGraph, replay: &[Vec<StepRun>]) -> String {
    let mut out = String::with_capacity(64 * (graph.dependencies() + 1));
    out.push_str(CSV_HEADER);
    out.push('\n');
    let all = graph.steps.robots.iter().enumerate().flat_map(|(r, steps)| (0..steps.len()).map(move |s| (r, s)));
    for (r, s) in all {
        let step = &graph.steps.robots[r][s].motion;
        let free = s.checked_sub(1).map_or(0.0, |p| replay[r][p].end);
        for l in &graph.wait_for[r][s] {
            let held = reached_at(&replay[l.robot][l.at.step], l.at.progress);
            let row = [
                field(&layout.robots[r].id),
                s.to_string(),
                step.kind.as_str().to_string(),
                field(step.weld_index().map_or("", |w| layout.welds[w].id.as_str())),
                field(&layout.robots[l.robot].id),
                l.at.step.to_string(),
                l.at.progress.to_string(),
                (held - free).max(0.0).to_string(),
            ];
            out.push_str(&row.join(","));
            out.push('\n');
        }
    }
    out
}

//! The interlocks of a trace, as the viewer draws them: for every `wait_for`
//! entry of the plan's program, the step that waits, the latch it waits for,
//! when that latch was released and when the step started, in the times of
//! the execution the trace shows.

use serde::{Deserialize, Serialize};

use crate::domain::interlock::program::WaitFor;
use crate::domain::interlock::{DependencyGraph, StepRun, executor::reached_at};
use crate::domain::layout::Layout;

/// One interlock of a trace: an arrow from the releasing step to the waiting one.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[cfg_attr(feature = "openapi", derive(utoipa::ToSchema))]
pub struct TraceInterlock {
    /// The waiting robot's id.
    pub robot: String,
    /// The waiting step: the index in that robot's motions of the trace.
    pub step: usize,
    /// The latch it waits for (its `step` indexes the named robot's motions).
    pub wait_for: WaitFor,
    /// When the latch held, s: the releasing robot reached `progress` of its step.
    #[serde(serialize_with = "crate::domain::finite::number")]
    pub released: f64,
    /// When the waiting step started, s.
    #[serde(serialize_with = "crate::domain::finite::number")]
    pub start: f64,
    /// This latch held the step back: it started when the latch held, after its robot was free.
    pub held: bool,
}

/// The interlocks of `graph` in the times of `runs`, an execution of it, by
/// waiting robot in layout order and step.
pub fn trace_interlocks(layout: &Layout, graph: &DependencyGraph, runs: &[Vec<StepRun>]) -> Vec<TraceInterlock> {
    let mut out = Vec::with_capacity(graph.dependencies());
    for (r, steps) in graph.wait_for.iter().enumerate() {
        for (s, latches) in steps.iter().enumerate() {
            let Some(run) = runs.get(r).and_then(|rs| rs.get(s)) else { continue };
            for (i, l) in latches.iter().enumerate() {
                let Some(release) = runs.get(l.robot).and_then(|rs| rs.get(l.at.step)) else { continue };
                out.push(TraceInterlock {
                    robot: layout.robots[r].id.clone(),
                    step: s,
                    wait_for: WaitFor {
                        robot: layout.robots[l.robot].id.clone(),
                        step: l.at.step,
                        progress: l.at.progress,
                    },
                    released: reached_at(release, l.at.progress),
                    start: run.start,
                    held: run.held_by == Some(i),
                });
            }
        }
    }
    out
}

//! What a trace tells a planner beyond the raw motions: every event (waits,
//! deadlocks) in time order, the region gaps and overlaps between robots,
//! the slack, and each robot's figures with the bottleneck marked. The
//! viewer shows these as they are; it recomputes none of them.

use serde::{Deserialize, Serialize};

use crate::domain::boundary::{BoundaryRegion, Interval, Occupancy};
use crate::domain::layout::Layout;
use crate::domain::robust::slack::{RegionGap, region_gaps, slack_of};
use crate::domain::trace::Trace;

/// Completions within this many seconds of the makespan are the makespan.
const BOTTLENECK_TOLERANCE: f64 = 1e-9;

/// What kind of event a planner looks for in a schedule.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
#[cfg_attr(feature = "openapi", derive(utoipa::ToSchema))]
pub enum EventKind {
    /// A robot waited before a motion because others were in its way.
    Wait,
    /// A cycle of waits, or a block by a parked robot, was overridden.
    Deadlock,
    /// In interlocked execution, a robot waited before a step for an interlock to hold.
    InterlockWait,
}

/// How the robots of a trace were run.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
#[cfg_attr(feature = "openapi", derive(utoipa::ToSchema))]
pub enum Execution {
    /// The simulator: first come, first served at every band.
    #[default]
    Free,
    /// The interlocked executor: each step waits for its interlocks.
    Interlocked,
}

/// One event, as the viewer's event list shows it.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[cfg_attr(feature = "openapi", derive(utoipa::ToSchema))]
pub struct TraceEvent {
    /// What happened.
    pub kind: EventKind,
    /// When it began, s: the first blocked start of a wait, the time of a deadlock.
    #[serde(serialize_with = "crate::domain::finite::number")]
    pub time: f64,
    /// The robot that waited or was let through.
    pub robot: String,
    /// The robots it waited for, the others in the deadlock, or the robot
    /// whose interlock held it.
    pub partners: Vec<String>,
    /// How long, s: the wait, or the overridden motion of a deadlock.
    #[serde(serialize_with = "crate::domain::finite::number")]
    pub duration: f64,
    /// The weld of the motion concerned, if any.
    pub weld: Option<String>,
}

/// Two robots in one boundary region at the same time.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[cfg_attr(feature = "openapi", derive(utoipa::ToSchema))]
pub struct RegionOverlap {
    /// The region's id.
    pub region: String,
    /// The two robots, the one that entered first first.
    pub robots: [String; 2],
    /// When both are inside, s.
    #[serde(serialize_with = "crate::domain::finite::number")]
    pub start: f64,
    /// When one has left, s.
    #[serde(serialize_with = "crate::domain::finite::number")]
    pub end: f64,
}

/// One robot's figures in the schedule.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[cfg_attr(feature = "openapi", derive(utoipa::ToSchema))]
#[cfg_attr(feature = "openapi", schema(as = TraceRobotFigures))]
pub struct RobotFigures {
    /// The robot's id.
    pub id: String,
    /// When its last motion ends, s.
    #[serde(serialize_with = "crate::domain::finite::number")]
    pub completion: f64,
    /// Time in motion, s.
    #[serde(serialize_with = "crate::domain::finite::number")]
    pub work: f64,
    /// Time spent waiting for others, s.
    #[serde(serialize_with = "crate::domain::finite::number")]
    pub wait: f64,
    /// Welds in its sequence.
    pub welds: usize,
    /// Its completion is the makespan: it decides how long the schedule takes.
    pub bottleneck: bool,
}

/// The analysis of one trace.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[cfg_attr(feature = "openapi", derive(utoipa::ToSchema))]
pub struct TraceAnalysis {
    /// Waits and deadlocks, by time (a deadlock before a wait at the same time).
    pub events: Vec<TraceEvent>,
    /// Per region, the gaps between consecutive visits of different robots, in time order.
    pub gaps: Vec<RegionGap>,
    /// Overlaps in time of two robots in one region, by region then time.
    pub overlaps: Vec<RegionOverlap>,
    /// The smallest gap between different robots' visits to a region (the
    /// robust search's `slack`); the makespan when no region is shared.
    #[serde(serialize_with = "crate::domain::finite::number")]
    pub slack: f64,
    /// Every robot in layout order.
    pub robots: Vec<RobotFigures>,
}

impl TraceAnalysis {
    /// Analyses `trace` of a plan on `layout`, run by `execution`, whose occupancy intervals are given.
    pub fn new(
        layout: &Layout,
        regions: &[BoundaryRegion],
        occupancy: &[Occupancy],
        trace: &Trace,
        execution: Execution,
    ) -> TraceAnalysis {
        let intervals: Vec<Interval> =
            occupancy.iter().map(|o| (o.region_index, o.robot_index, o.start, o.end)).collect();
        let makespan = trace.summary.makespan;
        TraceAnalysis {
            events: events(trace, execution),
            gaps: region_gaps(layout, regions, &intervals),
            overlaps: overlaps(layout, regions, &intervals),
            slack: slack_of(&intervals, makespan),
            robots: robots(layout, trace),
        }
    }
}

/// The waits (motions with `wait_before > 0`) and deadlocks of a trace. In
/// an interlocked execution every wait is an interlock wait.
fn events(trace: &Trace, execution: Execution) -> Vec<TraceEvent> {
    let wait = match execution {
        Execution::Free => EventKind::Wait,
        Execution::Interlocked => EventKind::InterlockWait,
    };
    let mut out: Vec<TraceEvent> = trace
        .motions
        .iter()
        .filter(|m| m.wait_before > 0.0)
        .map(|m| TraceEvent {
            kind: wait,
            time: m.start - m.wait_before,
            robot: m.robot.clone(),
            partners: m.waited_for.clone(),
            duration: m.wait_before,
            weld: m.weld.clone(),
        })
        .collect();
    for d in &trace.deadlocks {
        // The motion that was let through: the robot's deadlock motion starting then.
        let motion = trace.motions.iter().find(|m| m.deadlock && m.robot == d.robot && m.start == d.time);
        out.push(TraceEvent {
            kind: EventKind::Deadlock,
            time: d.time,
            robot: d.robot.clone(),
            partners: d.involved.clone(),
            duration: motion.map_or(0.0, |m| m.end - m.start),
            weld: motion.and_then(|m| m.weld.clone()),
        });
    }
    let rank = |k: EventKind| match k {
        EventKind::Deadlock => 0,
        EventKind::Wait | EventKind::InterlockWait => 1,
    };
    out.sort_by(|a, b| a.time.total_cmp(&b.time).then(rank(a.kind).cmp(&rank(b.kind))));
    out
}

/// Every pair of intervals of different robots in one region that overlap in
/// time for a positive duration. `intervals` are grouped by region.
fn overlaps(layout: &Layout, regions: &[BoundaryRegion], intervals: &[Interval]) -> Vec<RegionOverlap> {
    let mut out = Vec::new();
    for group in intervals.chunk_by(|a, b| a.0 == b.0) {
        let mut visits: Vec<&Interval> = group.iter().collect();
        visits.sort_by(|a, b| a.2.total_cmp(&b.2));
        for (i, a) in visits.iter().enumerate() {
            for b in visits[i + 1..].iter().take_while(|b| b.2 < a.3) {
                let (start, end) = (a.2.max(b.2), a.3.min(b.3));
                if a.1 != b.1 && end > start {
                    out.push(RegionOverlap {
                        region: regions[a.0].id.clone(),
                        robots: [layout.robots[a.1].id.clone(), layout.robots[b.1].id.clone()],
                        start,
                        end,
                    });
                }
            }
        }
    }
    out.sort_by(|a, b| a.region.cmp(&b.region).then(a.start.total_cmp(&b.start)));
    out
}

/// Each robot's completion, work, wait and welds, with the bottleneck marked.
fn robots(layout: &Layout, trace: &Trace) -> Vec<RobotFigures> {
    let makespan = trace.summary.makespan;
    let mut work = vec![0.0; layout.robots.len()];
    for m in &trace.motions {
        if let Some(w) = work.get_mut(m.robot_index) {
            *w += m.end - m.start;
        }
    }
    trace
        .summary
        .robots
        .iter()
        .zip(work)
        .map(|(r, work)| RobotFigures {
            id: r.id.clone(),
            completion: r.completion_time,
            work,
            wait: r.wait_time,
            welds: r.welds,
            bottleneck: r.welds > 0 && (makespan - r.completion_time).abs() <= BOTTLENECK_TOLERANCE,
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::domain::boundary::{boundary_regions, occupancy};
    use crate::domain::simulator::{DEFAULT_LAMBDA, Simulator};

    fn naive() -> (Layout, Trace) {
        let (layout, plan) = crate::domain::examples::example("trans-panel.json", "trans-panel.plan.json");
        let trace = Simulator::new(&layout, DEFAULT_LAMBDA).trace(&plan).unwrap();
        (layout, trace)
    }

    fn analyse(layout: &Layout, trace: &Trace) -> TraceAnalysis {
        let regions = boundary_regions(layout);
        let occ = occupancy(layout, &regions, trace);
        TraceAnalysis::new(layout, &regions, &occ, trace, Execution::Free)
    }

    #[test]
    fn the_naive_plan_has_34_waits_and_3_deadlocks_in_time_order() {
        let (layout, trace) = naive();
        let a = analyse(&layout, &trace);
        let waits: Vec<_> = a.events.iter().filter(|e| e.kind == EventKind::Wait).collect();
        let deadlocks: Vec<_> = a.events.iter().filter(|e| e.kind == EventKind::Deadlock).collect();
        assert_eq!(waits.len(), 34);
        assert_eq!(deadlocks.len(), 3);
        assert!(a.events.windows(2).all(|w| w[0].time <= w[1].time));
        let total: f64 = waits.iter().map(|e| e.duration).sum();
        assert!((total - trace.summary.total_wait).abs() < 1e-6, "{total} vs {}", trace.summary.total_wait);
        // The third deadlock: R5 let through past R4, as the trace's deadlock list says.
        assert_eq!(deadlocks[2].robot, "R5");
        assert_eq!(deadlocks[2].partners, ["R4"]);
        assert_eq!(deadlocks[2].time, trace.deadlocks[2].time);
        assert!(deadlocks.iter().all(|d| d.duration > 0.0 && d.weld.is_some()));
    }

    #[test]
    fn the_bottleneck_is_the_robot_that_finishes_at_the_makespan() {
        let (layout, trace) = naive();
        let a = analyse(&layout, &trace);
        let last = trace.summary.robots.iter().max_by(|x, y| x.completion_time.total_cmp(&y.completion_time)).unwrap();
        let marked: Vec<_> = a.robots.iter().filter(|r| r.bottleneck).map(|r| r.id.as_str()).collect();
        assert_eq!(marked, [last.id.as_str()]);
        for (f, r) in a.robots.iter().zip(&trace.summary.robots) {
            // Work and wait fit in the robot's time line.
            assert!(f.work > 0.0 && f.work + f.wait <= f.completion + 1e-6, "{f:?}");
            assert_eq!(f.welds, r.welds);
        }
    }

    #[test]
    fn overlaps_are_positive_spans_of_two_robots_and_slack_is_the_smallest_gap() {
        let (layout, trace) = naive();
        let a = analyse(&layout, &trace);
        assert!(!a.overlaps.is_empty());
        for o in &a.overlaps {
            assert!(o.end > o.start);
            assert_ne!(o.robots[0], o.robots[1]);
        }
        // Slack is a pairwise minimum: never above the smallest consecutive gap,
        // and negative exactly when robots overlap.
        let min_gap = a.gaps.iter().map(|g| g.gap).fold(f64::INFINITY, f64::min);
        assert!(a.slack <= min_gap);
        assert!(a.slack < 0.0);
    }
}

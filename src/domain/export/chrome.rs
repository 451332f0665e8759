//! The Chrome Trace Event Format, which Perfetto UI and chrome://tracing
//! open as a Gantt chart: one process for the robots (a thread each, with
//! their motions and waits), one for the boundary regions (a thread per
//! region and robot, with its occupancy), deadlock instants and a counter of
//! waiting robots. Times are in microseconds.

use serde::Serialize;

use super::viewer::ViewerTrace;
use crate::domain::geometry::Vec2;
use crate::domain::motion::MotionKind;

/// Process id of the robots.
pub const ROBOTS_PID: u32 = 1;
/// Process id of the boundary regions.
pub const REGIONS_PID: u32 = 2;

/// A trace in the Chrome Trace Event Format, as Perfetto UI and
/// chrome://tracing open it: one process for the robots (a thread each),
/// one for the boundary regions, times in µs.
#[derive(Debug, Clone, PartialEq, Serialize)]
#[cfg_attr(feature = "openapi", derive(utoipa::ToSchema))]
pub struct ChromeTrace {
    /// Metadata, complete, instant and counter events.
    #[serde(rename = "traceEvents")]
    pub trace_events: Vec<ChromeEvent>,
    /// Always `ms`.
    #[serde(rename = "displayTimeUnit")]
    pub display_time_unit: String,
    /// Who wrote it and the schedule's makespan.
    #[serde(rename = "otherData")]
    pub other_data: ChromeOtherData,
}

/// The trace's `otherData`.
#[derive(Debug, Clone, PartialEq, Serialize)]
#[cfg_attr(feature = "openapi", derive(utoipa::ToSchema))]
pub struct ChromeOtherData {
    /// Always `weldpath`.
    pub generator: String,
    /// The makespan, s.
    #[serde(serialize_with = "crate::domain::finite::number")]
    pub makespan_s: f64,
}

/// The phase of a Chrome trace event.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[cfg_attr(feature = "openapi", derive(utoipa::ToSchema))]
pub enum ChromePhase {
    /// Metadata (`process_name`, `thread_name`, sort indices).
    #[serde(rename = "M")]
    Metadata,
    /// A complete event: a motion, a wait or a region occupancy.
    #[serde(rename = "X")]
    Complete,
    /// An instant: a deadlock.
    #[serde(rename = "i")]
    Instant,
    /// A counter: robots waiting.
    #[serde(rename = "C")]
    Counter,
}

/// The category of a complete or instant event.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
#[cfg_attr(feature = "openapi", derive(utoipa::ToSchema))]
pub enum ChromeCategory {
    /// A robot's motion.
    Motion,
    /// A robot waiting before a motion.
    Wait,
    /// A deadlock.
    Deadlock,
    /// A robot inside a boundary region.
    Occupancy,
}

/// The scope of an instant event.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[cfg_attr(feature = "openapi", derive(utoipa::ToSchema))]
pub enum ChromeScope {
    /// The event's thread.
    #[serde(rename = "t")]
    Thread,
}

/// One event of a Chrome trace.
#[derive(Debug, Clone, PartialEq, Serialize)]
#[cfg_attr(feature = "openapi", derive(utoipa::ToSchema))]
pub struct ChromeEvent {
    /// The phase.
    pub ph: ChromePhase,
    /// The scope of an instant.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub s: Option<ChromeScope>,
    /// The event's name (the motion kind, `wait`, `deadlock`, a metadata key, …).
    pub name: String,
    /// The category; absent on metadata and counters.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub cat: Option<ChromeCategory>,
    /// Process id: 1 for the robots, 2 for the boundary regions.
    pub pid: u32,
    /// Thread id within the process; absent on process metadata and counters.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub tid: Option<u32>,
    /// Start, µs; absent on metadata.
    #[serde(skip_serializing_if = "Option::is_none", serialize_with = "crate::domain::finite::option")]
    pub ts: Option<f64>,
    /// Duration of a complete event, µs.
    #[serde(skip_serializing_if = "Option::is_none", serialize_with = "crate::domain::finite::option")]
    pub dur: Option<f64>,
    /// The event's details.
    pub args: ChromeArgs,
}

/// The details of an event, by what it is.
#[derive(Debug, Clone, PartialEq, Serialize)]
#[serde(untagged)]
#[cfg_attr(feature = "openapi", derive(utoipa::ToSchema))]
pub enum ChromeArgs {
    /// `process_name`, `thread_name`.
    Name {
        /// The process's or thread's name.
        name: String,
    },
    /// `process_sort_index`, `thread_sort_index`.
    SortIndex {
        /// Its position.
        sort_index: u32,
    },
    /// A wait.
    Wait {
        /// The robots that blocked it.
        waited_for: Vec<String>,
        /// The motion it came before.
        before: MotionKind,
        /// That motion's weld; null for `return`.
        weld: Option<String>,
    },
    /// A motion.
    Motion {
        /// The weld; null for `return`.
        weld: Option<String>,
        /// Position at the start.
        #[cfg_attr(feature = "openapi", schema(value_type = [f64; 2]))]
        from: Vec2,
        /// Position at the end.
        #[cfg_attr(feature = "openapi", schema(value_type = [f64; 2]))]
        to: Vec2,
        /// It started as a deadlock override.
        deadlock: bool,
    },
    /// A deadlock.
    Deadlock {
        /// The robot whose start was blocked.
        robot: String,
        /// The robots involved.
        involved: Vec<String>,
    },
    /// The waiting counter.
    Waiting {
        /// Robots waiting from this time.
        waiting: u32,
    },
    /// A robot inside a boundary region.
    Occupancy {
        /// The region.
        region: String,
        /// The robot.
        robot: String,
    },
}

/// Seconds to microseconds.
fn us(seconds: f64) -> f64 {
    seconds * 1e6
}

/// A metadata event.
fn metadata(name: &str, pid: u32, tid: Option<u32>, args: ChromeArgs) -> ChromeEvent {
    ChromeEvent {
        ph: ChromePhase::Metadata,
        s: None,
        name: name.into(),
        cat: None,
        pid,
        tid,
        ts: None,
        dur: None,
        args,
    }
}

/// A complete event from `start` lasting `duration` s.
fn complete(
    name: String,
    cat: ChromeCategory,
    pid: u32,
    tid: u32,
    start: f64,
    duration: f64,
    args: ChromeArgs,
) -> ChromeEvent {
    let (ts, dur) = (Some(us(start)), Some(us(duration)));
    ChromeEvent { ph: ChromePhase::Complete, s: None, name, cat: Some(cat), pid, tid: Some(tid), ts, dur, args }
}

/// A point of the waiting counter.
fn waiting(at: f64, waiting: u32) -> ChromeEvent {
    ChromeEvent {
        ph: ChromePhase::Counter,
        s: None,
        name: "robots waiting".into(),
        cat: None,
        pid: ROBOTS_PID,
        tid: None,
        ts: Some(us(at)),
        dur: None,
        args: ChromeArgs::Waiting { waiting },
    }
}

/// The Chrome trace of a full trace.
pub fn chrome_trace(t: &ViewerTrace) -> ChromeTrace {
    let name = |name: &str| ChromeArgs::Name { name: name.into() };
    let sort = |sort_index: u32| ChromeArgs::SortIndex { sort_index };
    let mut events: Vec<ChromeEvent> = vec![
        metadata("process_name", ROBOTS_PID, None, name("robots")),
        metadata("process_sort_index", ROBOTS_PID, None, sort(1)),
        metadata("process_name", REGIONS_PID, None, name("boundary regions")),
        metadata("process_sort_index", REGIONS_PID, None, sort(2)),
    ];
    for (i, r) in t.cell.robots.iter().enumerate() {
        let tid = i as u32 + 1;
        events.push(metadata("thread_name", ROBOTS_PID, Some(tid), name(&r.id)));
        events.push(metadata("thread_sort_index", ROBOTS_PID, Some(tid), sort(tid)));
    }

    // Waits become their own complete events, and feed the waiting counter.
    let mut changes: Vec<(f64, i32)> = Vec::new();
    for m in &t.trace.motions {
        let tid = m.robot_index as u32 + 1;
        if m.wait_before > 0.0 {
            let from = m.start - m.wait_before;
            let args = ChromeArgs::Wait { waited_for: m.waited_for.clone(), before: m.kind, weld: m.weld.clone() };
            events.push(complete("wait".into(), ChromeCategory::Wait, ROBOTS_PID, tid, from, m.wait_before, args));
            changes.push((from, 1));
            changes.push((m.start, -1));
        }
        let args = ChromeArgs::Motion { weld: m.weld.clone(), from: m.from, to: m.to, deadlock: m.deadlock };
        let kind = m.kind.as_str().to_string();
        events.push(complete(kind, ChromeCategory::Motion, ROBOTS_PID, tid, m.start, m.end - m.start, args));
    }
    for d in &t.trace.deadlocks {
        let tid = t.cell.robots.iter().position(|r| r.id == d.robot).map_or(0, |i| i as u32 + 1);
        events.push(ChromeEvent {
            ph: ChromePhase::Instant,
            s: Some(ChromeScope::Thread),
            name: "deadlock".into(),
            cat: Some(ChromeCategory::Deadlock),
            pid: ROBOTS_PID,
            tid: Some(tid),
            ts: Some(us(d.time)),
            dur: None,
            args: ChromeArgs::Deadlock { robot: d.robot.clone(), involved: d.involved.clone() },
        });
    }
    changes.sort_by(|a, b| a.0.total_cmp(&b.0).then(a.1.cmp(&b.1)));
    events.push(waiting(0.0, 0));
    let mut count: i64 = 0;
    for (time, delta) in changes {
        count += i64::from(delta);
        // Every wait ends after it starts, and ends sort first at a tie: never negative.
        events.push(waiting(time, u32::try_from(count).unwrap_or(0)));
    }

    // One thread per (region, robot) that occupies it, in region then robot order.
    let mut threads: Vec<(usize, usize)> = t.occupancy.iter().map(|o| (o.region_index, o.robot_index)).collect();
    threads.dedup();
    for (k, &(ri, robot)) in threads.iter().enumerate() {
        let tid = k as u32 + 1;
        let region = &t.boundary_regions[ri];
        let thread = format!("{} ({}/{}) · {}", region.id, region.robots[0], region.robots[1], t.cell.robots[robot].id);
        events.push(metadata("thread_name", REGIONS_PID, Some(tid), name(&thread)));
        events.push(metadata("thread_sort_index", REGIONS_PID, Some(tid), sort(tid)));
        for o in t.occupancy.iter().filter(|o| o.region_index == ri && o.robot_index == robot) {
            let args = ChromeArgs::Occupancy { region: o.region.clone(), robot: o.robot.clone() };
            let label = format!("{} in {}", o.robot, o.region);
            events.push(complete(label, ChromeCategory::Occupancy, REGIONS_PID, tid, o.start, o.end - o.start, args));
        }
    }
    ChromeTrace {
        trace_events: events,
        display_time_unit: "ms".into(),
        other_data: ChromeOtherData { generator: "weldpath".into(), makespan_s: t.trace.summary.makespan },
    }
}

//! The Chrome Trace Event Format, which Perfetto UI and chrome://tracing
//! open as a Gantt chart: one process for the robots (a thread each, with
//! their motions and waits), one for the boundary regions (a thread per
//! region and robot, with its occupancy), deadlock instants and a counter of
//! waiting robots. Times are in microseconds.

use serde_json::{Value, json};

use super::viewer::ViewerTrace;

/// Process id of the robots.
pub const ROBOTS_PID: u32 = 1;
/// Process id of the boundary regions.
pub const REGIONS_PID: u32 = 2;

/// Seconds to whole-ish microseconds.
fn us(seconds: f64) -> f64 {
    seconds * 1e6
}

fn metadata(name: &str, pid: u32, tid: Option<u32>, args: Value) -> Value {
    let mut e = json!({"ph": "M", "name": name, "pid": pid, "args": args});
    if let Some(tid) = tid {
        e["tid"] = json!(tid);
    }
    e
}

/// The Chrome trace of a full trace.
pub fn chrome_trace(t: &ViewerTrace) -> Value {
    let mut events: Vec<Value> = Vec::new();
    events.push(metadata("process_name", ROBOTS_PID, None, json!({"name": "robots"})));
    events.push(metadata("process_sort_index", ROBOTS_PID, None, json!({"sort_index": 1})));
    events.push(metadata("process_name", REGIONS_PID, None, json!({"name": "boundary regions"})));
    events.push(metadata("process_sort_index", REGIONS_PID, None, json!({"sort_index": 2})));
    for (i, r) in t.cell.robots.iter().enumerate() {
        let tid = i as u32 + 1;
        events.push(metadata("thread_name", ROBOTS_PID, Some(tid), json!({"name": r.id})));
        events.push(metadata("thread_sort_index", ROBOTS_PID, Some(tid), json!({"sort_index": tid})));
    }

    // Waits become their own complete events, and feed the waiting counter.
    let mut changes: Vec<(f64, i32)> = Vec::new();
    for m in &t.trace.motions {
        let tid = m.robot_index as u32 + 1;
        if m.wait_before > 0.0 {
            let from = m.start - m.wait_before;
            events.push(json!({
                "ph": "X", "name": "wait", "cat": "wait", "pid": ROBOTS_PID, "tid": tid,
                "ts": us(from), "dur": us(m.wait_before),
                "args": {"waited_for": m.waited_for, "before": m.kind.as_str(), "weld": m.weld}
            }));
            changes.push((from, 1));
            changes.push((m.start, -1));
        }
        events.push(json!({
            "ph": "X", "name": m.kind.as_str(), "cat": "motion", "pid": ROBOTS_PID, "tid": tid,
            "ts": us(m.start), "dur": us(m.end - m.start),
            "args": {"weld": m.weld, "from": m.from, "to": m.to, "deadlock": m.deadlock}
        }));
    }
    for d in &t.trace.deadlocks {
        let tid = t.cell.robots.iter().position(|r| r.id == d.robot).map_or(0, |i| i as u32 + 1);
        events.push(json!({
            "ph": "i", "s": "t", "name": "deadlock", "cat": "deadlock", "pid": ROBOTS_PID, "tid": tid,
            "ts": us(d.time), "args": {"robot": d.robot, "involved": d.involved}
        }));
    }
    changes.sort_by(|a, b| a.0.total_cmp(&b.0).then(a.1.cmp(&b.1)));
    let mut waiting = 0;
    events.push(json!({"ph": "C", "name": "robots waiting", "pid": ROBOTS_PID, "ts": 0.0, "args": {"waiting": 0}}));
    for (time, delta) in changes {
        waiting += delta;
        events.push(json!({"ph": "C", "name": "robots waiting", "pid": ROBOTS_PID, "ts": us(time), "args": {"waiting": waiting}}));
    }

    // One thread per (region, robot) that occupies it, in region then robot order.
    let mut threads: Vec<(usize, usize)> = t.occupancy.iter().map(|o| (o.region_index, o.robot_index)).collect();
    threads.dedup();
    for (k, &(ri, robot)) in threads.iter().enumerate() {
        let tid = k as u32 + 1;
        let region = &t.boundary_regions[ri];
        let name = format!("{} ({}/{}) · {}", region.id, region.robots[0], region.robots[1], t.cell.robots[robot].id);
        events.push(metadata("thread_name", REGIONS_PID, Some(tid), json!({"name": name})));
        events.push(metadata("thread_sort_index", REGIONS_PID, Some(tid), json!({"sort_index": tid})));
        for o in t.occupancy.iter().filter(|o| o.region_index == ri && o.robot_index == robot) {
            events.push(json!({
                "ph": "X", "name": format!("{} in {}", o.robot, o.region), "cat": "occupancy",
                "pid": REGIONS_PID, "tid": tid, "ts": us(o.start), "dur": us(o.end - o.start),
                "args": {"region": o.region, "robot": o.robot}
            }));
        }
    }
    json!({"traceEvents": events, "displayTimeUnit": "ms", "otherData": {"generator": "weldpath", "makespan_s": t.trace.summary.makespan}})
}

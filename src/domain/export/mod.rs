//! Trace files for viewers: the native JSON, the Chrome Trace Event Format
//! (Perfetto, chrome://tracing) and CSV. All are regenerated
//! deterministically from a layout and a plan.

pub mod analysis;
pub mod chrome;
pub mod csv;
pub mod drift;
pub mod interlocks;
pub mod viewer;

use serde::{Deserialize, Serialize};

use super::layout::Layout;
use super::plan::Plan;
use super::simulator::{SimulationError, Simulator};

/// A trace file format.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, Default)]
#[serde(rename_all = "snake_case")]
pub enum TraceFormat {
    /// The native JSON trace with everything a viewer draws.
    #[default]
    Json,
    /// Chrome Trace Event Format.
    Chrome,
    /// One CSV row per motion.
    Csv,
}

impl TraceFormat {
    /// The MIME type of the format.
    pub fn content_type(self) -> &'static str {
        match self {
            TraceFormat::Json | TraceFormat::Chrome => "application/json",
            TraceFormat::Csv => "text/csv; charset=utf-8",
        }
    }
}

impl std::str::FromStr for TraceFormat {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, Self::Err> {
        match s {
            "json" => Ok(TraceFormat::Json),
            "chrome" => Ok(TraceFormat::Chrome),
            "csv" => Ok(TraceFormat::Csv),
            other => Err(format!("unknown trace format {other:?}: expected json, chrome or csv")),
        }
    }
}

/// Why a trace could not be rendered.
#[derive(Debug, thiserror::Error)]
pub enum ExportError {
    /// The simulation failed.
    #[error(transparent)]
    Simulation(#[from] SimulationError),
    /// The trace could not be serialised.
    #[error("cannot serialise the trace: {0}")]
    Serialise(#[from] serde_json::Error),
}

/// Simulates `plan` and renders its trace in `format`.
pub fn render_trace(layout: &Layout, plan: &Plan, lambda: f64, format: TraceFormat) -> Result<String, ExportError> {
    let trace = Simulator::new(layout, lambda).trace(plan)?;
    let full = viewer::ViewerTrace::new(layout, plan, trace);
    Ok(match format {
        TraceFormat::Json => serde_json::to_string(&full)?,
        TraceFormat::Chrome => serde_json::to_string(&chrome::chrome_trace(&full))?,
        TraceFormat::Csv => {
            // The JSON serialisers refuse a non-finite number; CSV would write `inf`.
            serde_json::to_writer(std::io::sink(), &full.trace)?;
            csv::motions_csv(&full.trace.motions)
        }
    })
}

#[cfg(test)]
mod tests {
    use super::viewer::ViewerTrace;
    use super::*;
    use crate::domain::geometry::Vec2;
    use crate::domain::simulator::DEFAULT_LAMBDA;
    use serde_json::Value;
    use std::collections::HashMap;

    fn example() -> (Layout, Plan) {
        crate::domain::examples::example("trans-panel.json", "trans-panel.plan.json")
    }

    fn full(layout: &Layout, plan: &Plan) -> ViewerTrace {
        ViewerTrace::new(layout, plan, Simulator::new(layout, DEFAULT_LAMBDA).trace(plan).unwrap())
    }

    #[test]
    fn chrome_trace_is_valid_with_metadata_microseconds_and_no_overlaps() {
        let (layout, plan) = example();
        let text = render_trace(&layout, &plan, DEFAULT_LAMBDA, TraceFormat::Chrome).unwrap();
        let v: Value = serde_json::from_str(&text).unwrap();
        let events = v["traceEvents"].as_array().unwrap();
        let names: Vec<&str> = events.iter().filter(|e| e["ph"] == "M").filter_map(|e| e["name"].as_str()).collect();
        for n in ["process_name", "thread_name", "thread_sort_index"] {
            assert!(names.contains(&n), "missing {n} metadata");
        }
        let t = full(&layout, &plan);
        // µs: the last motion ends at the makespan × 10⁶.
        let end = events
            .iter()
            .filter(|e| e["ph"] == "X" && e["cat"] == "motion")
            .map(|e| e["ts"].as_f64().unwrap() + e["dur"].as_f64().unwrap())
            .fold(0.0, f64::max);
        assert!((end - t.trace.summary.makespan * 1e6).abs() < 1e-3);
        // X events on one thread never overlap.
        let mut threads: HashMap<(u64, u64), Vec<(f64, f64)>> = HashMap::new();
        for e in events.iter().filter(|e| e["ph"] == "X") {
            let key = (e["pid"].as_u64().unwrap(), e["tid"].as_u64().unwrap());
            let ts = e["ts"].as_f64().unwrap();
            threads.entry(key).or_default().push((ts, ts + e["dur"].as_f64().unwrap()));
        }
        for spans in threads.values_mut() {
            spans.sort_by(|a, b| a.0.total_cmp(&b.0));
            for w in spans.windows(2) {
                assert!(w[1].0 >= w[0].1 - 1e-6, "overlap {:?}", w);
            }
        }
        let waits = events.iter().filter(|e| e["cat"] == "wait").count();
        assert_eq!(waits, t.trace.motions.iter().filter(|m| m.wait_before > 0.0).count());
        let instants = events.iter().filter(|e| e["ph"] == "i").count();
        assert_eq!(instants as u32, t.trace.summary.deadlocks);
        assert!(events.iter().any(|e| e["ph"] == "C"));
    }

    #[test]
    fn csv_has_the_header_and_one_row_per_motion() {
        let (layout, plan) = example();
        let text = render_trace(&layout, &plan, DEFAULT_LAMBDA, TraceFormat::Csv).unwrap();
        let lines: Vec<&str> = text.lines().collect();
        assert_eq!(lines[0], csv::HEADER);
        let t = full(&layout, &plan);
        assert_eq!(lines.len() - 1, t.trace.motions.len());
        assert!(lines[1..].iter().all(|l| l.split(',').count() == 12));
    }

    #[test]
    fn csv_quotes_fields_with_commas() {
        let mut m = full(&example().0, &example().1).trace.motions[0].clone();
        m.robot = "R,1".into();
        let text = csv::motions_csv(&[m]);
        assert!(text.lines().nth(1).unwrap().starts_with("\"R,1\","));
    }

    #[test]
    fn json_round_trips_and_has_one_occupancy_interval_per_region_entry() {
        let (layout, plan) = example();
        let text = render_trace(&layout, &plan, DEFAULT_LAMBDA, TraceFormat::Json).unwrap();
        let parsed: ViewerTrace = serde_json::from_str(&text).unwrap();
        assert_eq!(serde_json::to_string(&parsed).unwrap(), text);
        assert_eq!(parsed.format, viewer::FORMAT);
        let v: Value = serde_json::from_str(&text).unwrap();
        for key in [
            "cell",
            "boundary_regions",
            "occupancy",
            "events",
            "gaps",
            "overlaps",
            "slack",
            "robots",
            "summary",
            "motions",
            "deadlocks",
        ] {
            assert!(v.get(key).is_some(), "missing {key}");
        }
        let t = full(&layout, &plan);
        // Shared welds name every robot that may do them, the assigned one among them.
        let shared = t.cell.welds.iter().filter(|w| w.candidates.len() > 1).count();
        assert_eq!(shared, 34, "trans-panel has 34 welds in boundary bands");
        assert!(t.cell.welds.iter().all(|w| w.robot.as_ref().is_some_and(|r| w.candidates.contains(r))));
        // Count region entries independently by sampling each robot's position.
        assert!(!t.occupancy.is_empty());
        for (ri, region) in t.boundary_regions.iter().enumerate() {
            let b = region.bounds.unwrap();
            for r in 0..layout.robots.len() {
                let motions: Vec<_> = t.trace.motions.iter().filter(|m| m.robot_index == r).collect();
                let Some(last) = motions.last() else { continue };
                // Walk the robot's timeline forward in steps of 10 ms.
                let (mut entries, mut inside, mut time, mut k) = (0, false, 0.0, 0);
                while time <= last.end {
                    while k < motions.len() && motions[k].end <= time {
                        k += 1;
                    }
                    let p: Vec2 = match motions.get(k) {
                        Some(m) if time >= m.start => m.from.lerp(m.to, (time - m.start) / (m.end - m.start)),
                        _ if k > 0 => motions[k - 1].to,
                        _ => layout.robots[r].home,
                    };
                    let now = b.contains(p, 0.0);
                    if now && !inside {
                        entries += 1;
                    }
                    inside = now;
                    time += 0.01;
                }
                let intervals = t.occupancy.iter().filter(|o| o.region_index == ri && o.robot_index == r).count();
                assert_eq!(intervals, entries, "{} {}", region.id, layout.robots[r].id);
            }
        }
    }
}

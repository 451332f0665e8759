//! Boundary regions, where neighbouring robots' reaches overlap, and when
//! each robot's torch is inside them.

use serde::{Deserialize, Serialize};

use super::geometry::{Aabb, clip_segment_to_aabb};
use super::layout::{Layout, RobotIndex};
use super::trace::{MotionRecord, Trace};

/// A positive-area intersection of two robots' reach rectangles.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct BoundaryRegion {
    /// `B1`, `B2`, … by robot pair in layout order.
    pub id: String,
    /// The two robots whose reaches overlap here, in layout order.
    pub robots: [String; 2],
    /// The rectangle.
    pub min: [f64; 2],
    /// The rectangle.
    pub max: [f64; 2],
    /// The robots' indices.
    #[serde(skip)]
    pub pair: [RobotIndex; 2],
    /// The rectangle as a box.
    #[serde(skip)]
    pub bounds: Option<Aabb>,
}

/// A time interval during which a robot's position is inside a boundary region.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Occupancy {
    /// The region's id.
    pub region: String,
    /// The robot's id.
    pub robot: String,
    /// Entry time, s.
    pub start: f64,
    /// Exit time, s.
    pub end: f64,
    /// Index of the region in [`boundary_regions`] order.
    #[serde(skip)]
    pub region_index: usize,
    /// Index of the robot.
    #[serde(skip)]
    pub robot_index: RobotIndex,
}

/// Every boundary region of the layout, numbered by robot pair in layout
/// order: (R1,R2), (R1,R3), …, (R2,R3), ….
pub fn boundary_regions(layout: &Layout) -> Vec<BoundaryRegion> {
    let mut regions = Vec::new();
    let n = layout.robots.len();
    for a in 0..n {
        for b in a + 1..n {
            if let Some(r) = layout.robots[a].reach.intersection(&layout.robots[b].reach) {
                regions.push(BoundaryRegion {
                    id: format!("B{}", regions.len() + 1),
                    robots: [layout.robots[a].id.clone(), layout.robots[b].id.clone()],
                    min: r.min.into(),
                    max: r.max.into(),
                    pair: [a, b],
                    bounds: Some(r),
                });
            }
        }
    }
    regions
}

/// The interval of `m` during which the robot is inside `bounds`, if any: a
/// move is clipped against the rectangle, a static motion counts whole.
fn motion_inside(m: &MotionRecord, bounds: &Aabb) -> Option<(f64, f64)> {
    let (f0, f1) = clip_segment_to_aabb(m.from, m.to, bounds)?;
    let d = m.end - m.start;
    Some((m.start + f0 * d, m.start + f1 * d))
}

/// The occupancy intervals of every robot in every region, from a trace.
/// The robot's position counts, not its interference rectangle: during its
/// motions, and while it waits between them, until its completion. Intervals
/// of one robot in one region that touch are merged. Sorted by region, robot
/// and start time.
pub fn occupancy(layout: &Layout, regions: &[BoundaryRegion], trace: &Trace) -> Vec<Occupancy> {
    let n = layout.robots.len();
    let mut per_robot: Vec<Vec<&MotionRecord>> = vec![Vec::new(); n];
    for m in &trace.motions {
        per_robot[m.robot_index].push(m);
    }
    let mut out = Vec::new();
    for (ri, region) in regions.iter().enumerate() {
        let Some(bounds) = region.bounds else { continue };
        for (r, motions) in per_robot.iter().enumerate() {
            let mut intervals: Vec<(f64, f64)> = Vec::new();
            let mut clock = 0.0;
            let mut position = layout.robots[r].home;
            for m in motions {
                // Standing still (waiting) from the last motion's end to this start.
                if m.start > clock && bounds.contains(position, 0.0) {
                    intervals.push((clock, m.start));
                }
                if let Some(iv) = motion_inside(m, &bounds) {
                    intervals.push(iv);
                }
                clock = m.end;
                position = m.to;
            }
            for (start, end) in merge_touching(intervals) {
                out.push(Occupancy {
                    region: region.id.clone(),
                    robot: layout.robots[r].id.clone(),
                    start,
                    end,
                    region_index: ri,
                    robot_index: r,
                });
            }
        }
    }
    out
}

/// Sorts intervals and merges those that overlap or touch.
fn merge_touching(mut intervals: Vec<(f64, f64)>) -> Vec<(f64, f64)> {
    intervals.sort_by(|a, b| a.0.total_cmp(&b.0));
    let mut merged: Vec<(f64, f64)> = Vec::with_capacity(intervals.len());
    for (s, e) in intervals {
        match merged.last_mut() {
            Some(last) if s <= last.1 => last.1 = last.1.max(e),
            _ => merged.push((s, e)),
        }
    }
    merged
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::domain::plan::Plan;
    use crate::domain::simulator::Simulator;
    use serde_json::json;

    fn layout() -> Layout {
        Layout::from_value(&json!({
            "table": {"width": 3000, "height": 1000},
            "defaults": {"travel_speed": 100, "weld_speed": 10, "descend_time": 1, "sense_time": 0, "ascend_time": 0, "service_time": 0},
            "interference": {"enabled": false},
            "robots": [
                {"id": "R1", "home": [0, 500], "reach": {"min": [0, 0], "max": [1200, 1000]}},
                {"id": "R2", "home": [1500, 500], "reach": {"min": [800, 0], "max": [2200, 1000]}},
                {"id": "R3", "home": [3000, 500], "reach": {"min": [1800, 0], "max": [3000, 1000]}}
            ],
            "workpieces": [{"id": "P", "origin": [0, 0], "welds": [
                {"id": "W1", "start": [1000, 500], "end": [1100, 500]}
            ]}]
        }))
        .unwrap()
    }

    #[test]
    fn regions_are_numbered_by_pair_in_layout_order() {
        let l = layout();
        let regions = boundary_regions(&l);
        assert_eq!(regions.len(), 2);
        assert_eq!(regions[0].id, "B1");
        assert_eq!(regions[0].robots, ["R1".to_string(), "R2".to_string()]);
        assert_eq!((regions[0].min, regions[0].max), ([800.0, 0.0], [1200.0, 1000.0]));
        assert_eq!(regions[1].robots, ["R2".to_string(), "R3".to_string()]);
    }

    #[test]
    fn occupancy_clips_moves_and_counts_static_motions_whole() {
        // R1 approaches (0,500) -> (1000,500) in 10 s: enters B1 (x >= 800) at 8 s.
        // Descends 1 s at (1000,500), welds to (1100,500) in 10 s: all inside.
        // Touching intervals merge: one interval [8, 21].
        let l = layout();
        let regions = boundary_regions(&l);
        let trace = Simulator::new(&l, 0.0).trace(&Plan { sequences: vec![vec![0], vec![], vec![]] }).unwrap();
        let occ = occupancy(&l, &regions, &trace);
        assert_eq!(occ.len(), 1);
        assert_eq!((occ[0].region.as_str(), occ[0].robot.as_str()), ("B1", "R1"));
        assert!((occ[0].start - 8.0).abs() < 1e-12 && (occ[0].end - 21.0).abs() < 1e-12, "{occ:?}");
    }

    #[test]
    fn merging_keeps_gaps_and_joins_touching() {
        assert_eq!(merge_touching(vec![(3.0, 4.0), (0.0, 1.0), (1.0, 2.0)]), vec![(0.0, 2.0), (3.0, 4.0)]);
    }
}

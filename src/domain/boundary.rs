//! Boundary regions, where neighbouring robots' reaches overlap, and when
//! each robot's torch is inside them.

use serde::{Deserialize, Serialize};

use super::geometry::{Aabb, clip_segment_to_aabb};
use super::layout::{Layout, RobotIndex};
use super::simulator::Span;
use super::trace::Trace;

/// A positive-area intersection of two robots' reach rectangles.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[cfg_attr(feature = "openapi", derive(utoipa::ToSchema))]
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
#[cfg_attr(feature = "openapi", derive(utoipa::ToSchema))]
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

/// The interval of a span during which the robot is inside `bounds`, if
/// any: a move is clipped against the rectangle, a static motion counts whole.
fn span_inside(m: &Span, bounds: &Aabb) -> Option<(f64, f64)> {
    let (f0, f1) = clip_segment_to_aabb(m.from, m.to, bounds)?;
    let d = m.end - m.start;
    Some((m.start + f0 * d, m.start + f1 * d))
}

/// One occupancy interval by indices: region, robot, start, end.
pub type Interval = (usize, RobotIndex, f64, f64);

/// The occupancy intervals of every robot in every region, from a timeline
/// in start order, appended to `out` sorted by region, robot and start. The
/// robot's position counts, not its interference rectangle: during its
/// motions, and while it waits between them, until its completion. Intervals
/// of one robot in one region that touch are merged.
pub fn occupancy_intervals(layout: &Layout, regions: &[BoundaryRegion], spans: &[Span], out: &mut Vec<Interval>) {
    let mut scratch: Vec<(f64, f64)> = Vec::new();
    for (ri, region) in regions.iter().enumerate() {
        let Some(bounds) = region.bounds else { continue };
        for (r, robot) in layout.robots.iter().enumerate() {
            // Only a robot whose reach meets the region can ever be inside it.
            if !robot.reach.touches(&bounds) {
                continue;
            }
            scratch.clear();
            let mut clock = 0.0;
            let mut position = robot.home;
            for m in spans.iter().filter(|m| m.robot == r) {
                // Standing still (waiting) from the last motion's end to this start.
                if m.start > clock && bounds.contains(position, 0.0) {
                    scratch.push((clock, m.start));
                }
                if let Some(iv) = span_inside(m, &bounds) {
                    scratch.push(iv);
                }
                clock = m.end;
                position = m.to;
            }
            merge_touching(&mut scratch);
            out.extend(scratch.iter().map(|&(s, e)| (ri, r, s, e)));
        }
    }
}

/// The occupancy intervals of a trace, with ids; see [`occupancy_intervals`].
pub fn occupancy(layout: &Layout, regions: &[BoundaryRegion], trace: &Trace) -> Vec<Occupancy> {
    let spans: Vec<Span> = trace
        .motions
        .iter()
        .map(|m| Span { robot: m.robot_index, from: m.from, to: m.to, start: m.start, end: m.end })
        .collect();
    let mut intervals = Vec::new();
    occupancy_intervals(layout, regions, &spans, &mut intervals);
    intervals
        .into_iter()
        .map(|(ri, r, start, end)| Occupancy {
            region: regions[ri].id.clone(),
            robot: layout.robots[r].id.clone(),
            start,
            end,
            region_index: ri,
            robot_index: r,
        })
        .collect()
}

/// Sorts intervals and merges, in place, those that overlap or touch.
fn merge_touching(intervals: &mut Vec<(f64, f64)>) {
    intervals.sort_by(|a, b| a.0.total_cmp(&b.0));
    let mut kept = 0;
    for i in 0..intervals.len() {
        let (s, e) = intervals[i];
        if kept > 0 && s <= intervals[kept - 1].1 {
            intervals[kept - 1].1 = intervals[kept - 1].1.max(e);
        } else {
            intervals[kept] = (s, e);
            kept += 1;
        }
    }
    intervals.truncate(kept);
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
        let mut v = vec![(3.0, 4.0), (0.0, 1.0), (1.0, 2.0)];
        merge_touching(&mut v);
        assert_eq!(v, vec![(0.0, 2.0), (3.0, 4.0)]);
    }
}

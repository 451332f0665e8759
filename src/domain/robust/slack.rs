//! Slack: the smallest time gap between different robots on a boundary
//! region. A schedule whose robots cross the shared bands far apart in time
//! absorbs small delays without new interference.

use serde::{Deserialize, Serialize};

use crate::domain::boundary::{BoundaryRegion, Interval, occupancy_intervals};
use crate::domain::layout::Layout;
use crate::domain::plan::Plan;
use crate::domain::simulator::{Outcome, SimulationError, Simulator, Span};

/// The gap between two consecutive visits of different robots to one region.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[cfg_attr(feature = "openapi", derive(utoipa::ToSchema))]
pub struct RegionGap {
    /// The region's id.
    pub region: String,
    /// The robot whose interval starts first.
    pub earlier: String,
    /// The other robot.
    pub later: String,
    /// `later.start − earlier.end`, s; negative when they overlap in time.
    pub gap: f64,
    /// When the earlier visit ends, s.
    pub from: f64,
    /// When the later visit starts, s.
    pub to: f64,
}

/// The minimum over regions and over pairs of intervals of different robots
/// of `later.start − earlier.end`; `makespan` when no region is used by two
/// robots. `intervals` must be grouped by region.
pub fn slack_of(intervals: &[Interval], makespan: f64) -> f64 {
    let mut best = f64::INFINITY;
    let mut i = 0;
    while i < intervals.len() {
        let region = intervals[i].0;
        let mut j = i;
        while j < intervals.len() && intervals[j].0 == region {
            j += 1;
        }
        let group = &intervals[i..j];
        for (a, x) in group.iter().enumerate() {
            for y in &group[a + 1..] {
                if x.1 == y.1 {
                    continue;
                }
                // The earlier visit starts first; on a tie, the one that ends first.
                let x_first = x.2 < y.2 || (x.2 == y.2 && x.3 <= y.3);
                let (earlier, later) = if x_first { (x, y) } else { (y, x) };
                best = best.min(later.2 - earlier.3);
            }
        }
        i = j;
    }
    if best.is_finite() { best } else { makespan }
}

/// For each region, the gaps between consecutive visits of different robots,
/// in time order: what the Gantt chart shows between the bars.
pub fn region_gaps(layout: &Layout, regions: &[BoundaryRegion], intervals: &[Interval]) -> Vec<RegionGap> {
    let mut out = Vec::new();
    for (ri, region) in regions.iter().enumerate() {
        let mut visits: Vec<&Interval> = intervals.iter().filter(|iv| iv.0 == ri).collect();
        visits.sort_by(|a, b| a.2.total_cmp(&b.2));
        for w in visits.windows(2) {
            if w[0].1 != w[1].1 {
                out.push(RegionGap {
                    region: region.id.clone(),
                    earlier: layout.robots[w[0].1].id.clone(),
                    later: layout.robots[w[1].1].id.clone(),
                    gap: w[1].2 - w[0].3,
                    from: w[0].3,
                    to: w[1].2,
                });
            }
        }
    }
    out
}

/// Computes slack with reusable buffers.
pub struct SlackMeter<'l> {
    layout: &'l Layout,
    regions: Vec<BoundaryRegion>,
    spans: Vec<Span>,
    intervals: Vec<Interval>,
}

impl<'l> SlackMeter<'l> {
    /// A meter for `layout`.
    pub fn new(layout: &'l Layout) -> SlackMeter<'l> {
        SlackMeter {
            layout,
            regions: crate::domain::boundary::boundary_regions(layout),
            spans: Vec::new(),
            intervals: Vec::new(),
        }
    }

    /// Simulates `plan` and returns its outcome and slack.
    pub fn measure(&mut self, sim: &mut Simulator<'_>, plan: &Plan) -> Result<(Outcome, f64), SimulationError> {
        let out = sim.timeline(plan, &mut self.spans)?;
        self.intervals.clear();
        occupancy_intervals(self.layout, &self.regions, &self.spans, &mut self.intervals);
        Ok((out, slack_of(&self.intervals, out.makespan)))
    }

    /// The per-region gaps of the last measured plan.
    pub fn gaps(&self) -> Vec<RegionGap> {
        region_gaps(self.layout, &self.regions, &self.intervals)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use serde_json::json;

    /// Band B1 is x in [800, 1200]. R1 at (0,500) approaches its spot weld at
    /// (900,500): it enters the band at x = 800, t = 8, and returns home,
    /// leaving it at t = 9 + 1 = 10: R1 occupies B1 during [8, 10].
    /// R2 at (2000,500) first visits `first`, then its spot weld `second`.
    fn cell(first: [f64; 2], second: [f64; 2]) -> (Layout, Plan) {
        let layout = Layout::from_value(&json!({
            "table": {"width": 2000, "height": 1000},
            "defaults": {"travel_speed": 100, "weld_speed": 10, "descend_time": 0, "sense_time": 0, "ascend_time": 0, "service_time": 0},
            "interference": {"enabled": false},
            "robots": [
                {"id": "R1", "home": [0, 500], "reach": {"min": [0, 0], "max": [1200, 1000]}, "return_home": true},
                {"id": "R2", "home": [2000, 500], "reach": {"min": [800, 0], "max": [2000, 1000]}}
            ],
            "workpieces": [{"id": "P", "origin": [0, 0], "welds": [
                {"id": "W1", "start": [900, 500], "end": [900, 500], "robot": "R1"},
                {"id": "W2", "start": first, "end": first, "robot": "R2"},
                {"id": "W3", "start": second, "end": second, "robot": "R2"}
            ]}]
        }))
        .unwrap();
        (layout, Plan { sequences: vec![vec![0], vec![1, 2]] })
    }

    fn measure(layout: &Layout, plan: &Plan) -> f64 {
        SlackMeter::new(layout).measure(&mut Simulator::new(layout, 0.0), plan).unwrap().1
    }

    #[test]
    fn slack_with_overlap_in_time_is_negative() {
        // R2: (2000,500) -> (2000,600) in 1 s, then -> (1150,500), 855.86 mm,
        // crossing x = 1200 after 800/850 of it: t = 1 + 8.5586 · 0.9412 = 9.055.
        // It is inside while R1 still is (until 10): slack = 9.055 - 10 < 0.
        let (layout, plan) = cell([2000.0, 600.0], [1150.0, 500.0]);
        let enter = 1.0 + 850f64.hypot(100.0) / 100.0 * (800.0 / 850.0);
        let slack = measure(&layout, &plan);
        assert!((slack - (enter - 10.0)).abs() < 1e-9, "{slack} vs {}", enter - 10.0);
        assert!(slack < 0.0);
    }

    #[test]
    fn slack_without_overlap_in_time_is_the_gap() {
        // R2: (2000,500) -> (2000,0) in 5 s, then -> (1100,500), 1029.56 mm,
        // crossing x = 1200 after 800/900 of it: t = 5 + 10.2956 · 0.8889 = 14.152.
        // R1 left at 10: slack = 14.152 - 10 = 4.152.
        let (layout, plan) = cell([2000.0, 0.0], [1100.0, 500.0]);
        let enter = 5.0 + 900f64.hypot(500.0) / 100.0 * (800.0 / 900.0);
        let slack = measure(&layout, &plan);
        assert!((slack - (enter - 10.0)).abs() < 1e-9, "{slack} vs {}", enter - 10.0);
        let mut meter = SlackMeter::new(&layout);
        meter.measure(&mut Simulator::new(&layout, 0.0), &plan).unwrap();
        let gaps = meter.gaps();
        assert_eq!(gaps.len(), 1);
        assert_eq!((gaps[0].earlier.as_str(), gaps[0].later.as_str()), ("R1", "R2"));
    }

    #[test]
    fn slack_is_capped_at_the_makespan_and_takes_the_minimum() {
        assert_eq!(slack_of(&[(0, 0, 8.0, 21.0)], 30.0), 30.0);
        assert_eq!(slack_of(&[(0, 0, 8.0, 21.0), (0, 1, 26.0, 30.0)], 30.0), 5.0);
        let two_regions = [(0, 0, 0.0, 10.0), (0, 1, 12.0, 20.0), (1, 0, 0.0, 10.0), (1, 1, 9.0, 11.0)];
        assert_eq!(slack_of(&two_regions, 30.0), -1.0);
    }
}

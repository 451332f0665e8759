//! Motion templates: the motions of one weld by one robot, with their start
//! regions, built once and copied at every load.
//!
//! A robot with a service position ends every weld there, so each weld after
//! its first starts from that position and expands to the same motions
//! (approach, descend, sense, weld, ascend, retreat, service) whatever came
//! before. When the approach moves, the block's start regions are fixed too:
//! a static motion stands along the heading of the last move before it, and
//! inside the block that is the approach or the weld. Loading such a weld is
//! then a copy of the block, computed bit for bit as the expansion computes
//! it. The first weld (from home), the return home, a robot without a service
//! position and a weld whose approach does not move are expanded as before.

use crate::domain::geometry::{Aabb, Region, Vec2};
use crate::domain::layout::{Layout, RobotIndex, WeldIndex};
use crate::domain::motion::{Motion, append_motions, start_regions_from};

/// Not built yet.
const UNBUILT: u32 = u32::MAX;
/// Built, and not a template: its approach does not move.
const EXPANDED: u32 = u32::MAX - 1;

/// The templates built so far for one layout, per robot and weld.
#[derive(Debug, Default)]
pub(super) struct Templates {
    /// Per robot (empty until first asked): per weld, the index of its block
    /// in `blocks`, or [`UNBUILT`] or [`EXPANDED`].
    index: Vec<Vec<u32>>,
    /// Each block's first motion in `motions` and `regions`, and its length.
    blocks: Vec<(u32, u32)>,
    motions: Vec<Motion>,
    regions: Vec<(Region, Aabb)>,
}

/// A motion's start region with its bounding box, as the event loop reads it.
#[inline]
pub(super) fn with_bounds(region: Region) -> (Region, Aabb) {
    (region, region.aabb())
}

impl Templates {
    /// Room for the robots of `layout`.
    pub(super) fn new(layout: &Layout) -> Templates {
        Templates { index: vec![Vec::new(); layout.robots.len()], ..Templates::default() }
    }

    /// Appends robot `r`'s motions for weld `w`, done from its service
    /// position `service` after an earlier weld, and their start regions;
    /// `motions` and `regions` end at that service position. The same values as
    /// [`append_motions`] and [`start_regions_from`] give there.
    pub(super) fn append_after_service(
        &mut self,
        layout: &Layout,
        (r, service): (RobotIndex, Vec2),
        w: WeldIndex,
        deltas: (f64, f64),
        motions: &mut Vec<Motion>,
        regions: &mut Vec<(Region, Aabb)>,
    ) {
        if self.index[r].is_empty() {
            self.index[r] = vec![UNBUILT; layout.welds.len()];
        }
        let mut block = self.index[r][w];
        if block == UNBUILT {
            let at = self.motions.len();
            append_motions(layout, r, service, &[w], false, &mut self.motions);
            block = if self.motions.get(at).is_some_and(Motion::is_move) {
                let (d1, d2) = deltas;
                let built = &self.motions[at..];
                self.regions.extend(start_regions_from(built[0].axis, built, d1, d2).map(with_bounds));
                self.blocks.push((at as u32, built.len() as u32));
                (self.blocks.len() - 1) as u32
            } else {
                self.motions.truncate(at);
                EXPANDED
            };
            self.index[r][w] = block;
        }
        if block == EXPANDED {
            expand(layout, (r, service), w, deltas, motions, regions);
            return;
        }
        let (start, len) = self.blocks[block as usize];
        let range = start as usize..(start + len) as usize;
        motions.extend_from_slice(&self.motions[range.clone()]);
        regions.extend_from_slice(&self.regions[range]);
    }
}

/// The expansion of weld `w` from the service position, where `motions`
/// end, without a template: its static motions before the first move stand
/// along the last heading.
fn expand(
    layout: &Layout,
    (r, service): (RobotIndex, Vec2),
    w: WeldIndex,
    (d1, d2): (f64, f64),
    motions: &mut Vec<Motion>,
    regions: &mut Vec<(Region, Aabb)>,
) {
    let heading = motions.iter().rev().find(|m| m.is_move()).map_or(Vec2::UNIT_X, |m| m.axis);
    let at = motions.len();
    append_motions(layout, r, service, &[w], false, motions);
    regions.extend(start_regions_from(heading, &motions[at..], d1, d2).map(with_bounds));
}

#[cfg(test)]
mod tests {
    use rand::seq::SliceRandom;
    use rand::{RngExt, SeedableRng};
    use serde_json::json;

    use super::super::Simulator;
    use crate::domain::examples::example;
    use crate::domain::layout::Layout;
    use crate::domain::motion::{build_motions, start_regions};
    use crate::domain::optimizer::operators::GaRng;

    /// Loads `seq` for robot `r` and compares its motions and start regions
    /// with the plain expansion's, bit for bit.
    fn loads_like_the_expansion(sim: &mut Simulator<'_>, r: usize, seq: &[usize]) {
        sim.load_robot(r, seq);
        let mut motions = Vec::new();
        build_motions(sim.layout, r, seq, &mut motions);
        let regions: Vec<_> =
            start_regions(&motions, sim.delta_along, sim.delta_across).map(|g| (g, g.aabb())).collect();
        assert_eq!(sim.motions[r], motions, "robot {r}, {seq:?}");
        assert_eq!(sim.regions[r], regions, "robot {r}, {seq:?}");
    }

    #[test]
    fn templates_give_the_expansion_of_every_sequence() {
        let (layout, naive) = example("trans-panel.json", "trans-panel.plan.json");
        let mut sim = Simulator::new(&layout, 0.0);
        let mut rng = GaRng::seed_from_u64(7);
        for _ in 0..200 {
            for (r, seq) in naive.sequences.iter().enumerate() {
                let mut seq = seq.clone();
                seq.shuffle(&mut rng);
                seq.truncate(rng.random_range(0..=seq.len()));
                loads_like_the_expansion(&mut sim, r, &seq);
            }
        }
    }

    #[test]
    fn welds_that_start_or_end_at_the_service_position_and_spot_welds_load_like_the_expansion() {
        // W1 starts at the service position (its approach from there does
        // not move), W2 ends there (no retreat), W3 is a spot weld; R1 has no
        // service position and R2 does not return home.
        let layout = Layout::from_value(&json!({
            "name": "edges",
            "table": {"width": 2000, "height": 1000},
            "defaults": {"travel_speed": 100, "weld_speed": 10, "descend_time": 1, "sense_time": 1, "ascend_time": 1, "service_time": 1},
            "interference": {"delta_along": 100, "delta_across": 100},
            "robots": [
                {"id": "R1", "home": [0, 0], "reach": {"min": [0, 0], "max": [2000, 1000]}},
                {"id": "R2", "home": [2000, 0], "reach": {"min": [0, 0], "max": [2000, 1000]}, "service_position": [1000, 500], "return_home": false},
                {"id": "R3", "home": [2000, 1000], "reach": {"min": [0, 0], "max": [2000, 1000]}, "service_position": [1000, 500]}
            ],
            "workpieces": [
                {"id": "P1", "origin": [0, 0], "welds": [
                    {"id": "W1", "start": [1000, 500], "end": [1300, 500]},
                    {"id": "W2", "start": [700, 200], "end": [1000, 500]},
                    {"id": "W3", "start": [1500, 800], "end": [1500, 800]},
                    {"id": "W4", "start": [300, 900], "end": [300, 100]}
                ]}
            ]
        }))
        .unwrap();
        let mut sim = Simulator::new(&layout, 0.0);
        let orders = [vec![0, 1, 2, 3], vec![3, 0, 0, 1], vec![1, 0, 2], vec![2, 0], vec![0], vec![], vec![3, 2, 1, 0]];
        for r in 0..3 {
            for seq in &orders {
                loads_like_the_expansion(&mut sim, r, seq);
            }
        }
    }
}

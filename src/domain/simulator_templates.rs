//! Motion templates: the motions of one weld by one robot, built once and
//! copied at every load.
//!
//! A robot with a service position ends every weld there, so each weld after
//! its first starts from that position and expands to the same motions
//! (approach, descend, sense, weld, ascend, retreat, service) whatever came
//! before. Loading such a weld is then a copy of its block, the motions the
//! expansion gives, bit for bit. (Start regions are not stored: the event loop
//! derives each from its motion and the robot's heading.) The first weld
//! (from home), the return home and a robot without a service position are
//! expanded as before.

use crate::domain::geometry::Vec2;
use crate::domain::layout::{Layout, RobotIndex, WeldIndex};
use crate::domain::motion::{Motion, append_motions};

/// Not built yet.
const UNBUILT: u32 = u32::MAX;

/// The templates built so far for one layout, per robot and weld.
#[derive(Debug, Default)]
pub(super) struct Templates {
    /// Per robot (empty until first asked): per weld, the index of its block
    /// in `blocks`, or [`UNBUILT`].
    index: Vec<Vec<u32>>,
    /// Each block's first motion in `motions`, and its length.
    blocks: Vec<(u32, u32)>,
    motions: Vec<Motion>,
}

impl Templates {
    /// Room for the robots of `layout`.
    pub(super) fn new(layout: &Layout) -> Templates {
        Templates { index: vec![Vec::new(); layout.robots.len()], ..Templates::default() }
    }

    /// Appends robot `r`'s motions for weld `w`, done from its service
    /// position `service` after an earlier weld, to `motions`, which end at
    /// that service position: the motions [`append_motions`] gives there.
    pub(super) fn append_after_service(
        &mut self,
        layout: &Layout,
        (r, service): (RobotIndex, Vec2),
        w: WeldIndex,
        motions: &mut Vec<Motion>,
    ) {
        if self.index[r].is_empty() {
            self.index[r] = vec![UNBUILT; layout.welds.len()];
        }
        let mut block = self.index[r][w];
        if block == UNBUILT {
            let at = self.motions.len();
            append_motions(layout, r, service, &[w], false, &mut self.motions);
            self.blocks.push((at as u32, (self.motions.len() - at) as u32));
            block = (self.blocks.len() - 1) as u32;
            self.index[r][w] = block;
        }
        let (start, len) = self.blocks[block as usize];
        motions.extend_from_slice(&self.motions[start as usize..(start + len) as usize]);
    }
}

#[cfg(test)]
pub(super) mod tests {
    use rand::seq::SliceRandom;
    use rand::{RngExt, SeedableRng};
    use serde_json::json;

    use super::super::Simulator;
    use crate::domain::examples::example;
    use crate::domain::layout::Layout;
    use crate::domain::motion::build_motions;
    use crate::domain::optimizer::operators::GaRng;

    /// Loads `seq` for robot `r` and compares its motions with the plain
    /// expansion's, bit for bit.
    fn loads_like_the_expansion(sim: &mut Simulator<'_>, r: usize, seq: &[usize]) {
        sim.load_robot(r, seq);
        let mut motions = Vec::new();
        build_motions(sim.layout, r, seq, &mut motions);
        assert_eq!(sim.motions[r], motions, "robot {r}, {seq:?}");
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

    /// W1 starts at the service position (its approach from there does not
    /// move), W2 ends there (no retreat), W3 is a spot weld; R1 has no
    /// service position and R2 does not return home.
    pub(in crate::domain::simulator) fn edges() -> Layout {
        Layout::from_value(&json!({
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
        .unwrap()
    }

    #[test]
    fn welds_that_start_or_end_at_the_service_position_and_spot_welds_load_like_the_expansion() {
        let layout = edges();
        let mut sim = Simulator::new(&layout, 0.0);
        let orders = [vec![0, 1, 2, 3], vec![3, 0, 0, 1], vec![1, 0, 2], vec![2, 0], vec![0], vec![], vec![3, 2, 1, 0]];
        for r in 0..3 {
            for seq in &orders {
                loads_like_the_expansion(&mut sim, r, seq);
            }
        }
    }
}

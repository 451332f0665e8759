//! Motion templates: the motions of one weld by one robot, built once and
//! copied at every load.
//!
//! A robot with a service position ends every weld there, so each weld after
//! its first starts from that position and expands to the same motions
//! (approach, descend, sense, weld, ascend, retreat, service) whatever came
//! before; its first weld starts from home, and its return home from the
//! service position. So every robot with a service position loads as copies
//! of blocks: its first weld's block from home, one block per later weld from
//! the service position, and its return's block, the motions the expansion
//! gives, bit for bit. (Start regions are not stored: the event loop derives
//! each from its motion and the robot's heading.) A robot without a service
//! position is expanded as before.

use super::step::Step;
use crate::domain::geometry::Vec2;
use crate::domain::layout::{Layout, RobotIndex, WeldIndex};
use crate::domain::motion::{Motion, append_motions};

/// Not built yet.
const UNBUILT: u32 = u32::MAX;

/// The templates built so far for one layout, per robot and weld.
#[derive(Debug, Default)]
pub(super) struct Templates {
    /// Per robot (empty until first asked): per weld, the index in `blocks`
    /// of its block from the service position, or [`UNBUILT`].
    after_service: Vec<Vec<u32>>,
    /// The same for the block of a first weld, from home.
    from_home: Vec<Vec<u32>>,
    /// Per robot, the block of its return home from the service position.
    return_home: Vec<u32>,
    /// Each block's first step in `steps`, and its length.
    blocks: Vec<(u32, u32)>,
    steps: Vec<Step>,
    /// The expansion of the block being built (a buffer kept for reuse).
    expansion: Vec<Motion>,
}

impl Templates {
    /// Room for the robots of `layout`.
    pub(super) fn new(layout: &Layout) -> Templates {
        let n = layout.robots.len();
        Templates {
            after_service: vec![Vec::new(); n],
            from_home: vec![Vec::new(); n],
            return_home: vec![UNBUILT; n],
            ..Templates::default()
        }
    }

    /// Builds the block of robot `r`'s motions from `from` for `welds` (one
    /// weld or none), with the return home when `finish`, and returns its index.
    fn build(&mut self, layout: &Layout, r: RobotIndex, from: Vec2, welds: &[WeldIndex], finish: bool) -> u32 {
        let at = self.steps.len();
        self.expansion.clear();
        append_motions(layout, r, from, welds, finish, &mut self.expansion);
        self.steps.extend(self.expansion.iter().map(Step::of));
        self.blocks.push((at as u32, (self.steps.len() - at) as u32));
        (self.blocks.len() - 1) as u32
    }

    /// The block of weld `w` done from `from`: home for a first weld (`home`),
    /// else the service position. Built when missing.
    #[inline]
    fn weld_block(&mut self, layout: &Layout, r: RobotIndex, from: Vec2, w: WeldIndex, home: bool) -> u32 {
        let index = if home { &mut self.from_home[r] } else { &mut self.after_service[r] };
        if index.is_empty() {
            *index = vec![UNBUILT; layout.welds.len()];
        }
        let block = index[w];
        if block != UNBUILT {
            return block;
        }
        let block = self.build(layout, r, from, &[w], false);
        let index = if home { &mut self.from_home[r] } else { &mut self.after_service[r] };
        index[w] = block;
        block
    }

    /// Replaces `motions` with robot `r`'s steps for `seq`, `r` having the
    /// service position `service`: the motions
    /// [`crate::domain::motion::build_motions`] gives, copied from blocks.
    /// `motions` holds the steps this loaded for a sequence whose first
    /// `kept` welds are those of `seq` (0 when it holds anything else): their
    /// blocks stay where they are, and only the rest is copied. A search's
    /// candidates mostly change a sequence late, so this copies a fraction.
    pub(super) fn load(
        &mut self,
        layout: &Layout,
        (r, service): (RobotIndex, Vec2),
        seq: &[WeldIndex],
        kept: usize,
        motions: &mut Vec<Step>,
    ) {
        let kept = kept.min(seq.len());
        let home = layout.robots[r].home;
        // The steps of the first `kept` welds' blocks.
        let mut keep = 0;
        for (i, &w) in seq[..kept].iter().enumerate() {
            let block = if i == 0 {
                self.weld_block(layout, r, home, w, true)
            } else {
                self.weld_block(layout, r, service, w, false)
            };
            keep += self.blocks[block as usize].1 as usize;
        }
        debug_assert!(keep <= motions.len());
        motions.truncate(keep);
        if seq.is_empty() {
            return;
        }
        for (i, &w) in seq.iter().enumerate().skip(kept) {
            let block = if i == 0 {
                self.weld_block(layout, r, home, w, true)
            } else {
                self.weld_block(layout, r, service, w, false)
            };
            self.copy(block, motions);
        }
        if self.return_home[r] == UNBUILT {
            self.return_home[r] = self.build(layout, r, service, &[], true);
        }
        self.copy(self.return_home[r], motions);
    }

    #[inline]
    fn copy(&self, block: u32, motions: &mut Vec<Step>) {
        let (start, len) = self.blocks[block as usize];
        motions.extend_from_slice(&self.steps[start as usize..(start + len) as usize]);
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
        sim.load_robot(r, seq, 0);
        let mut motions = Vec::new();
        build_motions(sim.layout, r, seq, &mut motions);
        assert_eq!(sim.loaded_motions(r), motions, "robot {r}, {seq:?}");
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
    fn a_sequence_loaded_over_one_it_begins_like_gives_the_expansion() {
        let (layout, naive) = example("trans-panel.json", "trans-panel.plan.json");
        let mut sim = Simulator::new(&layout, 0.0);
        let mut rng = GaRng::seed_from_u64(11);
        let mut plan = naive.clone();
        for _ in 0..300 {
            // Each robot keeps a random prefix of what was loaded last, and
            // some of the rest of its welds follow in a random order.
            for (r, seq) in plan.sequences.iter_mut().enumerate() {
                let keep = rng.random_range(0..=seq.len());
                let mut rest: Vec<usize> =
                    naive.sequences[r].iter().copied().filter(|w| !seq[..keep].contains(w)).collect();
                rest.shuffle(&mut rng);
                rest.truncate(rng.random_range(0..=rest.len()));
                seq.truncate(keep);
                seq.extend(rest);
            }
            sim.load_changed(&plan).unwrap();
            for (r, seq) in plan.sequences.iter().enumerate() {
                let mut motions = Vec::new();
                build_motions(sim.layout, r, seq, &mut motions);
                assert_eq!(sim.loaded_motions(r), motions, "robot {r}, {seq:?}");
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

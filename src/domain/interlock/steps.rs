//! A robot's steps and the regions they occupy.
//!
//! A robot's steps are exactly the simulator's motions, in order, with the
//! zero-duration ones skipped (the same list as a trace's `motions`).
//! A step's region is its region at its start: it contains every later,
//! shrinking region of the step and the robot's standing region after it.
//! A step occupies its region from its start until the robot's next step
//! starts; before its first step a robot occupies its home rectangle, and a
//! parked robot occupies its last step's standing region for ever.

use crate::domain::geometry::{Aabb, Region, Vec2, regions_interfere, sweep_clear_fraction};
use crate::domain::layout::{Layout, RobotIndex};
use crate::domain::motion::{Motion, build_motions, start_regions_from};
use crate::domain::plan::Plan;

/// One step: a motion with its region at its start.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Step {
    /// The motion, with its nominal duration.
    pub motion: Motion,
    /// The region at the step's start.
    pub region: Region,
    /// The bounding box of `region`.
    pub bounds: Aabb,
}

/// Every robot's steps and home rectangle for one plan on one layout.
#[derive(Debug, Clone, PartialEq)]
pub struct Steps {
    /// `robots[r]` is robot `r`'s steps, in order.
    pub robots: Vec<Vec<Step>>,
    /// Each robot's region before its first step: ±δ1 along (1, 0), ±δ2 across its home.
    pub homes: Vec<Region>,
    /// δ1, mm.
    pub delta_along: f64,
    /// δ2, mm.
    pub delta_across: f64,
}

impl Steps {
    /// Expands `plan` into every robot's steps.
    pub fn new(layout: &Layout, plan: &Plan) -> Steps {
        let (d1, d2) = (layout.interference.delta_along, layout.interference.delta_across);
        let mut motions = Vec::new();
        let robots = (0..layout.robots.len())
            .map(|r| {
                let sequence = plan.sequences.get(r).map_or(&[][..], Vec::as_slice);
                // From a start state, the simulator's motions from t0 (steps count from 0 there).
                let heading = match &layout.start {
                    Some(start) => {
                        start.motions(layout, r, sequence, &mut motions);
                        start.heading(r)
                    }
                    None => {
                        build_motions(layout, r, sequence, &mut motions);
                        Vec2::UNIT_X
                    }
                };
                motions
                    .iter()
                    .zip(start_regions_from(heading, &motions, d1, d2))
                    .map(|(&motion, region)| Step { motion, region, bounds: region.aabb() })
                    .collect()
            })
            .collect();
        let homes = (0..layout.robots.len())
            .map(|r| match &layout.start {
                Some(start) => start.region_at_t0(r, d1, d2),
                None => Region::stationary(layout.robots[r].home, Vec2::UNIT_X, d1, d2),
            })
            .collect();
        Steps { robots, homes, delta_along: d1, delta_across: d2 }
    }

    /// The number of steps of robot `r`.
    pub fn len(&self, r: RobotIndex) -> usize {
        self.robots[r].len()
    }

    /// The total number of steps.
    pub fn total(&self) -> usize {
        self.robots.iter().map(Vec::len).sum()
    }

    /// The region of step `s` of robot `r` once the robot has reached
    /// fraction `progress` of it: the shrinking sweep of a move, the fixed
    /// region of a static step.
    pub fn region_at(&self, r: RobotIndex, s: usize, progress: f64) -> Region {
        let step = &self.robots[r][s];
        let m = &step.motion;
        if m.is_move() {
            Region::sweep(m.from.lerp(m.to, progress), m.to, m.axis, self.delta_along, self.delta_across)
        } else {
            step.region
        }
    }

    /// The smallest fraction of move `s` of robot `r`, at most `limit`, from
    /// which its region no longer interferes with `other`: the simulator's
    /// closed-form clear time, then advanced until the interference test
    /// itself agrees. Returns `limit` if the region has not cleared by then.
    pub fn clear_progress(&self, r: RobotIndex, s: usize, other: &Region, limit: f64) -> f64 {
        let m = &self.robots[r][s].motion;
        let estimate = sweep_clear_fraction(m.from, m.to, m.axis, self.delta_along, self.delta_across, other);
        let mut p = estimate.min(limit);
        let mut step = (p * f64::EPSILON).max(f64::EPSILON * f64::EPSILON);
        while p < limit && regions_interfere(other, &self.region_at(r, s, p)) {
            p += step;
            step *= 2.0;
        }
        p.min(limit)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::domain::geometry::penetration_depth;
    use crate::domain::motion::MotionKind;

    fn tiny_wait() -> (Layout, Plan) {
        let dir = env!("CARGO_MANIFEST_DIR");
        let read = |n: &str| std::fs::read_to_string(format!("{dir}/examples/{n}")).unwrap();
        let layout = Layout::from_json_str(&read("tiny-wait.json")).unwrap();
        let plan = Plan::from_json_str(&layout, &read("tiny-wait.plan.json")).unwrap();
        (layout, plan)
    }

    #[test]
    fn steps_are_the_non_zero_motions_with_their_start_regions() {
        let (layout, plan) = tiny_wait();
        let steps = Steps::new(&layout, &plan);
        // Spot welds with zero static times: each robot only approaches.
        assert_eq!(steps.len(0), 1);
        assert_eq!(steps.len(1), 1);
        let a = &steps.robots[0][0];
        assert_eq!(a.motion.kind, MotionKind::Approach);
        // R1 moves from (0, 0) to (1000, 0): the region spans x from -100 to 1100.
        assert!((a.bounds.min.x + 100.0).abs() < 1e-9 && (a.bounds.max.x - 1100.0).abs() < 1e-9);
        assert_eq!(steps.homes[1].center, Vec2::new(300.0, 400.0));
    }

    #[test]
    fn the_clear_progress_is_where_the_test_first_reports_no_interference() {
        let (layout, plan) = tiny_wait();
        let steps = Steps::new(&layout, &plan);
        // R2's approach region against R1's move along y = 0: R1's rear edge
        // must pass x = 300 + 100 + 100, i.e. half of its 1000 mm path.
        let other = steps.robots[1][0].region;
        let p = steps.clear_progress(0, 0, &other, 1.0);
        assert!((p - 0.5).abs() < 1e-8, "{p}");
        assert!(!regions_interfere(&other, &steps.region_at(0, 0, p)));
        let before = steps.region_at(0, 0, p - 1e-7);
        assert!(penetration_depth(&other, &before) > 1e-6);
        // With a limit below the clear point, the limit is returned.
        assert_eq!(steps.clear_progress(0, 0, &other, 0.25), 0.25);
    }
}

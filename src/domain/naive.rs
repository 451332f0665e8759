//! The naive plan, the baseline every optimized plan is compared with: each
//! weld goes to the reachable robot whose home is nearest the weld's midpoint
//! (ties by layout order), and each robot welds in nearest-neighbour order
//! from its home.

use super::geometry::{Vec2, distance};
use super::layout::{Layout, RobotIndex, WeldIndex};
use super::plan::Plan;

/// The robot the naive rule assigns weld `w` to: its pin, else the reachable
/// robot whose home is nearest the weld's midpoint, the first in layout order on a tie.
pub fn nearest_home_robot(layout: &Layout, w: WeldIndex) -> RobotIndex {
    let weld = &layout.welds[w];
    let mid = weld.midpoint();
    let mut best = weld.candidates()[0];
    let mut best_d = distance(layout.robots[best].home, mid);
    for &r in &weld.candidates()[1..] {
        let d = distance(layout.robots[r].home, mid);
        if d < best_d {
            best = r;
            best_d = d;
        }
    }
    best
}

/// Orders `welds` for robot `r` by repeatedly taking the weld whose start is
/// nearest the robot's current position (ties by layout order). After a weld
/// the robot stands at its service position, or at the weld's end.
pub fn nearest_neighbour_order(layout: &Layout, r: RobotIndex, welds: &[WeldIndex]) -> Vec<WeldIndex> {
    let mut left: Vec<WeldIndex> = welds.to_vec();
    left.sort_unstable();
    let mut order = Vec::with_capacity(left.len());
    let mut pos: Vec2 = layout.robots[r].home;
    while !left.is_empty() {
        let mut best = 0;
        let mut best_d = f64::INFINITY;
        for (i, &w) in left.iter().enumerate() {
            let d = distance(pos, layout.welds[w].start);
            if d < best_d {
                best = i;
                best_d = d;
            }
        }
        let w = left.remove(best);
        pos = layout.position_after(r, w);
        order.push(w);
    }
    order
}

/// The naive plan for `layout`.
pub fn naive_plan(layout: &Layout) -> Plan {
    let mut assigned: Vec<Vec<WeldIndex>> = vec![Vec::new(); layout.robots.len()];
    for w in 0..layout.welds.len() {
        assigned[nearest_home_robot(layout, w)].push(w);
    }
    let sequences = assigned.iter().enumerate().map(|(r, ws)| nearest_neighbour_order(layout, r, ws)).collect();
    Plan { sequences }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::domain::layout::tests::two_robot_doc;

    #[test]
    fn naive_plan_is_valid_and_follows_the_rules() {
        let layout = Layout::from_value(&two_robot_doc()).unwrap();
        let plan = naive_plan(&layout);
        plan.validate(&layout).unwrap();
        // W1 only R1 reaches; W2 is pinned to R2; W3 only R2 reaches. From R2's
        // home (2000, 0), W3 starts 707 mm away and W2 1208 mm, so W3 comes first.
        assert_eq!(plan.sequences, vec![vec![0], vec![2, 1]]);
    }
}

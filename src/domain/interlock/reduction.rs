//! Exact transitive reduction of the interlocks.
//!
//! In processing order, G(k, i) is what robot k's step i guarantees about
//! every robot once it starts:
//!
//! G(k, i) = G(k, i−1) ⊔ {k: (i−1, 1)} ⊔ ⨆ over its dependencies (m, s, p) of (G(m, s) ⊔ {m: (s, p)}).
//!
//! A dependency (m, s, p) is dropped only if the other terms already give
//! m ≥ (s, p). Progress is compared exactly: reaching (s, p) never implies
//! (s, p′) for p′ > p. Whatever a dropped dependency's own G adds is then
//! implied too (a guarantee m ≥ (s, p) always comes with G(m, s)), so G is
//! the same with or without the dropped terms, and dropping one at a time is
//! exact.

use super::latch::{Guarantee, Latch, Position};
use crate::domain::layout::RobotIndex;

/// Drops every implied latch from `wait_for`, visiting steps in `order`.
pub fn reduce(order: &[(RobotIndex, usize)], wait_for: &mut [Vec<Vec<Latch>>], robots: usize) {
    let mut g: Vec<Vec<Guarantee>> = wait_for.iter().map(|steps| Vec::with_capacity(steps.len())).collect();
    let mut terms: Vec<Guarantee> = Vec::new();
    for &(k, i) in order {
        let mut base = match i.checked_sub(1) {
            Some(prev) => {
                let mut b = g[k][prev].clone();
                b.add(k, Position { step: prev, progress: 1.0 });
                b
            }
            None => Guarantee::none(robots),
        };
        terms.clear();
        for latch in &wait_for[k][i] {
            let mut t = g[latch.robot][latch.at.step].clone();
            t.add(latch.robot, latch.at);
            terms.push(t);
        }
        let mut keep = vec![true; terms.len()];
        for d in 0..terms.len() {
            let mut others = base.clone();
            for (e, t) in terms.iter().enumerate() {
                if e != d && keep[e] {
                    others.join(t);
                }
            }
            keep[d] = !others.implies(&wait_for[k][i][d]);
        }
        for t in &terms {
            base.join(t);
        }
        g[k].push(base);
        let mut flags = keep.iter();
        wait_for[k][i].retain(|_| flags.next().copied().unwrap_or(true));
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn latch(robot: RobotIndex, step: usize, progress: f64) -> Latch {
        Latch { robot, at: Position { step, progress } }
    }

    #[test]
    fn a_latch_implied_through_another_robot_is_dropped() {
        // R0 step 0; R1 step 0 waits for R0 (0, 1); R2 step 0 waits for R0 (0, 0.5) and R1 (0, 0).
        let order = [(0, 0), (1, 0), (2, 0)];
        let mut wait_for =
            vec![vec![vec![]], vec![vec![latch(0, 0, 1.0)]], vec![vec![latch(0, 0, 0.5), latch(1, 0, 0.0)]]];
        reduce(&order, &mut wait_for, 3);
        assert_eq!(wait_for[1][0], vec![latch(0, 0, 1.0)]);
        assert_eq!(wait_for[2][0], vec![latch(1, 0, 0.0)]);
    }

    #[test]
    fn more_progress_is_never_implied_by_less() {
        // R2 waits for R0 (0, 0.75), but R1 only guarantees R0 (0, 0.5): both stay.
        let order = [(0, 0), (1, 0), (2, 0)];
        let mut wait_for =
            vec![vec![vec![]], vec![vec![latch(0, 0, 0.5)]], vec![vec![latch(0, 0, 0.75), latch(1, 0, 0.0)]]];
        reduce(&order, &mut wait_for, 3);
        assert_eq!(wait_for[2][0].len(), 2);
    }

    #[test]
    fn the_own_previous_step_carries_its_guarantees() {
        // R1 step 0 waits for R0 (1, 0); R1 step 1 waits for R0 (0, 1): implied by step 0's wait.
        let order = [(0, 0), (0, 1), (1, 0), (1, 1)];
        let mut wait_for = vec![vec![vec![], vec![]], vec![vec![latch(0, 1, 0.0)], vec![latch(0, 0, 1.0)]]];
        reduce(&order, &mut wait_for, 2);
        assert_eq!(wait_for[1][0].len(), 1);
        assert!(wait_for[1][1].is_empty());
    }
}

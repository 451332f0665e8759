//! Progress latches and what a step's start guarantees about every robot.
//!
//! `{robot: i, step: s, progress: p}` holds once robot i has reached at
//! least fraction p of its step s, or any later step. (s, 1) means "s is
//! finished"; (s + 1, 0) means "s + 1 has started", which is later. Reaching
//! (s, p) never implies (s, p′) for p′ > p.

use std::cmp::Ordering;

use crate::domain::layout::RobotIndex;

/// A point in one robot's progress: a step index and the fraction of it.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Position {
    /// The step, 0-based in the robot's list.
    pub step: usize,
    /// The fraction of the step reached, in [0, 1].
    pub progress: f64,
}

impl Position {
    /// Lexicographic order on (step, progress): (s + 1, 0) > (s, 1).
    pub fn compare(&self, other: &Position) -> Ordering {
        self.step.cmp(&other.step).then(self.progress.total_cmp(&other.progress))
    }

    /// At least as far as `other`.
    pub fn reaches(&self, other: &Position) -> bool {
        self.compare(other) != Ordering::Less
    }

    /// The later of the two.
    pub fn max(self, other: Position) -> Position {
        if other.compare(&self) == Ordering::Greater { other } else { self }
    }
}

/// An interlock: holds once `robot` has reached `at`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Latch {
    /// The robot waited for.
    pub robot: RobotIndex,
    /// How far it must have got.
    pub at: Position,
}

/// What is known about every robot once some step has started: for each
/// robot, the furthest position it is guaranteed to have reached, if any.
#[derive(Debug, Clone, PartialEq)]
pub struct Guarantee(pub Vec<Option<Position>>);

impl Guarantee {
    /// Nothing known about any of `robots` robots.
    pub fn none(robots: usize) -> Guarantee {
        Guarantee(vec![None; robots])
    }

    /// Adds the knowledge that `robot` has reached `at`.
    pub fn add(&mut self, robot: RobotIndex, at: Position) {
        let slot = &mut self.0[robot];
        *slot = Some(slot.map_or(at, |p| p.max(at)));
    }

    /// The join: everything either knows.
    pub fn join(&mut self, other: &Guarantee) {
        for (r, p) in other.0.iter().enumerate() {
            if let Some(p) = p {
                self.add(r, *p);
            }
        }
    }

    /// Whether the latch is known to hold.
    pub fn implies(&self, latch: &Latch) -> bool {
        self.0[latch.robot].is_some_and(|p| p.reaches(&latch.at))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn at(step: usize, progress: f64) -> Position {
        Position { step, progress }
    }

    #[test]
    fn a_later_step_beats_any_progress_of_an_earlier_one() {
        assert!(at(4, 0.0).reaches(&at(3, 1.0)));
        assert!(!at(3, 1.0).reaches(&at(4, 0.0)));
        assert!(at(3, 0.5).reaches(&at(3, 0.5)));
        assert!(!at(3, 0.5).reaches(&at(3, 0.50000001)));
        assert_eq!(at(3, 1.0).max(at(4, 0.0)), at(4, 0.0));
    }

    #[test]
    fn guarantees_join_per_robot_and_never_round_progress_up() {
        let mut g = Guarantee::none(3);
        g.add(1, at(2, 0.25));
        let mut h = Guarantee::none(3);
        h.add(1, at(2, 0.5));
        h.add(2, at(0, 0.0));
        g.join(&h);
        assert_eq!(g.0, vec![None, Some(at(2, 0.5)), Some(at(0, 0.0))]);
        assert!(g.implies(&Latch { robot: 1, at: at(2, 0.5) }));
        assert!(g.implies(&Latch { robot: 1, at: at(1, 1.0) }));
        assert!(!g.implies(&Latch { robot: 1, at: at(2, 0.75) }));
        assert!(!g.implies(&Latch { robot: 0, at: at(0, 0.0) }));
    }
}

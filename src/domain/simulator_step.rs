//! The motions as the event loop holds them: [`Step`], a [`Motion`] without
//! its start point.
//!
//! A robot's motions follow each other: each starts where the one before it
//! ended, and the first where the robot stands when its run begins (home, or
//! its position in a start state). So the start point is always the robot's
//! position when it starts the motion, which the loop keeps in its state,
//! and a step need not carry it: 48 bytes instead of 64, which every load
//! copies and every start reads. [`Step::motion`] gives the motion back, bit
//! for bit, from that position.

use crate::domain::geometry::Vec2;
use crate::domain::layout::WeldIndex;
use crate::domain::motion::{Motion, MotionKind, NO_WELD};

/// One motion of a robot without its start point (see the module's docs).
#[derive(Debug, Clone, Copy, PartialEq)]
pub(super) struct Step {
    /// What the motion does.
    pub kind: MotionKind,
    /// The weld it belongs to, or [`NO_WELD`].
    pub weld: u32,
    /// Position at the end.
    pub to: Vec2,
    /// Unit direction of a move; unused for a static motion.
    pub axis: Vec2,
    /// Duration in seconds, always > 0.
    pub duration: f64,
}

impl Step {
    /// A placeholder for no step.
    pub const NONE: Step = Step {
        kind: MotionKind::Return,
        weld: NO_WELD,
        to: Vec2 { x: 0.0, y: 0.0 },
        axis: Vec2::UNIT_X,
        duration: 0.0,
    };

    /// `m` without its start point.
    #[inline]
    pub fn of(m: &Motion) -> Step {
        Step { kind: m.kind, weld: m.weld, to: m.to, axis: m.axis, duration: m.duration }
    }

    /// The motion this step makes from `from`, where its robot stands.
    #[inline(always)]
    pub fn motion(&self, from: Vec2) -> Motion {
        Motion { kind: self.kind, weld: self.weld, from, to: self.to, axis: self.axis, duration: self.duration }
    }

    /// Whether the robot moves during this step.
    #[inline(always)]
    pub fn is_move(&self) -> bool {
        self.kind.is_move()
    }

    /// The weld index, if the step belongs to one.
    pub fn weld_index(&self) -> Option<WeldIndex> {
        (self.weld != NO_WELD).then_some(self.weld as WeldIndex)
    }
}

/// Replaces `steps` with `motions` without their start points.
pub(super) fn steps_of(motions: &[Motion], steps: &mut Vec<Step>) {
    steps.clear();
    steps.extend(motions.iter().map(Step::of));
}

/// The motions `steps` make for a robot that stands at `from` before the
/// first: each starts where the one before it ended.
pub(super) fn motions_of(from: Vec2, steps: &[Step]) -> impl Iterator<Item = Motion> + '_ {
    steps.iter().scan(from, |at, s| {
        let m = s.motion(*at);
        *at = s.to;
        Some(m)
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::domain::examples::example;
    use crate::domain::motion::build_motions;

    #[test]
    fn a_step_is_smaller_than_a_motion_and_gives_it_back() {
        assert_eq!(size_of::<Step>(), 48);
        let (layout, naive) = example("trans-panel.json", "trans-panel.plan.json");
        for (r, seq) in naive.sequences.iter().enumerate() {
            let mut motions = Vec::new();
            build_motions(&layout, r, seq, &mut motions);
            let mut steps = Vec::new();
            steps_of(&motions, &mut steps);
            let back: Vec<Motion> = motions_of(layout.robots[r].home, &steps).collect();
            assert_eq!(back, motions, "robot {r}");
        }
    }
}

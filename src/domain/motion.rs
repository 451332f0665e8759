//! The basic motions a robot makes for each weld, and how a robot's weld
//! sequence expands into them.

use serde::{Deserialize, Serialize};

use super::geometry::{Region, Vec2, distance};
use super::layout::{Layout, RobotIndex, WeldIndex};

/// The kind of a basic motion, in the order of a weld cycle.
// The moves are numbered first, so that `is_move`, which the simulator asks
// twice per event, is one comparison; `cycle_index` gives the cycle order.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
#[cfg_attr(feature = "openapi", derive(utoipa::ToSchema))]
#[repr(u8)]
pub enum MotionKind {
    /// Move from the current position to the weld start at travel speed.
    Approach = 0,
    /// Lower the torch.
    Descend = 4,
    /// Sense the seam.
    Sense = 5,
    /// Weld from start to end at the weld speed.
    Weld = 1,
    /// Raise the torch.
    Ascend = 6,
    /// Move to the service position at travel speed.
    Retreat = 2,
    /// Wire cut, nozzle cleaning or exchange, torch turn.
    Service = 7,
    /// Move home after the last weld.
    Return = 3,
}

/// The kinds numbered below this are the moves.
const FIRST_STATIC: u8 = 4;

impl MotionKind {
    /// The name used in JSON and CSV.
    pub fn as_str(self) -> &'static str {
        match self {
            MotionKind::Approach => "approach",
            MotionKind::Descend => "descend",
            MotionKind::Sense => "sense",
            MotionKind::Weld => "weld",
            MotionKind::Ascend => "ascend",
            MotionKind::Retreat => "retreat",
            MotionKind::Service => "service",
            MotionKind::Return => "return",
        }
    }

    /// The kind's place in a weld cycle, from 0 (approach) to 7 (return): a
    /// number that stays when the discriminants change, for the drift
    /// scenarios, whose duration factors are drawn from it.
    pub fn cycle_index(self) -> u64 {
        match self {
            MotionKind::Approach => 0,
            MotionKind::Descend => 1,
            MotionKind::Sense => 2,
            MotionKind::Weld => 3,
            MotionKind::Ascend => 4,
            MotionKind::Retreat => 5,
            MotionKind::Service => 6,
            MotionKind::Return => 7,
        }
    }

    /// Whether the motion moves the robot in the xy plane: approach, weld,
    /// retreat and return.
    #[inline]
    pub fn is_move(self) -> bool {
        (self as u8) < FIRST_STATIC
    }
}

/// Marker for "no weld" in [`Motion::weld`].
pub const NO_WELD: u32 = u32::MAX;

/// One executable basic motion with a positive duration.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Motion {
    /// What the motion does.
    pub kind: MotionKind,
    /// The weld it belongs to, or [`NO_WELD`] for `return`.
    pub weld: u32,
    /// Position at the start.
    pub from: Vec2,
    /// Position at the end (equal to `from` for a static motion).
    pub to: Vec2,
    /// Unit direction of a move; unused for a static motion.
    pub axis: Vec2,
    /// Duration in seconds, always > 0.
    pub duration: f64,
}

impl Motion {
    /// Whether the robot moves during this motion.
    #[inline]
    pub fn is_move(&self) -> bool {
        self.kind.is_move()
    }

    /// The weld index, if the motion belongs to one.
    pub fn weld_index(&self) -> Option<WeldIndex> {
        (self.weld != NO_WELD).then_some(self.weld as WeldIndex)
    }
}

/// Appends to `out` a motion of `kind` unless its duration is zero; returns the end position.
fn push_move(out: &mut Vec<Motion>, kind: MotionKind, weld: u32, from: Vec2, to: Vec2, speed: f64) -> Vec2 {
    let length = distance(from, to);
    let duration = length / speed;
    if duration > 0.0 {
        let axis = to.minus(from).scale(1.0 / length);
        out.push(Motion { kind, weld, from, to, axis, duration });
    }
    to
}

fn push_static(out: &mut Vec<Motion>, kind: MotionKind, weld: u32, at: Vec2, duration: f64) {
    if duration > 0.0 {
        out.push(Motion { kind, weld, from: at, to: at, axis: Vec2::UNIT_X, duration });
    }
}

/// Expands robot `r`'s weld sequence into its executable motions, replacing
/// the contents of `out`. Zero-duration motions are skipped entirely.
pub fn build_motions(layout: &Layout, r: RobotIndex, sequence: &[WeldIndex], out: &mut Vec<Motion>) {
    out.clear();
    if sequence.is_empty() {
        return;
    }
    append_motions(layout, r, layout.robots[r].home, sequence, true, out);
}

/// Appends to `out` robot `r`'s motions for `sequence` starting at `from`,
/// and its return home after them when `finish` and the robot returns home.
/// [`build_motions`] is this from home on a non-empty sequence.
pub fn append_motions(
    layout: &Layout,
    r: RobotIndex,
    from: Vec2,
    sequence: &[WeldIndex],
    finish: bool,
    out: &mut Vec<Motion>,
) {
    let robot = &layout.robots[r];
    let p = &robot.params;
    let mut pos = from;
    for &w in sequence {
        let weld = &layout.welds[w];
        let id = w as u32;
        pos = push_move(out, MotionKind::Approach, id, pos, weld.start, p.travel_speed);
        push_static(out, MotionKind::Descend, id, pos, p.descend_time);
        push_static(out, MotionKind::Sense, id, pos, p.sense_time);
        pos = push_move(out, MotionKind::Weld, id, pos, weld.end, layout.weld_speed(r, w));
        push_static(out, MotionKind::Ascend, id, pos, p.ascend_time);
        if let Some(s) = robot.service_position {
            pos = push_move(out, MotionKind::Retreat, id, pos, s, p.travel_speed);
        }
        push_static(out, MotionKind::Service, id, pos, p.service_time);
    }
    if finish && robot.return_home {
        push_move(out, MotionKind::Return, NO_WELD, pos, robot.home, p.travel_speed);
    }
}

/// Each motion's region at its start, in order, for a robot whose last move
/// before these motions had direction `heading` (+x for one at home): a
/// move's spans its whole segment; a static motion's stands along the
/// heading of the last move before it. Every later region of the motion, and
/// the robot's standing region after it, lies inside.
pub fn start_regions_from(
    heading: Vec2,
    motions: &[Motion],
    delta_along: f64,
    delta_across: f64,
) -> impl Iterator<Item = Region> + '_ {
    let mut heading = heading;
    motions.iter().map(move |m| {
        if m.is_move() {
            heading = m.axis;
        }
        start_region(m, heading, delta_along, delta_across)
    })
}

/// Motion `m`'s region at its start, for a robot whose last move before it
/// had direction `heading`: a move's spans its whole segment, a static
/// motion's stands along `heading`.
#[inline]
pub fn start_region(m: &Motion, heading: Vec2, delta_along: f64, delta_across: f64) -> Region {
    if m.is_move() {
        Region::sweep(m.from, m.to, m.axis, delta_along, delta_across)
    } else {
        Region::stationary(m.from, heading, delta_along, delta_across)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::domain::layout::tests::two_robot_doc;

    #[test]
    fn weld_cycle_expands_to_seven_motions_with_service_position() {
        let layout = Layout::from_value(&two_robot_doc()).unwrap();
        let mut out = Vec::new();
        build_motions(&layout, 1, &[1], &mut out);
        let kinds: Vec<_> = out.iter().map(|m| m.kind).collect();
        assert_eq!(
            kinds,
            [
                MotionKind::Approach,
                MotionKind::Descend,
                MotionKind::Sense,
                MotionKind::Weld,
                MotionKind::Ascend,
                MotionKind::Retreat,
                MotionKind::Service
            ]
        );
        assert_eq!(out[5].to, Vec2::new(1900.0, 100.0));
    }

    #[test]
    fn the_moves_are_approach_weld_retreat_and_return() {
        use MotionKind::*;
        for kind in [Approach, Descend, Sense, Weld, Ascend, Retreat, Service, Return] {
            assert_eq!(kind.is_move(), matches!(kind, Approach | Weld | Retreat | Return), "{kind:?}");
        }
    }

    #[test]
    fn spot_weld_skips_the_weld_motion_and_no_welds_means_no_motions() {
        let layout = Layout::from_value(&two_robot_doc()).unwrap();
        let mut out = Vec::new();
        build_motions(&layout, 1, &[2], &mut out);
        assert!(out.iter().all(|m| m.kind != MotionKind::Weld));
        build_motions(&layout, 0, &[], &mut out);
        assert!(out.is_empty());
    }
}

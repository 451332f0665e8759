//! What a simulation reports: the summary and, in trace mode, every executed
//! motion and every deadlock.

use serde::{Deserialize, Serialize};

use super::geometry::Vec2;
use super::motion::MotionKind;

/// One robot's figures in a summary.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[cfg_attr(feature = "openapi", derive(utoipa::ToSchema))]
pub struct RobotSummary {
    /// The robot's id.
    pub id: String,
    /// When the robot's last motion ends, s (0 for a robot without welds).
    #[serde(serialize_with = "crate::domain::finite::number")]
    pub completion_time: f64,
    /// Total time the robot spent waiting for others, s.
    #[serde(serialize_with = "crate::domain::finite::number")]
    pub wait_time: f64,
    /// Number of welds in the robot's sequence.
    pub welds: usize,
}

/// The result of simulating one plan.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[cfg_attr(feature = "openapi", derive(utoipa::ToSchema))]
pub struct Summary {
    /// max over robots of the completion time, s.
    #[serde(serialize_with = "crate::domain::finite::number")]
    pub makespan: f64,
    /// Number of deadlocks N_D.
    pub deadlocks: u32,
    /// J = makespan + λ·N_D.
    #[serde(serialize_with = "crate::domain::finite::number")]
    pub objective: f64,
    /// Sum of every robot's wait time, s.
    #[serde(serialize_with = "crate::domain::finite::number")]
    pub total_wait: f64,
    /// Every robot, in layout order.
    pub robots: Vec<RobotSummary>,
}

/// One executed motion in a trace.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[cfg_attr(feature = "openapi", derive(utoipa::ToSchema))]
pub struct MotionRecord {
    /// The robot's id.
    pub robot: String,
    /// The weld's id; null for `return`.
    pub weld: Option<String>,
    /// The kind of motion.
    pub kind: MotionKind,
    /// Start time, s.
    #[serde(serialize_with = "crate::domain::finite::number")]
    pub start: f64,
    /// End time, s.
    #[serde(serialize_with = "crate::domain::finite::number")]
    pub end: f64,
    /// Position at the start.
    #[cfg_attr(feature = "openapi", schema(value_type = [f64; 2]))]
    pub from: Vec2,
    /// Position at the end.
    #[cfg_attr(feature = "openapi", schema(value_type = [f64; 2]))]
    pub to: Vec2,
    /// Time between the first failed attempt to start this motion and its start, s.
    #[serde(serialize_with = "crate::domain::finite::number")]
    pub wait_before: f64,
    /// Every robot that blocked an attempt to start this motion, in layout order.
    pub waited_for: Vec<String>,
    /// The motion started as a deadlock override.
    pub deadlock: bool,
    /// Index of the robot in layout order.
    #[serde(skip)]
    pub robot_index: usize,
}

/// A deadlock: a robot's start was blocked by a cycle of waits or by a parked robot.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[cfg_attr(feature = "openapi", derive(utoipa::ToSchema))]
pub struct DeadlockEvent {
    /// When it happened, s.
    #[serde(serialize_with = "crate::domain::finite::number")]
    pub time: f64,
    /// The robot whose start was blocked.
    pub robot: String,
    /// The robots involved: the chain of waits that closed, or the parked robot.
    pub involved: Vec<String>,
}

/// A full simulation trace: the summary, every executed motion and every deadlock.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[cfg_attr(feature = "openapi", derive(utoipa::ToSchema))]
pub struct Trace {
    /// The summary, identical to evaluation mode's. Nested, because the
    /// summary's `deadlocks` count and the trace's `deadlocks` events would
    /// otherwise share a key.
    pub summary: Summary,
    /// Every executed motion, in start order.
    pub motions: Vec<MotionRecord>,
    /// Every deadlock, in time order.
    pub deadlocks: Vec<DeadlockEvent>,
}

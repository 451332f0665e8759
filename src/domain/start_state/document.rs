//! The start state as a JSON document.

use std::collections::BTreeMap;

use serde::de::Deserializer;
use serde::ser::Serializer;
use serde::{Deserialize, Serialize};

use crate::domain::geometry::Vec2;
use crate::domain::motion::MotionKind;
use crate::domain::validation::{Problems, pointer_token};

/// Where the shop floor stands at `t0`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct StartState {
    /// The time of the state, s.
    pub t0: f64,
    /// The welds done (or committed: a cycle under way at `t0` counts), by id.
    #[serde(default)]
    pub done: Vec<String>,
    /// Every robot of the layout.
    pub robots: Vec<RobotAt>,
    /// Welds whose approach may not start before the given time (late workpieces), s.
    #[serde(default)]
    pub not_before: BTreeMap<String, f64>,
}

/// One robot at `t0`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RobotAt {
    /// The robot's id.
    pub id: String,
    /// Its torch position at `t0`, mm.
    pub position: Vec2,
    /// The unit direction of its last move ([1, 0] before any).
    pub heading: Vec2,
    /// The motion under way (or the last one, while its weld cycle is unfinished).
    #[serde(default)]
    pub in_progress: Option<InProgress>,
    /// Its pending start.
    #[serde(default)]
    pub pending: Option<Pending>,
    /// null: available; a time: down until then; "never": down for good.
    #[serde(default)]
    pub available_from: Availability,
    /// Where it is while down.
    #[serde(default)]
    pub when_down: WhenDown,
}

/// A motion under way at `t0`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct InProgress {
    /// The motion's kind.
    pub kind: MotionKind,
    /// Its weld (null for `return`).
    #[serde(default)]
    pub weld: Option<String>,
    /// Start point, mm.
    pub from: Vec2,
    /// End point, mm.
    pub to: Vec2,
    /// Start time, s.
    pub start: f64,
    /// End time, s.
    pub end: f64,
}

/// A robot's pending start in the simulator's start queue.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Pending {
    /// When it attempts its next motion, s.
    pub time: f64,
    /// Its rank among the pending starts at the same time (lower first).
    pub rank: u64,
    /// The robot it waits for, if it was blocked.
    #[serde(default)]
    pub waiting_for: Option<String>,
}

/// When a robot is available.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub enum Availability {
    /// Available now (`null`).
    #[default]
    Available,
    /// Down until this time, s.
    Until(f64),
    /// Down for good (`"never"`).
    Never,
}

/// Where a down robot is.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[cfg_attr(feature = "openapi", derive(utoipa::ToSchema))]
#[serde(rename_all = "snake_case")]
pub enum WhenDown {
    /// It stands where it is and blocks: a block by it is a deadlock.
    #[default]
    InPlace,
    /// Lifted out of the way: it occupies nothing until its next start.
    Absent,
}

impl Serialize for Availability {
    fn serialize<S: Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        match self {
            Availability::Available => s.serialize_none(),
            Availability::Until(t) => s.serialize_f64(*t),
            Availability::Never => s.serialize_str("never"),
        }
    }
}

impl<'de> Deserialize<'de> for Availability {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Availability, D::Error> {
        #[derive(Deserialize)]
        #[serde(untagged)]
        enum Raw {
            Time(f64),
            Word(String),
        }
        match Option::<Raw>::deserialize(d)? {
            None => Ok(Availability::Available),
            Some(Raw::Time(t)) => Ok(Availability::Until(t)),
            Some(Raw::Word(w)) if w == "never" => Ok(Availability::Never),
            Some(Raw::Word(w)) => {
                Err(serde::de::Error::custom(format!("expected null, a time or \"never\", found {w:?}")))
            }
        }
    }
}

impl Availability {
    /// Parses the `R3` / `R3:1800` form of `--down`: the robot id and its availability.
    pub fn parse_down(text: &str) -> Result<(String, Availability), String> {
        match text.rsplit_once(':') {
            None => Ok((text.to_string(), Availability::Never)),
            Some((id, until)) => match until.parse::<f64>() {
                Ok(t) if t.is_finite() && t >= 0.0 => Ok((id.to_string(), Availability::Until(t))),
                _ => Err(format!("{until:?} is not a time in seconds (R3 or R3:1800)")),
            },
        }
    }
}

impl StartState {
    /// Parses a start state from JSON text; a malformed or mistyped document
    /// gets one problem with the pointer of the offending value.
    pub fn from_json_str(text: &str) -> Result<StartState, Problems> {
        let mut de = serde_json::Deserializer::from_str(text);
        let state: StartState = serde_path_to_error::deserialize(&mut de).map_err(to_problems)?;
        de.end().map_err(|e| Problems::malformed_json(&e))?;
        Ok(state)
    }

    /// Parses a start state from a JSON value, as [`StartState::from_json_str`].
    pub fn from_value(value: &serde_json::Value) -> Result<StartState, Problems> {
        serde_path_to_error::deserialize(value).map_err(to_problems)
    }

    /// The state as a JSON value.
    pub fn to_value(&self) -> serde_json::Value {
        serde_json::to_value(self).unwrap_or(serde_json::Value::Null)
    }
}

fn to_problems<E: std::fmt::Display>(e: serde_path_to_error::Error<E>) -> Problems {
    use serde_path_to_error::Segment;
    let mut path = String::new();
    for seg in e.path().iter() {
        match seg {
            Segment::Seq { index } => path.push_str(&format!("/{index}")),
            Segment::Map { key } | Segment::Enum { variant: key } => {
                path.push('/');
                path.push_str(&pointer_token(key));
            }
            Segment::Unknown => {}
        }
    }
    Problems::single(path, e.inner().to_string())
}

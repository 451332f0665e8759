//! The OpenAPI schemas of the layout and plan documents.
//!
//! These are wire shapes that really differ from the domain types: a
//! [`Layout`](crate::domain::layout::Layout) is the *validated* cell (weld
//! indices, world coordinates, the robots that reach each weld), read from
//! this document by a collector that reports every problem at once; a
//! [`Plan`](crate::domain::plan::Plan) holds weld indices, its document weld
//! ids by robot id. The structs exist for the schema only; the ranges come
//! from [`ranges`] so the document and the validation cannot drift apart.

#![allow(dead_code)]

use std::collections::BTreeMap;

use utoipa::openapi::schema::{ArrayBuilder, ObjectBuilder, Type};
use utoipa::openapi::{RefOr, Schema};
use utoipa::{PartialSchema, ToSchema};

use crate::domain::validation::{MAX_STRING_CHARS, ranges};

/// A point `[x, y]` in mm, each coordinate in [−10⁷, 10⁷].
pub struct Point;

impl PartialSchema for Point {
    fn schema() -> RefOr<Schema> {
        let coordinate = ObjectBuilder::new()
            .schema_type(Type::Number)
            .minimum(Some(-ranges::MAX_COORDINATE))
            .maximum(Some(ranges::MAX_COORDINATE));
        ArrayBuilder::new()
            .items(coordinate)
            .min_items(Some(2))
            .max_items(Some(2))
            .description(Some("A point [x, y], mm."))
            .into()
    }
}

impl ToSchema for Point {}

/// An identifier: a string of 1 to 256 characters, not only white space.
pub struct Id;

impl PartialSchema for Id {
    fn schema() -> RefOr<Schema> {
        ObjectBuilder::new()
            .schema_type(Type::String)
            .min_length(Some(1))
            .max_length(Some(MAX_STRING_CHARS))
            .pattern(Some(r"\S"))
            .description(Some("An identifier: 1 to 256 characters, not only white space."))
            .into()
    }
}

impl ToSchema for Id {}

/// The welding table, from (0, 0) to (width, height).
#[derive(ToSchema)]
#[schema(as = Table)]
#[serde(deny_unknown_fields)]
pub struct TableDocument {
    /// Extent along x, mm, in (0, 10⁷].
    #[schema(exclusive_minimum = 0, maximum = 1e7)]
    width: f64,
    /// Extent along y, mm, in (0, 10⁷].
    #[schema(exclusive_minimum = 0, maximum = 1e7)]
    height: f64,
}

/// The speeds and static times of the robots' motions.
#[derive(ToSchema)]
#[schema(as = MotionDefaults)]
#[serde(deny_unknown_fields)]
pub struct MotionDefaults {
    /// Speed of xy moves (approach, retreat, return), mm/s, in [10⁻³, 10⁷].
    #[schema(minimum = 0.001, maximum = 1e7)]
    travel_speed: f64,
    /// Welding speed, mm/s, in [10⁻³, 10⁷].
    #[schema(minimum = 0.001, maximum = 1e7)]
    weld_speed: f64,
    /// Duration of the descend motion, s, in [0, 10⁶].
    #[schema(minimum = 0, maximum = 1e6)]
    descend_time: f64,
    /// Duration of the sense motion, s, in [0, 10⁶].
    #[schema(minimum = 0, maximum = 1e6)]
    sense_time: f64,
    /// Duration of the ascend motion, s, in [0, 10⁶].
    #[schema(minimum = 0, maximum = 1e6)]
    ascend_time: f64,
    /// Duration of the service motion, s, in [0, 10⁶].
    #[schema(minimum = 0, maximum = 1e6)]
    service_time: f64,
}

/// The interference model: the boundary regions around each robot's motion.
#[derive(ToSchema)]
#[schema(as = Interference)]
#[serde(deny_unknown_fields)]
pub struct InterferenceDocument {
    /// Whether robots block each other at all (default true).
    enabled: Option<bool>,
    /// δ1: extension of a region along the direction of motion, mm, in [0, 10⁷];
    /// required unless `enabled` is false.
    #[schema(minimum = 0, maximum = 1e7)]
    delta_along: Option<f64>,
    /// δ2: half-width of a region across the direction of motion, mm, in [0, 10⁷];
    /// required unless `enabled` is false.
    #[schema(minimum = 0, maximum = 1e7)]
    delta_across: Option<f64>,
}

/// The rectangle a robot works in.
#[derive(ToSchema)]
#[schema(as = Reach)]
#[serde(deny_unknown_fields)]
pub struct ReachDocument {
    /// The lower-left corner; not above `max` in x or y.
    #[schema(value_type = Point)]
    min: Point,
    /// The upper-right corner.
    #[schema(value_type = Point)]
    max: Point,
}

/// An overhead welding robot. Its id is unique in the layout, and its home
/// lies inside its reach. Any motion parameter of `defaults` may be
/// overridden here, in the same range.
#[derive(ToSchema)]
#[schema(as = Robot)]
#[serde(deny_unknown_fields)]
pub struct RobotDocument {
    /// The robot's id, unique in the layout.
    #[schema(value_type = Id)]
    id: String,
    /// Where it starts, and parks if it has no welds.
    #[schema(value_type = Point)]
    home: Point,
    /// The rectangle it can work in.
    reach: ReachDocument,
    /// Where it goes for service after each weld, if anywhere.
    #[schema(value_type = Option<Point>)]
    service_position: Option<Point>,
    /// Whether it moves back home after its last weld (default true).
    return_home: Option<bool>,
    /// Its travel speed, mm/s, in [10⁻³, 10⁷].
    #[schema(minimum = 0.001, maximum = 1e7)]
    travel_speed: Option<f64>,
    /// Its welding speed, mm/s, in [10⁻³, 10⁷].
    #[schema(minimum = 0.001, maximum = 1e7)]
    weld_speed: Option<f64>,
    /// Its descend time, s, in [0, 10⁶].
    #[schema(minimum = 0, maximum = 1e6)]
    descend_time: Option<f64>,
    /// Its sense time, s, in [0, 10⁶].
    #[schema(minimum = 0, maximum = 1e6)]
    sense_time: Option<f64>,
    /// Its ascend time, s, in [0, 10⁶].
    #[schema(minimum = 0, maximum = 1e6)]
    ascend_time: Option<f64>,
    /// Its service time, s, in [0, 10⁶].
    #[schema(minimum = 0, maximum = 1e6)]
    service_time: Option<f64>,
}

/// One weld line in its workpiece's frame. Its id is unique across the
/// layout; both endpoints, placed on the table, lie inside one robot's reach
/// (the pinned robot's, when `robot` is given).
#[derive(ToSchema)]
#[schema(as = Weld)]
#[serde(deny_unknown_fields)]
pub struct WeldDocument {
    /// The weld's id, unique across the layout.
    #[schema(value_type = Id)]
    id: String,
    /// Start point in the workpiece's frame.
    #[schema(value_type = Point)]
    start: Point,
    /// End point in the workpiece's frame (the start again for a spot weld).
    #[schema(value_type = Point)]
    end: Point,
    /// The weld's own speed, mm/s, in [10⁻³, 10⁷], overriding the robot's.
    #[schema(minimum = 0.001, maximum = 1e7)]
    weld_speed: Option<f64>,
    /// The robot it is pinned to: one of the layout's robot ids.
    #[schema(value_type = Option<Id>)]
    robot: Option<String>,
}

/// A workpiece placed on the table; its id is unique among workpieces.
#[derive(ToSchema)]
#[schema(as = Workpiece)]
#[serde(deny_unknown_fields)]
pub struct WorkpieceDocument {
    /// The workpiece's id, unique among workpieces.
    #[schema(value_type = Id)]
    id: String,
    /// Placement origin in table coordinates.
    #[schema(value_type = Point)]
    origin: Point,
    /// Counter-clockwise rotation of its frame, degrees, in [−360, 360] (default 0).
    #[schema(minimum = -360, maximum = 360)]
    rotation_deg: Option<f64>,
    /// Its welds.
    welds: Vec<WeldDocument>,
}

/// A welding-cell layout, the format `weldpath simulate` reads.
///
/// Rules JSON Schema cannot state: ids are unique (robots in the layout,
/// workpieces among workpieces, welds across the layout); every weld lies
/// inside some robot's reach (its pinned robot's if pinned) and each home
/// inside its robot's reach; a reach's `min` is not above its `max`. The
/// service limits a layout to 64 robots, 5 000 workpieces and 5 000 welds in
/// total by default (`--max-robots`, `--max-workpieces`, `--max-welds`).
#[derive(ToSchema)]
#[schema(as = Layout)]
#[serde(deny_unknown_fields)]
pub struct LayoutDocument {
    /// Optional display name, at most 256 characters.
    #[schema(max_length = 256)]
    name: Option<String>,
    /// The table.
    table: TableDocument,
    /// Default motion parameters.
    defaults: MotionDefaults,
    /// The interference model.
    interference: InterferenceDocument,
    /// The robots, at least one.
    #[schema(min_items = 1)]
    robots: Vec<RobotDocument>,
    /// The workpieces.
    workpieces: Vec<WorkpieceDocument>,
}

/// A plan: each robot's weld order, `{"sequences": {"R1": ["W1", ...]}}`.
///
/// Rules JSON Schema cannot state: the keys are the layout's robot ids, and
/// the plan covers each of its welds exactly once, on a robot that reaches
/// the weld and respects its pin. A robot without welds may be omitted.
#[derive(ToSchema)]
#[schema(as = Plan)]
#[serde(deny_unknown_fields)]
pub struct PlanDocument {
    /// Weld ids in order, by robot id.
    #[schema(value_type = BTreeMap<String, Vec<Id>>)]
    sequences: BTreeMap<String, Vec<String>>,
}

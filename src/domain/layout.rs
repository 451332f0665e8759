//! The welding cell: table, robots with their reach, workpieces and weld
//! lines. Parsed once from JSON into validated types; every later stage can
//! rely on the invariants checked here.

use serde_json::Value;
use std::collections::HashMap;

use super::geometry::{Aabb, Vec2, distance};
use super::validation::{
    Collector, ObjectReader, Problems, ranges, read_array, read_bool, read_id, read_in_range, read_margin, read_point,
    read_size, read_speed, read_string, read_time,
};

/// Tolerance (mm) for containment tests on computed world coordinates, so a
/// rotated endpoint that lands on a boundary up to rounding still counts as on it.
pub const CONTAINMENT_TOLERANCE: f64 = 1e-6;

/// Index of a robot in layout order.
pub type RobotIndex = usize;
/// Index of a weld in layout order (workpieces in order, welds in order within each).
pub type WeldIndex = usize;

/// The welding table, spanning (0, 0) to (width, height).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Table {
    /// Extent along x (mm).
    pub width: f64,
    /// Extent along y (mm).
    pub height: f64,
}

impl Table {
    /// The table as a box.
    pub fn bounds(&self) -> Aabb {
        Aabb { min: Vec2::new(0.0, 0.0), max: Vec2::new(self.width, self.height) }
    }
}

/// The speeds and static times of a robot's basic motions.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct MotionParams {
    /// Speed of xy moves (approach, retreat, return), mm/s.
    pub travel_speed: f64,
    /// Welding speed, mm/s, unless the weld sets its own.
    pub weld_speed: f64,
    /// Duration of the descend motion, s.
    pub descend_time: f64,
    /// Duration of the sense motion, s.
    pub sense_time: f64,
    /// Duration of the ascend motion, s.
    pub ascend_time: f64,
    /// Duration of the service motion (wire cut, nozzle cleaning, torch turn), s.
    pub service_time: f64,
}

/// The interference model.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Interference {
    /// Whether robots block each other at all.
    pub enabled: bool,
    /// δ1: extension of a region along the direction of motion, mm.
    pub delta_along: f64,
    /// δ2: half-width of a region across the direction of motion, mm.
    pub delta_across: f64,
}

impl Interference {
    /// The furthest a region reaches from the robot's segment: √(δ1² + δ2²).
    pub fn reach_margin(&self) -> f64 {
        self.delta_along.hypot(self.delta_across)
    }
}

/// An overhead welding robot.
#[derive(Debug, Clone, PartialEq)]
pub struct Robot {
    /// The robot's id, unique in the layout.
    pub id: String,
    /// Where the robot starts, and parks if it has no welds.
    pub home: Vec2,
    /// The rectangle the robot can work in.
    pub reach: Aabb,
    /// Where the robot goes for service after each weld, if anywhere.
    pub service_position: Option<Vec2>,
    /// Whether the robot moves back home after its last weld.
    pub return_home: bool,
    /// The robot's motion parameters, with its overrides applied.
    pub params: MotionParams,
}

/// A workpiece placed on the table.
#[derive(Debug, Clone, PartialEq)]
pub struct Workpiece {
    /// The workpiece's id, unique among workpieces.
    pub id: String,
    /// Placement origin in table coordinates.
    pub origin: Vec2,
    /// Counter-clockwise rotation of the local frame, degrees.
    pub rotation_deg: f64,
    /// The workpiece's welds, as a range of weld indices.
    pub welds: std::ops::Range<WeldIndex>,
}

/// One weld line, in world coordinates.
#[derive(Debug, Clone, PartialEq)]
pub struct Weld {
    /// The weld's id, unique across the layout.
    pub id: String,
    /// The workpiece it belongs to.
    pub workpiece: usize,
    /// World start point.
    pub start: Vec2,
    /// World end point.
    pub end: Vec2,
    /// The weld's own speed, overriding the robot's, mm/s.
    pub weld_speed: Option<f64>,
    /// The robot the weld is pinned to.
    pub pinned: Option<RobotIndex>,
    /// Every robot that reaches both endpoints, in layout order. Never empty.
    pub reachable: Vec<RobotIndex>,
}

impl Weld {
    /// The weld line's length (0 for a spot or tack weld).
    pub fn length(&self) -> f64 {
        distance(self.start, self.end)
    }

    /// The midpoint of the weld line.
    pub fn midpoint(&self) -> Vec2 {
        self.start.lerp(self.end, 0.5)
    }

    /// The robots allowed to do this weld: the pin, or every robot that reaches it.
    pub fn candidates(&self) -> &[RobotIndex] {
        match &self.pinned {
            Some(p) => std::slice::from_ref(p),
            None => &self.reachable,
        }
    }
}

/// A validated welding cell.
#[derive(Debug, Clone, PartialEq)]
pub struct Layout {
    /// Optional display name.
    pub name: Option<String>,
    /// The table.
    pub table: Table,
    /// Default motion parameters.
    pub defaults: MotionParams,
    /// The interference model.
    pub interference: Interference,
    /// Robots in layout order.
    pub robots: Vec<Robot>,
    /// Workpieces in layout order.
    pub workpieces: Vec<Workpiece>,
    /// Every weld, in layout order.
    pub welds: Vec<Weld>,
    /// The validated input document, kept for storage and round trips.
    document: Value,
    /// Where the simulation starts: `None` from home at time 0; a residual
    /// layout of a start state (see [`crate::domain::start_state`]) carries it.
    pub start: Option<std::sync::Arc<crate::domain::start_state::Start>>,
}

/// The largest layout a caller accepts. Everything that scales the work or
/// the memory of a simulation is bounded here, and checked before any of
/// the layout's contents are read.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct LayoutLimits {
    /// Most robots.
    pub max_robots: usize,
    /// Most welds, over every workpiece.
    pub max_welds: usize,
    /// Most workpieces.
    pub max_workpieces: usize,
}

impl LayoutLimits {
    /// The service's and the CLI's defaults: 64 robots, 5 000 welds, 5 000 workpieces.
    pub const DEFAULT: LayoutLimits = LayoutLimits { max_robots: 64, max_welds: 5000, max_workpieces: 5000 };

    /// Checks the sizes of a layout document's arrays against the limits,
    /// without reading their contents.
    pub fn check(&self, doc: &Value) -> Result<(), Problems> {
        let len = |v: Option<&Value>| v.and_then(Value::as_array).map_or(0, Vec::len);
        let robots = len(doc.get("robots"));
        let workpieces = doc.get("workpieces").and_then(Value::as_array);
        let welds: usize = workpieces.map_or(0, |w| w.iter().map(|wp| len(wp.get("welds"))).sum());
        let mut c = Collector::default();
        for (path, what, n, max) in [
            ("/robots", "robots", robots, self.max_robots),
            ("/workpieces", "workpieces", workpieces.map_or(0, Vec::len), self.max_workpieces),
            ("/workpieces", "welds", welds, self.max_welds),
        ] {
            if n > max {
                c.push(path, format!("the layout has {n} {what}; the limit is {max}"));
            }
        }
        c.into_result()
    }
}

impl Default for LayoutLimits {
    fn default() -> LayoutLimits {
        LayoutLimits::DEFAULT
    }
}

/// The keys of `defaults`, which robots may override as flat keys.
const PARAM_KEYS: [&str; 6] =
    ["travel_speed", "weld_speed", "descend_time", "sense_time", "ascend_time", "service_time"];

impl Layout {
    /// Parses and validates a layout from JSON text within the default
    /// limits, reporting every problem.
    pub fn from_json_str(text: &str) -> Result<Layout, Problems> {
        let value: Value = serde_json::from_str(text).map_err(|e| Problems::malformed_json(&e))?;
        Layout::from_value(&value)
    }

    /// Validates a layout document within the default limits, reporting every problem.
    pub fn from_value(doc: &Value) -> Result<Layout, Problems> {
        Layout::from_value_within(doc, &LayoutLimits::DEFAULT)
    }

    /// Validates a layout document, reporting every problem. A layout over
    /// `limits` is refused before its contents are read.
    pub fn from_value_within(doc: &Value, limits: &LayoutLimits) -> Result<Layout, Problems> {
        limits.check(doc)?;
        let mut c = Collector::default();
        let Some(mut top) = ObjectReader::new(doc, "", &mut c) else {
            c.into_result()?;
            return Err(Problems::single("", "must be an object"));
        };
        let name = top.optional("name").and_then(|v| read_string(v, "/name", &mut c));
        let table = top.required("table", &mut c).and_then(|v| read_table(v, &mut c));
        let defaults = top.required("defaults", &mut c).and_then(|v| read_defaults(v, &mut c));
        let interference = top.required("interference", &mut c).and_then(|v| read_interference(v, &mut c));
        let robots =
            top.required("robots", &mut c).and_then(|v| read_robots(v, defaults.as_ref(), &mut c)).unwrap_or_default();
        let robot_ids: HashMap<&str, RobotIndex> = robots.iter().enumerate().map(|(i, r)| (r.id.as_str(), i)).collect();
        let (workpieces, welds) = top
            .required("workpieces", &mut c)
            .and_then(|v| read_workpieces(v, &robots, &robot_ids, table, &mut c))
            .unwrap_or_default();
        top.finish(&mut c);

        c.into_result()?;
        // Every missing part recorded a problem above, so all are present here.
        let (Some(table), Some(defaults), Some(interference)) = (table, defaults, interference) else {
            return Err(Problems::single("", "incomplete layout"));
        };
        Ok(Layout {
            name,
            table,
            defaults,
            interference,
            robots,
            workpieces,
            welds,
            document: doc.clone(),
            start: None,
        })
    }

    /// The validated input document.
    pub fn document(&self) -> &Value {
        &self.document
    }

    /// The index of the robot with this id.
    pub fn robot_index(&self, id: &str) -> Option<RobotIndex> {
        self.robots.iter().position(|r| r.id == id)
    }

    /// The index of the weld with this id.
    pub fn weld_index(&self, id: &str) -> Option<WeldIndex> {
        self.welds.iter().position(|w| w.id == id)
    }

    /// The welding speed robot `r` uses on weld `w`.
    pub fn weld_speed(&self, r: RobotIndex, w: WeldIndex) -> f64 {
        self.welds[w].weld_speed.unwrap_or(self.robots[r].params.weld_speed)
    }

    /// How long robot `r` takes to weld `w` (the weld motion only).
    pub fn weld_time(&self, r: RobotIndex, w: WeldIndex) -> f64 {
        self.welds[w].length() / self.weld_speed(r, w)
    }

    /// The time robot `r` spends at weld `w` apart from travel: descend, sense,
    /// weld, ascend and service.
    pub fn fixed_work(&self, r: RobotIndex, w: WeldIndex) -> f64 {
        let p = &self.robots[r].params;
        p.descend_time + p.sense_time + self.weld_time(r, w) + p.ascend_time + p.service_time
    }

    /// Where robot `r` stands after finishing weld `w`: its service position, or the weld's end.
    pub fn position_after(&self, r: RobotIndex, w: WeldIndex) -> Vec2 {
        self.robots[r].service_position.unwrap_or(self.welds[w].end)
    }
}

/// Motion parameters used for a robot's own checks when `defaults` itself is
/// invalid: the layout is rejected either way, and this keeps the robot's
/// other problems reported too.
const FALLBACK_PARAMS: MotionParams = MotionParams {
    travel_speed: 1.0,
    weld_speed: 1.0,
    descend_time: 0.0,
    sense_time: 0.0,
    ascend_time: 0.0,
    service_time: 0.0,
};

fn read_table(v: &Value, c: &mut Collector) -> Option<Table> {
    let mut r = ObjectReader::new(v, "/table", c)?;
    let width = r.required("width", c).and_then(|v| read_size(v, "/table/width", c));
    let height = r.required("height", c).and_then(|v| read_size(v, "/table/height", c));
    r.finish(c);
    Some(Table { width: width?, height: height? })
}

/// Reads one motion parameter: a speed or a static time, each in its documented range.
fn read_param(key: &str, v: &Value, path: &str, c: &mut Collector) -> Option<f64> {
    if key.ends_with("_speed") { read_speed(v, path, c) } else { read_time(v, path, c) }
}

fn set_param(p: &mut MotionParams, key: &str, x: f64) {
    match key {
        "travel_speed" => p.travel_speed = x,
        "weld_speed" => p.weld_speed = x,
        "descend_time" => p.descend_time = x,
        "sense_time" => p.sense_time = x,
        "ascend_time" => p.ascend_time = x,
        "service_time" => p.service_time = x,
        _ => {}
    }
}

fn read_defaults(v: &Value, c: &mut Collector) -> Option<MotionParams> {
    let mut r = ObjectReader::new(v, "/defaults", c)?;
    let mut p = FALLBACK_PARAMS;
    let mut ok = true;
    for key in PARAM_KEYS {
        let path = r.field_path(key);
        match r.required(key, c).and_then(|v| read_param(key, v, &path, c)) {
            Some(x) => set_param(&mut p, key, x),
            None => ok = false,
        }
    }
    r.finish(c);
    ok.then_some(p)
}

fn read_interference(v: &Value, c: &mut Collector) -> Option<Interference> {
    let mut r = ObjectReader::new(v, "/interference", c)?;
    let enabled = match r.optional("enabled") {
        Some(v) => read_bool(v, "/interference/enabled", c)?,
        None => true,
    };
    // With interference off the margins are irrelevant and default to 0.
    let mut margin = |key: &'static str, c: &mut Collector| {
        let path = format!("/interference/{key}");
        let raw = if enabled { r.required(key, c) } else { r.optional(key) };
        match raw {
            Some(v) => read_margin(v, &path, c),
            None if !enabled => Some(0.0),
            None => None,
        }
    };
    let delta_along = margin("delta_along", c);
    let delta_across = margin("delta_across", c);
    r.finish(c);
    Some(Interference { enabled, delta_along: delta_along?, delta_across: delta_across? })
}

fn read_robots(v: &Value, defaults: Option<&MotionParams>, c: &mut Collector) -> Option<Vec<Robot>> {
    let items = read_array(v, "/robots", c)?;
    if items.is_empty() {
        c.push("/robots", "must list at least one robot");
    }
    let mut robots = Vec::with_capacity(items.len());
    let mut seen: HashMap<String, usize> = HashMap::new();
    for (i, item) in items.iter().enumerate() {
        let path = format!("/robots/{i}");
        let Some(robot) = read_robot(item, &path, defaults, c) else { continue };
        if let Some(first) = seen.insert(robot.id.clone(), i) {
            c.push(&format!("{path}/id"), format!("duplicate robot id {:?} (also /robots/{first})", robot.id));
        }
        robots.push(robot);
    }
    // Indices must match layout order; if any robot failed the layout is rejected anyway.
    (robots.len() == items.len()).then_some(robots)
}

fn read_robot(v: &Value, path: &str, defaults: Option<&MotionParams>, c: &mut Collector) -> Option<Robot> {
    let mut r = ObjectReader::new(v, path, c)?;
    let id = r.required("id", c).and_then(|v| read_id(v, &format!("{path}/id"), c));
    let home = r.required("home", c).and_then(|v| read_point(v, &format!("{path}/home"), c));
    let reach = r.required("reach", c).and_then(|v| read_reach(v, &format!("{path}/reach"), c));
    let service_position = match r.optional("service_position") {
        Some(v) => Some(read_point(v, &format!("{path}/service_position"), c)?),
        None => None,
    };
    let return_home = match r.optional("return_home") {
        Some(v) => read_bool(v, &format!("{path}/return_home"), c)?,
        None => false,
    };
    // With invalid defaults the layout is rejected anyway; a placeholder keeps
    // the robot's own checks running so every problem is reported.
    let mut params = defaults.copied().unwrap_or(FALLBACK_PARAMS);
    for key in PARAM_KEYS {
        let p = format!("{path}/{key}");
        if let Some(x) = r.optional(key).and_then(|v| read_param(key, v, &p, c)) {
            set_param(&mut params, key, x);
        }
    }
    r.finish(c);
    let (id, home, reach) = (id?, home?, reach?);
    if !reach.contains(home, 0.0) {
        c.push(&format!("{path}/home"), format!("home {:?} lies outside the robot's reach", <[f64; 2]>::from(home)));
    }
    if let Some(s) = service_position
        && !reach.contains(s, 0.0)
    {
        c.push(
            &format!("{path}/service_position"),
            format!("service position {:?} lies outside the robot's reach", <[f64; 2]>::from(s)),
        );
    }
    Some(Robot { id, home, reach, service_position, return_home, params })
}

fn read_reach(v: &Value, path: &str, c: &mut Collector) -> Option<Aabb> {
    let mut r = ObjectReader::new(v, path, c)?;
    let min = r.required("min", c).and_then(|v| read_point(v, &format!("{path}/min"), c));
    let max = r.required("max", c).and_then(|v| read_point(v, &format!("{path}/max"), c));
    r.finish(c);
    let (min, max) = (min?, max?);
    if min.x > max.x || min.y > max.y {
        c.push(path, "reach min must not exceed max in x or y");
        return None;
    }
    Some(Aabb { min, max })
}

type WorkpiecesAndWelds = (Vec<Workpiece>, Vec<Weld>);

fn read_workpieces(
    v: &Value,
    robots: &[Robot],
    robot_ids: &HashMap<&str, RobotIndex>,
    table: Option<Table>,
    c: &mut Collector,
) -> Option<WorkpiecesAndWelds> {
    let items = read_array(v, "/workpieces", c)?;
    let mut workpieces = Vec::with_capacity(items.len());
    let mut welds: Vec<Weld> = Vec::new();
    let mut seen_wp: HashMap<String, usize> = HashMap::new();
    let mut seen_weld: HashMap<String, String> = HashMap::new();
    for (i, item) in items.iter().enumerate() {
        let path = format!("/workpieces/{i}");
        let Some(mut r) = ObjectReader::new(item, &path, c) else { continue };
        let id = r.required("id", c).and_then(|v| read_id(v, &format!("{path}/id"), c));
        let origin = r.required("origin", c).and_then(|v| read_point(v, &format!("{path}/origin"), c));
        let rotation_deg = match r.optional("rotation_deg") {
            Some(v) => read_in_range(
                v,
                &format!("{path}/rotation_deg"),
                -ranges::MAX_ROTATION_DEG,
                ranges::MAX_ROTATION_DEG,
                c,
            ),
            None => Some(0.0),
        };
        let weld_items = r.required("welds", c).and_then(|v| read_array(v, &format!("{path}/welds"), c));
        r.finish(c);
        if let Some(id) = &id
            && let Some(first) = seen_wp.insert(id.clone(), i)
        {
            c.push(&format!("{path}/id"), format!("duplicate workpiece id {id:?} (also /workpieces/{first})"));
        }
        let first_weld = welds.len();
        let placement = origin.zip(rotation_deg);
        for (j, w) in weld_items.into_iter().flatten().enumerate() {
            let wpath = format!("{path}/welds/{j}");
            let Some(weld) = read_weld(w, &wpath, i, placement, robots, robot_ids, table, c) else { continue };
            if let Some(first) = seen_weld.insert(weld.id.clone(), wpath.clone()) {
                c.push(&format!("{wpath}/id"), format!("duplicate weld id {:?} (also {first})", weld.id));
            }
            welds.push(weld);
        }
        if let (Some(id), Some((origin, rotation_deg))) = (id, placement) {
            workpieces.push(Workpiece { id, origin, rotation_deg, welds: first_weld..welds.len() });
        }
    }
    Some((workpieces, welds))
}

#[allow(clippy::too_many_arguments)]
fn read_weld(
    v: &Value,
    path: &str,
    workpiece: usize,
    placement: Option<(Vec2, f64)>,
    robots: &[Robot],
    robot_ids: &HashMap<&str, RobotIndex>,
    table: Option<Table>,
    c: &mut Collector,
) -> Option<Weld> {
    let mut r = ObjectReader::new(v, path, c)?;
    let id = r.required("id", c).and_then(|v| read_id(v, &format!("{path}/id"), c));
    let start = r.required("start", c).and_then(|v| read_point(v, &format!("{path}/start"), c));
    let end = r.required("end", c).and_then(|v| read_point(v, &format!("{path}/end"), c));
    let weld_speed = match r.optional("weld_speed") {
        Some(v) => Some(read_speed(v, &format!("{path}/weld_speed"), c)?),
        None => None,
    };
    let pin = r.optional("robot").and_then(|v| read_id(v, &format!("{path}/robot"), c));
    r.finish(c);
    let (id, start, end, (origin, rotation)) = (id?, start?, end?, placement?);
    let world = |p: Vec2| origin.plus(p.rotated_deg(rotation));
    let (start, end) = (world(start), world(end));
    if !(start.is_finite() && end.is_finite()) {
        c.push(path, "world coordinates are not finite");
        return None;
    }
    let mut on_table = true;
    if let Some(table) = table {
        for (key, p) in [("start", start), ("end", end)] {
            if !table.bounds().contains(p, CONTAINMENT_TOLERANCE) {
                on_table = false;
                c.push(
                    &format!("{path}/{key}"),
                    format!("weld {id:?} {key} lies outside the table at [{:.3}, {:.3}]", p.x, p.y),
                );
            }
        }
    }
    let reachable: Vec<RobotIndex> = robots
        .iter()
        .enumerate()
        .filter(|(_, rb)| {
            rb.reach.contains(start, CONTAINMENT_TOLERANCE) && rb.reach.contains(end, CONTAINMENT_TOLERANCE)
        })
        .map(|(i, _)| i)
        .collect();
    if reachable.is_empty() && on_table && !robots.is_empty() {
        c.push(path, format!("no robot can reach weld {id:?} (both endpoints must lie inside one robot's reach)"));
    }
    let pinned = match pin {
        Some(pin) => match robot_ids.get(pin.as_str()) {
            None => {
                c.push(&format!("{path}/robot"), format!("unknown robot {pin:?}"));
                None
            }
            Some(&ri) if !reachable.contains(&ri) => {
                c.push(
                    &format!("{path}/robot"),
                    format!("weld {id:?} is pinned to robot {pin:?}, which cannot reach it"),
                );
                None
            }
            Some(&ri) => Some(ri),
        },
        None => None,
    };
    Some(Weld { id, workpiece, start, end, weld_speed, pinned, reachable })
}

#[cfg(test)]
pub(crate) mod tests {
    use super::*;
    use serde_json::json;

    /// A valid two-robot layout used by several tests.
    pub(crate) fn two_robot_doc() -> Value {
        json!({
            "name": "two",
            "table": {"width": 2000, "height": 1000},
            "defaults": {"travel_speed": 100, "weld_speed": 10, "descend_time": 1, "sense_time": 1, "ascend_time": 1, "service_time": 1},
            "interference": {"delta_along": 100, "delta_across": 100},
            "robots": [
                {"id": "R1", "home": [0, 0], "reach": {"min": [0, 0], "max": [1200, 1000]}},
                {"id": "R2", "home": [2000, 0], "reach": {"min": [800, 0], "max": [2000, 1000]}, "travel_speed": 200, "service_position": [1900, 100]}
            ],
            "workpieces": [
                {"id": "P1", "origin": [0, 0], "welds": [
                    {"id": "W1", "start": [100, 100], "end": [300, 100]},
                    {"id": "W2", "start": [900, 500], "end": [1100, 500], "robot": "R2"},
                    {"id": "W3", "start": [1500, 500], "end": [1500, 500], "weld_speed": 5}
                ]}
            ]
        })
    }

    fn paths(doc: Value) -> Vec<(String, String)> {
        Layout::from_value(&doc).unwrap_err().0.into_iter().map(|p| (p.path, p.message)).collect()
    }

    #[test]
    fn layouts_over_the_limits_are_refused_before_they_are_read() {
        let mut doc = two_robot_doc();
        let robot = doc["robots"][0].clone();
        // 40 000 robots whose reaches all overlap: refused by count, not by memory.
        doc["robots"] = Value::Array(vec![robot; 40_000]);
        let err = Layout::from_value(&doc).unwrap_err().0;
        assert_eq!(err.len(), 1, "{err:?}");
        assert_eq!(err[0].path, "/robots");
        assert_eq!(err[0].message, "the layout has 40000 robots; the limit is 64");
        let limits = LayoutLimits { max_robots: 2, max_welds: 1, max_workpieces: 1 };
        let err = Layout::from_value_within(&two_robot_doc(), &limits).unwrap_err().0;
        assert!(err.iter().any(|p| p.message.contains("welds; the limit is 1")), "{err:?}");
        assert!(Layout::from_value_within(&two_robot_doc(), &LayoutLimits { max_welds: 10, ..limits }).is_ok());
    }

    #[test]
    fn absurd_numbers_are_refused() {
        for (pointer, value) in [
            ("/defaults/travel_speed", json!(5e-324)),
            ("/defaults/descend_time", json!(1e308)),
            ("/table/width", json!(1e300)),
            ("/interference/delta_along", json!(1e30)),
        ] {
            let mut doc = two_robot_doc();
            *doc.pointer_mut(pointer).unwrap() = value;
            let err = Layout::from_value(&doc).unwrap_err().0;
            assert!(err.iter().any(|p| p.path == pointer), "{pointer}: {err:?}");
        }
    }

    #[test]
    fn valid_layout_parses_with_overrides_and_reachability() {
        let l = Layout::from_value(&two_robot_doc()).unwrap();
        assert_eq!(l.robots.len(), 2);
        assert_eq!(l.robots[0].params.travel_speed, 100.0);
        assert_eq!(l.robots[1].params.travel_speed, 200.0);
        assert!(l.interference.enabled);
        assert_eq!(l.welds[0].reachable, vec![0]);
        assert_eq!(l.welds[1].reachable, vec![0, 1]);
        assert_eq!(l.welds[1].pinned, Some(1));
        assert_eq!(l.welds[2].reachable, vec![1]);
        assert_eq!(l.weld_speed(1, 2), 5.0);
        assert_eq!(l.weld_time(0, 0), 20.0);
        assert_eq!(l.workpieces[0].welds, 0..3);
    }

    #[test]
    fn rotated_workpiece_maps_local_to_world() {
        let mut doc = two_robot_doc();
        doc["workpieces"][0]["origin"] = json!([500, 200]);
        doc["workpieces"][0]["rotation_deg"] = json!(90);
        doc["workpieces"][0]["welds"] = json!([{"id": "W1", "start": [0, 0], "end": [300, 0]}]);
        let l = Layout::from_value(&doc).unwrap();
        assert_eq!(l.welds[0].start, Vec2::new(500.0, 200.0));
        assert_eq!(l.welds[0].end, Vec2::new(500.0, 500.0));
    }

    #[test]
    fn every_problem_is_reported_at_once() {
        let mut doc = two_robot_doc();
        doc["defaults"]["travel_speed"] = json!(0);
        doc["defaults"]["sense_time"] = json!(-1);
        doc["robots"][1]["id"] = json!("R1");
        doc["robots"][0]["home"] = json!([5000, 0]);
        doc["robots"][1]["service_position"] = json!([0, 0]);
        doc["robots"][0]["colour"] = json!("red");
        doc["workpieces"][0]["welds"][0]["end"] = json!([100, 5000]);
        doc["workpieces"][0]["welds"][2]["id"] = json!("W1");
        let got = paths(doc);
        let p: Vec<&str> = got.iter().map(|(p, _)| p.as_str()).collect();
        for expected in [
            "/defaults/travel_speed",
            "/defaults/sense_time",
            "/robots/1/id",
            "/robots/0/home",
            "/robots/1/service_position",
            "/robots/0/colour",
            "/workpieces/0/welds/0/end",
            "/workpieces/0/welds/2/id",
        ] {
            assert!(p.contains(&expected), "missing {expected} in {got:?}");
        }
    }

    #[test]
    fn unreachable_weld_and_bad_pins_are_rejected() {
        let mut doc = two_robot_doc();
        doc["robots"][0]["reach"]["max"] = json!([700, 1000]);
        doc["workpieces"][0]["welds"][0]["robot"] = json!("R2");
        doc["workpieces"][0]["welds"][2]["robot"] = json!("R9");
        doc["workpieces"][0]["welds"]
            .as_array_mut()
            .unwrap()
            .push(json!({"id": "W4", "start": [750, 10], "end": [790, 10]}));
        let got = paths(doc);
        assert!(got.iter().any(|(p, m)| p == "/workpieces/0/welds/0/robot" && m.contains("cannot reach")), "{got:?}");
        assert!(got.iter().any(|(p, m)| p == "/workpieces/0/welds/2/robot" && m.contains("unknown robot")), "{got:?}");
        assert!(got.iter().any(|(p, m)| p == "/workpieces/0/welds/3" && m.contains("no robot can reach")), "{got:?}");
    }

    #[test]
    fn inverted_reach_and_non_finite_numbers_are_rejected() {
        let mut doc = two_robot_doc();
        doc["robots"][0]["reach"] = json!({"min": [1200, 0], "max": [0, 1000]});
        let got = paths(doc);
        assert!(got.iter().any(|(p, m)| p == "/robots/0/reach" && m.contains("min")), "{got:?}");
        // serde_json refuses NaN and overflowing literals, so they surface as malformed JSON.
        let text = two_robot_doc().to_string().replace("\"width\":2000", "\"width\":1e999");
        let err = Layout::from_json_str(&text).unwrap_err();
        assert_eq!(err.0.len(), 1);
        assert!(err.0[0].message.contains("malformed JSON"), "{err:?}");
    }

    #[test]
    fn missing_sections_and_wrong_types_are_reported() {
        let got = paths(json!({"table": {"width": "wide", "height": 5}, "extra": 1}));
        let p: Vec<&str> = got.iter().map(|(p, _)| p.as_str()).collect();
        for expected in ["/table/width", "/defaults", "/interference", "/robots", "/workpieces", "/extra"] {
            assert!(p.contains(&expected), "missing {expected} in {got:?}");
        }
        let got = paths(json!([1, 2]));
        assert_eq!(got[0].0, "");
    }

    #[test]
    fn interference_margins_default_to_zero_only_when_disabled() {
        let mut doc = two_robot_doc();
        doc["interference"] = json!({"enabled": false});
        assert!(!Layout::from_value(&doc).unwrap().interference.enabled);
        doc["interference"] = json!({"enabled": true});
        let got = paths(doc);
        assert!(got.iter().any(|(p, _)| p == "/interference/delta_along"));
    }
}

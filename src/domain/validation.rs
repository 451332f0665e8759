//! Input problems with JSON-pointer paths, and a small reader that walks a
//! `serde_json::Value` collecting every problem instead of stopping at the
//! first one.

use serde::{Deserialize, Serialize};
use serde_json::{Map, Value};
use std::fmt;

use super::geometry::Vec2;

/// One problem with an input document.
#[derive(Debug, Clone, PartialEq, Eq, Serialize, Deserialize)]
pub struct Problem {
    /// JSON pointer (RFC 6901) to the offending value; empty for the whole document.
    pub path: String,
    /// What is wrong, in plain words.
    pub message: String,
}

impl fmt::Display for Problem {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let path = if self.path.is_empty() { "/" } else { &self.path };
        write!(f, "{path}: {}", self.message)
    }
}

/// Every problem found in one input document. Never empty.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
#[error("{} problem(s) in the input, first: {}", .0.len(), .0[0])]
pub struct Problems(pub Vec<Problem>);

impl Problems {
    /// A single problem at `path`.
    pub fn single(path: impl Into<String>, message: impl Into<String>) -> Problems {
        Problems(vec![Problem { path: path.into(), message: message.into() }])
    }

    /// The problem for a document that is not valid JSON.
    pub fn malformed_json(err: &serde_json::Error) -> Problems {
        Problems::single("", format!("malformed JSON: {err}"))
    }
}

/// Escapes one reference token of a JSON pointer (`~` → `~0`, `/` → `~1`).
pub fn pointer_token(token: &str) -> String {
    token.replace('~', "~0").replace('/', "~1")
}

/// Collects problems while reading a JSON document.
#[derive(Debug, Default)]
pub struct Collector {
    problems: Vec<Problem>,
}

impl Collector {
    /// Records a problem at `path`.
    pub fn push(&mut self, path: &str, message: impl Into<String>) {
        self.problems.push(Problem { path: path.to_string(), message: message.into() });
    }

    /// No problem has been recorded.
    pub fn is_empty(&self) -> bool {
        self.problems.is_empty()
    }

    /// Ends collection: `Ok(value)` when nothing was recorded.
    pub fn finish<T>(self, value: T) -> Result<T, Problems> {
        self.into_result().map(|()| value)
    }

    /// Ends collection: `Ok(())` when nothing was recorded, else every problem.
    pub fn into_result(self) -> Result<(), Problems> {
        if self.problems.is_empty() { Ok(()) } else { Err(Problems(self.problems)) }
    }
}

/// A JSON object being read: tracks which keys were used so the rest can be
/// reported as unknown fields.
pub struct ObjectReader<'v> {
    map: &'v Map<String, Value>,
    path: String,
    used: Vec<&'static str>,
}

/// The JSON type name of a value, for messages.
fn type_name(v: &Value) -> &'static str {
    match v {
        Value::Null => "null",
        Value::Bool(_) => "a boolean",
        Value::Number(_) => "a number",
        Value::String(_) => "a string",
        Value::Array(_) => "an array",
        Value::Object(_) => "an object",
    }
}

impl<'v> ObjectReader<'v> {
    /// Starts reading `value` at `path`; records a problem and returns `None`
    /// if it is not an object.
    pub fn new(value: &'v Value, path: &str, c: &mut Collector) -> Option<ObjectReader<'v>> {
        match value {
            Value::Object(map) => Some(ObjectReader { map, path: path.to_string(), used: Vec::new() }),
            other => {
                c.push(path, format!("must be an object, found {}", type_name(other)));
                None
            }
        }
    }

    /// The pointer to a field of this object.
    pub fn field_path(&self, key: &str) -> String {
        format!("{}/{}", self.path, pointer_token(key))
    }

    /// The raw value of an optional field (`null` counts as absent).
    pub fn optional(&mut self, key: &'static str) -> Option<&'v Value> {
        self.used.push(key);
        self.map.get(key).filter(|v| !v.is_null())
    }

    /// The raw value of a required field; records a problem when it is missing.
    pub fn required(&mut self, key: &'static str, c: &mut Collector) -> Option<&'v Value> {
        let v = self.optional(key);
        if v.is_none() {
            c.push(&self.field_path(key), "is required");
        }
        v
    }

    /// Reports every key that was not read as an unknown field.
    pub fn finish(self, c: &mut Collector) {
        for key in self.map.keys() {
            if !self.used.contains(&key.as_str()) {
                c.push(&self.field_path(key), "unknown field");
            }
        }
    }
}

/// Reads a finite number.
pub fn read_number(v: &Value, path: &str, c: &mut Collector) -> Option<f64> {
    match v.as_f64() {
        Some(x) if x.is_finite() => Some(x),
        Some(_) => {
            c.push(path, "must be a finite number");
            None
        }
        None => {
            c.push(path, format!("must be a number, found {}", type_name(v)));
            None
        }
    }
}

/// The documented ranges of every number a layout holds. They keep every
/// derived figure (a travel time, a makespan, a sum over thousands of
/// motions) far inside the finite range of `f64`.
pub mod ranges {
    /// Slowest speed, mm/s.
    pub const MIN_SPEED: f64 = 1e-3;
    /// Fastest speed, mm/s.
    pub const MAX_SPEED: f64 = 1e7;
    /// Longest static time (descend, sense, ascend, service), s.
    pub const MAX_TIME: f64 = 1e6;
    /// Largest coordinate magnitude, size or margin, mm.
    pub const MAX_COORDINATE: f64 = 1e7;
    /// Largest rotation magnitude, degrees.
    pub const MAX_ROTATION_DEG: f64 = 360.0;
}

/// Reads a number in `[min, max]`.
pub fn read_in_range(v: &Value, path: &str, min: f64, max: f64, c: &mut Collector) -> Option<f64> {
    let x = read_number(v, path, c)?;
    if (min..=max).contains(&x) {
        Some(x)
    } else {
        c.push(path, format!("must be in [{min:e}, {max:e}], found {x}"));
        None
    }
}

/// Reads a speed, mm/s: in [`ranges::MIN_SPEED`], [`ranges::MAX_SPEED`].
pub fn read_speed(v: &Value, path: &str, c: &mut Collector) -> Option<f64> {
    read_in_range(v, path, ranges::MIN_SPEED, ranges::MAX_SPEED, c)
}

/// Reads a static time, s: in [0, [`ranges::MAX_TIME`]].
pub fn read_time(v: &Value, path: &str, c: &mut Collector) -> Option<f64> {
    read_in_range(v, path, 0.0, ranges::MAX_TIME, c)
}

/// Reads a size, mm: in (0, [`ranges::MAX_COORDINATE`]].
pub fn read_size(v: &Value, path: &str, c: &mut Collector) -> Option<f64> {
    let x = read_in_range(v, path, 0.0, ranges::MAX_COORDINATE, c)?;
    if x > 0.0 {
        Some(x)
    } else {
        c.push(path, format!("must be greater than 0, found {x}"));
        None
    }
}

/// Reads a margin, mm: in [0, [`ranges::MAX_COORDINATE`]].
pub fn read_margin(v: &Value, path: &str, c: &mut Collector) -> Option<f64> {
    read_in_range(v, path, 0.0, ranges::MAX_COORDINATE, c)
}

/// Reads a coordinate, mm: its magnitude at most [`ranges::MAX_COORDINATE`].
pub fn read_coordinate(v: &Value, path: &str, c: &mut Collector) -> Option<f64> {
    read_in_range(v, path, -ranges::MAX_COORDINATE, ranges::MAX_COORDINATE, c)
}

/// Reads a boolean.
pub fn read_bool(v: &Value, path: &str, c: &mut Collector) -> Option<bool> {
    match v {
        Value::Bool(b) => Some(*b),
        other => {
            c.push(path, format!("must be a boolean, found {}", type_name(other)));
            None
        }
    }
}

/// Longest string a document may hold (an id or a name), in characters.
pub const MAX_STRING_CHARS: usize = 256;

/// Reads a string of at most [`MAX_STRING_CHARS`] characters.
pub fn read_string(v: &Value, path: &str, c: &mut Collector) -> Option<String> {
    match v {
        Value::String(s) if s.chars().count() > MAX_STRING_CHARS => {
            c.push(path, format!("must be at most {MAX_STRING_CHARS} characters, found {}", s.chars().count()));
            None
        }
        Value::String(s) => Some(s.clone()),
        other => {
            c.push(path, format!("must be a string, found {}", type_name(other)));
            None
        }
    }
}

/// Reads a non-empty identifier string.
pub fn read_id(v: &Value, path: &str, c: &mut Collector) -> Option<String> {
    let s = read_string(v, path, c)?;
    if s.trim().is_empty() {
        c.push(path, "must be a non-empty string");
        None
    } else {
        Some(s)
    }
}

/// Reads an array.
pub fn read_array<'v>(v: &'v Value, path: &str, c: &mut Collector) -> Option<&'v Vec<Value>> {
    match v {
        Value::Array(a) => Some(a),
        other => {
            c.push(path, format!("must be an array, found {}", type_name(other)));
            None
        }
    }
}

/// Reads a point `[x, y]` of two coordinates (see [`read_coordinate`]).
pub fn read_point(v: &Value, path: &str, c: &mut Collector) -> Option<Vec2> {
    let arr = match v {
        Value::Array(a) if a.len() == 2 => a,
        _ => {
            c.push(path, "must be a point [x, y] of two numbers");
            return None;
        }
    };
    let x = read_coordinate(&arr[0], &format!("{path}/0"), c);
    let y = read_coordinate(&arr[1], &format!("{path}/1"), c);
    Some(Vec2::new(x?, y?))
}

#[cfg(test)]
mod tests {
    use super::*;
    use serde_json::json;

    #[test]
    fn unknown_fields_are_reported_with_their_paths() {
        let v = json!({"a": 1, "b": 2, "c/d": 3});
        let mut c = Collector::default();
        let mut r = ObjectReader::new(&v, "/x", &mut c).unwrap();
        r.required("a", &mut c);
        r.finish(&mut c);
        let problems = c.finish(()).unwrap_err().0;
        let paths: Vec<_> = problems.iter().map(|p| p.path.as_str()).collect();
        assert_eq!(paths, ["/x/b", "/x/c~1d"]);
    }

    #[test]
    fn points_need_two_finite_numbers() {
        let mut c = Collector::default();
        assert!(read_point(&json!([1, 2, 3]), "/p", &mut c).is_none());
        assert!(read_point(&json!([1, "y"]), "/q", &mut c).is_none());
        assert_eq!(read_point(&json!([1.5, 2]), "/r", &mut c), Some(Vec2::new(1.5, 2.0)));
        let problems = c.finish(()).unwrap_err().0;
        assert_eq!(problems[0].path, "/p");
        assert_eq!(problems[1].path, "/q/1");
    }

    #[test]
    fn numbers_outside_their_documented_ranges_are_rejected() {
        let mut c = Collector::default();
        assert_eq!(read_speed(&json!(5e-324), "/s", &mut c), None);
        assert_eq!(read_time(&json!(1e308), "/t", &mut c), None);
        assert_eq!(read_point(&json!([2e7, 0]), "/p", &mut c), None);
        assert_eq!(read_size(&json!(0), "/w", &mut c), None);
        assert_eq!(read_speed(&json!(1e-3), "/ok", &mut c), Some(1e-3));
        assert_eq!(read_time(&json!(1e6), "/ok", &mut c), Some(1e6));
        let problems = c.finish(()).unwrap_err().0;
        let paths: Vec<_> = problems.iter().map(|p| p.path.as_str()).collect();
        assert_eq!(paths, ["/s", "/t", "/p/0", "/w"]);
        assert!(problems[0].message.contains("1e-3"), "{}", problems[0].message);
    }

    #[test]
    fn overlong_strings_are_rejected() {
        let mut c = Collector::default();
        let long = "x".repeat(MAX_STRING_CHARS + 1);
        assert_eq!(read_string(&json!(long), "/id", &mut c), None);
        assert_eq!(read_string(&json!("x".repeat(MAX_STRING_CHARS)), "/ok", &mut c).map(|s| s.len()), Some(256));
        assert_eq!(c.finish(()).unwrap_err().0[0].path, "/id");
    }

    #[test]
    fn display_uses_path_colon_message() {
        let p = Problem { path: "/a/0".into(), message: "is required".into() };
        assert_eq!(p.to_string(), "/a/0: is required");
    }
}

//! Numbers that must be finite on the wire. `serde_json` writes a NaN or an
//! infinity as `null`, which a client reads as "no value" where a number is
//! promised; these serialisers make it an error instead. Internal sentinels
//! (the proxy's NaN, the event queue's infinity) never reach them.

use serde::Serializer;
use serde::ser::Error;

/// Why a value could not be written.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("{field} is {value}, not a finite number")]
pub struct NonFinite {
    /// The field.
    pub field: String,
    /// The value.
    pub value: f64,
}

/// Serialises a finite `f64`; a non-finite one is an error.
pub fn number<S: Serializer>(x: &f64, s: S) -> Result<S::Ok, S::Error> {
    if x.is_finite() { s.serialize_f64(*x) } else { Err(S::Error::custom(format!("{x} is not a finite number"))) }
}

/// Serialises an optional finite `f64`.
pub fn option<S: Serializer>(x: &Option<f64>, s: S) -> Result<S::Ok, S::Error> {
    match x {
        Some(x) => number(x, s),
        None => s.serialize_none(),
    }
}

/// Serialises a pair of finite `f64`s.
pub fn pair<S: Serializer>(x: &[f64; 2], s: S) -> Result<S::Ok, S::Error> {
    use serde::ser::SerializeTuple;
    let mut t = s.serialize_tuple(2)?;
    for v in x {
        if !v.is_finite() {
            return Err(S::Error::custom(format!("{v} is not a finite number")));
        }
        t.serialize_element(v)?;
    }
    t.end()
}

/// Checks that every named value is finite.
pub fn check(fields: &[(&str, f64)]) -> Result<(), NonFinite> {
    match fields.iter().find(|(_, x)| !x.is_finite()) {
        Some((field, value)) => Err(NonFinite { field: field.to_string(), value: *value }),
        None => Ok(()),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[derive(serde::Serialize)]
    struct Figures {
        #[serde(serialize_with = "number")]
        makespan: f64,
        #[serde(serialize_with = "option")]
        gap: Option<f64>,
    }

    #[test]
    fn non_finite_numbers_are_errors_not_nulls() {
        let ok = serde_json::to_string(&Figures { makespan: 1.5, gap: None }).unwrap();
        assert_eq!(ok, r#"{"makespan":1.5,"gap":null}"#);
        for bad in [f64::NAN, f64::INFINITY, f64::NEG_INFINITY] {
            assert!(serde_json::to_string(&Figures { makespan: bad, gap: None }).is_err());
            assert!(serde_json::to_string(&Figures { makespan: 1.0, gap: Some(bad) }).is_err());
        }
        assert_eq!(check(&[("a", 1.0), ("b", f64::INFINITY)]).unwrap_err().field, "b");
        assert!(check(&[("a", 1.0)]).is_ok());
    }
}

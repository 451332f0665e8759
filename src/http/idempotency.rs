//! Idempotency keys: the header's syntax and the hash of a request body.
//!
//! A retry with the same key must carry the same request. "The same" means
//! the same JSON document, whatever its key order and however its numbers are
//! written, so the hash is taken over a canonical form: object keys sorted,
//! integral numbers written as integers (`20.0` is `20`), other numbers in
//! their shortest round-trip form. Each stored hash keeps its version, so
//! keys stored before the canonical form (version 1) still match their retries.

use axum::http::HeaderMap;
use serde::Serialize;
use serde_json::{Map, Number, Value};
use sha2::{Digest, Sha256};

use super::error::ApiError;
use crate::db::jobs::BodyHash;

/// The idempotency header.
pub const HEADER: &str = "idempotency-key";
/// Longest accepted key.
pub const MAX_KEY_LEN: usize = 255;

/// The request's `Idempotency-Key`: 1 to 255 visible ASCII characters, if given.
pub fn key(headers: &HeaderMap) -> Result<Option<String>, ApiError> {
    let Some(v) = headers.get(HEADER) else { return Ok(None) };
    let bytes = v.as_bytes();
    if bytes.is_empty() || bytes.len() > MAX_KEY_LEN || !bytes.iter().all(|b| b.is_ascii_graphic()) {
        return Err(ApiError::invalid("Idempotency-Key", "must be 1 to 255 visible ASCII characters (no spaces)"));
    }
    Ok(Some(String::from_utf8_lossy(bytes).into_owned()))
}

/// The hex SHA-256 of bytes.
fn sha256_hex(bytes: &[u8]) -> String {
    Sha256::digest(bytes).iter().map(|b| format!("{b:02x}")).collect()
}

/// A JSON value in canonical form: sorted keys, normalised numbers.
pub fn canonical(v: &Value) -> Value {
    match v {
        Value::Object(map) => {
            let mut keys: Vec<&String> = map.keys().collect();
            keys.sort();
            let mut out = Map::with_capacity(map.len());
            for k in keys {
                out.insert(k.clone(), canonical(&map[k]));
            }
            Value::Object(out)
        }
        Value::Array(items) => Value::Array(items.iter().map(canonical).collect()),
        Value::Number(n) => Value::Number(canonical_number(n)),
        other => other.clone(),
    }
}

/// An integral number as an integer; any other as its `f64`.
fn canonical_number(n: &Number) -> Number {
    if n.is_i64() || n.is_u64() {
        return n.clone();
    }
    match n.as_f64() {
        Some(x) if x.fract() == 0.0 && x.abs() < 9.007_199_254_740_992e15 => Number::from(x as i64),
        Some(x) => Number::from_f64(x).unwrap_or_else(|| n.clone()),
        None => n.clone(),
    }
}

/// The body's hash under every version.
pub fn body_hash<T: Serialize>(request: &T) -> BodyHash {
    let v1 = sha256_hex(&serde_json::to_vec(request).unwrap_or_default());
    let value = serde_json::to_value(request).unwrap_or(Value::Null);
    let v2 = sha256_hex(&serde_json::to_vec(&canonical(&value)).unwrap_or_default());
    BodyHash { v1, v2 }
}

#[cfg(test)]
mod tests {
    use super::*;
    use serde_json::json;

    #[test]
    fn key_order_and_number_spelling_do_not_change_the_hash() {
        let a = json!({"layout": {"table": {"width": 2000, "height": 1000}, "name": "x"}, "parameters": {"population": 20}});
        let b: Value =
            serde_json::from_str(r#"{"parameters": {"population": 20.0}, "layout": {"name": "x", "table": {"height": 1000, "width": 2000.0}}}"#)
                .unwrap();
        assert_eq!(body_hash(&a).v2, body_hash(&b).v2);
        assert_ne!(body_hash(&a).v1, body_hash(&b).v1, "version 1 is order-sensitive");
        let c = json!({"layout": {"table": {"width": 2001, "height": 1000}, "name": "x"}, "parameters": {"population": 20}});
        assert_ne!(body_hash(&a).v2, body_hash(&c).v2);
        assert_eq!(canonical(&json!(0.5)), json!(0.5));
    }

    #[test]
    fn keys_must_be_visible_ascii() {
        let mut h = HeaderMap::new();
        assert_eq!(key(&h), Ok(None));
        h.insert(HEADER, "abc-1".parse().unwrap());
        assert_eq!(key(&h), Ok(Some("abc-1".into())));
        h.insert(HEADER, axum::http::HeaderValue::from_bytes(b"a\tb").unwrap());
        assert!(key(&h).is_err());
        h.insert(HEADER, axum::http::HeaderValue::from_bytes("é".as_bytes()).unwrap());
        assert!(key(&h).is_err());
    }
}

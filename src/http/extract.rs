//! Extractors whose rejections are problem details instead of axum's plain text.

use axum::extract::{FromRequest, FromRequestParts, Request};
use axum::response::{IntoResponse, Response};
use serde::Serialize;
use serde::de::DeserializeOwned;
use serde_json::Value;

use super::error::{ApiError, plain_words, pointer};

/// A JSON request body or response: like `axum::Json`, rejecting with problem+json.
///
/// A request body is read as JSON first, then as `T`. serde's derived
/// structs also take a JSON array of their fields in order; here an array
/// where `T` has an object is refused, at any depth.
#[derive(Debug, Clone, Copy, Default)]
pub struct ApiJson<T>(pub T);

impl<T: Serialize> IntoResponse for ApiJson<T> {
    fn into_response(self) -> Response {
        axum::Json(self.0).into_response()
    }
}

impl<T, S> FromRequest<S> for ApiJson<T>
where
    T: DeserializeOwned + Serialize,
    S: Send + Sync,
{
    type Rejection = ApiError;

    async fn from_request(req: Request, state: &S) -> Result<ApiJson<T>, ApiError> {
        let axum::Json(value) = axum::Json::<Value>::from_request(req, state).await?;
        let parsed: T = serde_path_to_error::deserialize(&value)
            .map_err(|e| ApiError::invalid(pointer(&e.path().to_string()), plain_words(&e.inner().to_string())))?;
        let shape = serde_json::to_value(&parsed).map_err(|e| ApiError::internal(&e))?;
        if let Some(path) = array_for_object(&value, &shape, String::new()) {
            return Err(ApiError::invalid(path, "must be an object, found an array"));
        }
        Ok(ApiJson(parsed))
    }
}

/// The JSON pointer of the first place where `input` holds an array and the
/// value read from it (`read`, serialised again) an object.
fn array_for_object(input: &Value, read: &Value, path: String) -> Option<String> {
    match (input, read) {
        (Value::Array(_), Value::Object(_)) => Some(path),
        (Value::Object(a), Value::Object(b)) => b.iter().find_map(|(key, rb)| {
            let child = format!("{path}/{}", crate::domain::validation::pointer_token(key));
            a.get(key).and_then(|ra| array_for_object(ra, rb, child))
        }),
        (Value::Array(a), Value::Array(b)) => {
            a.iter().zip(b).enumerate().find_map(|(i, (ra, rb))| array_for_object(ra, rb, format!("{path}/{i}")))
        }
        _ => None,
    }
}

/// Query parameters: like `axum::extract::Query`, rejecting with problem+json.
#[derive(Debug, Clone, Copy, Default, FromRequestParts)]
#[from_request(via(axum::extract::Query), rejection(ApiError))]
pub struct ApiQuery<T>(pub T);

/// Path parameters: like `axum::extract::Path`, rejecting with problem+json
/// that names the parameter (e.g. invalid UTF-8 in `/v1/jobs/%FF`).
#[derive(Debug, Clone, Copy, Default, FromRequestParts)]
#[from_request(via(axum::extract::Path), rejection(ApiError))]
pub struct ApiPath<T>(pub T);

#[cfg(test)]
mod tests {
    use super::*;
    use serde_json::json;

    #[test]
    fn an_array_read_as_an_object_is_found_at_any_depth() {
        let read = json!({"a": {"b": 1}, "c": [{"d": 2}]});
        assert_eq!(array_for_object(&json!([{"b": 1}, []]), &read, String::new()), Some(String::new()));
        assert_eq!(array_for_object(&json!({"a": [1], "c": [{"d": 2}]}), &read, String::new()), Some("/a".into()));
        assert_eq!(array_for_object(&json!({"a": {"b": 1}, "c": [[2]]}), &read, String::new()), Some("/c/0".into()));
        assert_eq!(array_for_object(&read, &read, String::new()), None);
    }
}

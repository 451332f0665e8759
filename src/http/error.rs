//! RFC 9457 problem details: every error the API answers, as
//! `application/problem+json`, with a stable `type` per kind.

use axum::extract::path::ErrorKind;
use axum::extract::rejection::{JsonRejection, PathRejection, QueryRejection};
use axum::http::{HeaderValue, StatusCode, header};
use axum::response::{IntoResponse, Response};
use serde::{Deserialize, Serialize};
use utoipa::ToSchema;

use crate::db::DbError;
use crate::domain::validation::Problems;

/// The media type of problem details.
pub const PROBLEM_JSON: &str = "application/problem+json";

/// The kind of a problem; serialised as its stable relative `type` URI.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, ToSchema)]
pub enum ProblemType {
    /// 422: a value is out of bounds or inconsistent; `errors` lists each one.
    #[serde(rename = "/problems/validation-error")]
    ValidationError,
    /// 400: the body is not valid JSON.
    #[serde(rename = "/problems/malformed-json")]
    MalformedJson,
    /// 415: the body is not `application/json`.
    #[serde(rename = "/problems/unsupported-media-type")]
    UnsupportedMediaType,
    /// 413: the body is larger than the limit.
    #[serde(rename = "/problems/payload-too-large")]
    PayloadTooLarge,
    /// 404: no such resource or route.
    #[serde(rename = "/problems/not-found")]
    NotFound,
    /// 405: the route exists but not with this method.
    #[serde(rename = "/problems/method-not-allowed")]
    MethodNotAllowed,
    /// 409: the resource is not in a state that allows the request.
    #[serde(rename = "/problems/conflict")]
    Conflict,
    /// 422: the idempotency key was used before with a different body.
    #[serde(rename = "/problems/idempotency-key-reused")]
    IdempotencyKeyReused,
    /// 429: the job queue is full; retry after `Retry-After` seconds.
    #[serde(rename = "/problems/queue-full")]
    QueueFull,
    /// 401: a bearer token is required.
    #[serde(rename = "/problems/unauthorized")]
    Unauthorized,
    /// 503: the service is not ready.
    #[serde(rename = "/problems/not-ready")]
    NotReady,
    /// 500: something failed inside the service.
    #[serde(rename = "/problems/internal-error")]
    InternalError,
    /// 414: the request URI is longer than the limit.
    #[serde(rename = "/problems/uri-too-long")]
    UriTooLong,
    /// 400 (or another 4xx): the request could not be read.
    #[serde(rename = "/problems/bad-request")]
    BadRequest,
}

impl ProblemType {
    /// The HTTP status and the title of this kind.
    pub fn status_and_title(self) -> (StatusCode, &'static str) {
        match self {
            ProblemType::ValidationError => (StatusCode::UNPROCESSABLE_ENTITY, "Invalid values"),
            ProblemType::MalformedJson => (StatusCode::BAD_REQUEST, "Malformed JSON"),
            ProblemType::UnsupportedMediaType => (StatusCode::UNSUPPORTED_MEDIA_TYPE, "Unsupported media type"),
            ProblemType::PayloadTooLarge => (StatusCode::PAYLOAD_TOO_LARGE, "Payload too large"),
            ProblemType::NotFound => (StatusCode::NOT_FOUND, "Not found"),
            ProblemType::MethodNotAllowed => (StatusCode::METHOD_NOT_ALLOWED, "Method not allowed"),
            ProblemType::Conflict => (StatusCode::CONFLICT, "Conflict"),
            ProblemType::IdempotencyKeyReused => (StatusCode::UNPROCESSABLE_ENTITY, "Idempotency key reused"),
            ProblemType::QueueFull => (StatusCode::TOO_MANY_REQUESTS, "Queue full"),
            ProblemType::Unauthorized => (StatusCode::UNAUTHORIZED, "Unauthorized"),
            ProblemType::NotReady => (StatusCode::SERVICE_UNAVAILABLE, "Not ready"),
            ProblemType::InternalError => (StatusCode::INTERNAL_SERVER_ERROR, "Internal error"),
            ProblemType::UriTooLong => (StatusCode::URI_TOO_LONG, "URI too long"),
            ProblemType::BadRequest => (StatusCode::BAD_REQUEST, "Bad request"),
        }
    }
}

/// One invalid value.
#[derive(Debug, Clone, PartialEq, Eq, Serialize, Deserialize, ToSchema)]
pub struct FieldError {
    /// JSON pointer (RFC 6901) into the request body, or the query parameter name.
    #[schema(example = "/parameters/population")]
    pub path: String,
    /// What is wrong.
    #[schema(example = "must be in [2, 10000], got 1")]
    pub message: String,
}

/// An RFC 9457 problem details document.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, ToSchema)]
#[schema(example = json!({
    "type": "/problems/validation-error",
    "title": "Invalid values",
    "status": 422,
    "detail": "1 invalid value(s)",
    "errors": [{"path": "/parameters/population", "message": "must be in [2, 10000], got 1"}]
}))]
pub struct Problem {
    /// The kind of problem, a stable relative URI.
    #[serde(rename = "type")]
    pub kind: ProblemType,
    /// A short summary of the kind.
    pub title: String,
    /// The HTTP status code.
    pub status: u16,
    /// What went wrong this time.
    pub detail: String,
    /// Each invalid value (validation errors only).
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub errors: Vec<FieldError>,
}

/// An error answer of a handler.
#[derive(Debug, Clone, PartialEq)]
pub struct ApiError {
    /// The problem document.
    pub problem: Problem,
    /// Seconds for `Retry-After`, on a full queue or a degraded store.
    pub retry_after: Option<u32>,
    /// The cause, when the database file was found corrupt.
    pub corrupt: Option<String>,
}

impl ApiError {
    /// A problem of `kind` with this detail.
    pub fn new(kind: ProblemType, detail: impl Into<String>) -> ApiError {
        let (status, title) = kind.status_and_title();
        ApiError {
            problem: Problem {
                kind,
                title: title.to_string(),
                status: status.as_u16(),
                detail: detail.into(),
                errors: Vec::new(),
            },
            retry_after: None,
            corrupt: None,
        }
    }

    /// A validation error listing each invalid value.
    pub fn validation(errors: Vec<FieldError>) -> ApiError {
        let mut e = ApiError::new(ProblemType::ValidationError, format!("{} invalid value(s)", errors.len()));
        if let Some(first) = errors.first() {
            let path = if first.path.is_empty() { "/" } else { &first.path };
            e.problem.detail = format!("{} invalid value(s); first: {path}: {}", errors.len(), first.message);
        }
        e.problem.errors = errors;
        e
    }

    /// A validation error for one value.
    pub fn invalid(path: impl Into<String>, message: impl Into<String>) -> ApiError {
        ApiError::validation(vec![FieldError { path: path.into(), message: message.into() }])
    }

    /// Domain validation problems, their paths prefixed with `prefix` (a JSON pointer).
    pub fn problems(prefix: &str, problems: Problems) -> ApiError {
        ApiError::validation(
            problems
                .0
                .into_iter()
                .map(|p| FieldError { path: format!("{prefix}{}", p.path), message: p.message })
                .collect(),
        )
    }

    /// No such resource.
    pub fn not_found(what: &str, id: &str) -> ApiError {
        ApiError::new(ProblemType::NotFound, format!("no {what} with id {id:?}"))
    }

    /// A state conflict.
    pub fn conflict(detail: impl Into<String>) -> ApiError {
        ApiError::new(ProblemType::Conflict, detail)
    }

    /// An internal failure; the cause is logged, not shown.
    pub fn internal(cause: &dyn std::fmt::Display) -> ApiError {
        tracing::error!(error = %cause, "internal error");
        ApiError::new(ProblemType::InternalError, "the service failed to answer; the error is logged")
    }
}

/// Marks a response whose handler met a corrupt database file, so the
/// storage guard hears of it (see [`track_storage`]).
#[derive(Debug, Clone)]
pub struct StorageCorrupt(pub String);

impl From<DbError> for ApiError {
    fn from(e: DbError) -> ApiError {
        match &e {
            DbError::Undecodable { what, .. } => {
                tracing::error!(error = %e, "a stored row cannot be read");
                ApiError::new(
                    ProblemType::InternalError,
                    format!("the stored {what} cannot be read; the error is logged"),
                )
            }
            e if e.is_corrupt() => {
                tracing::error!(error = %e, "the database file is corrupt");
                let mut api = ApiError::new(
                    ProblemType::InternalError,
                    "the database file is corrupt; the service reports not ready until it is restored",
                );
                api.corrupt = Some(e.to_string());
                api
            }
            _ => ApiError::internal(&e),
        }
    }
}

/// Middleware: tells the storage guard of every response that met a corrupt
/// database file, so `/readyz` turns 503.
pub async fn track_storage(
    axum::extract::State(state): axum::extract::State<super::AppState>,
    request: axum::extract::Request,
    next: axum::middleware::Next,
) -> Response {
    let response = next.run(request).await;
    if let Some(StorageCorrupt(cause)) = response.extensions().get::<StorageCorrupt>() {
        state.pool.storage().corrupt(cause);
    }
    response
}

impl IntoResponse for ApiError {
    fn into_response(self) -> Response {
        let status = StatusCode::from_u16(self.problem.status).unwrap_or(StatusCode::INTERNAL_SERVER_ERROR);
        let body = serde_json::to_vec(&self.problem).unwrap_or_default();
        let mut response = (status, body).into_response();
        let headers = response.headers_mut();
        headers.insert(header::CONTENT_TYPE, HeaderValue::from_static(PROBLEM_JSON));
        if let Some(seconds) = self.retry_after {
            headers.insert(header::RETRY_AFTER, HeaderValue::from(seconds));
        }
        if self.problem.kind == ProblemType::Unauthorized {
            headers.insert(header::WWW_AUTHENTICATE, HeaderValue::from_static("Bearer"));
        }
        if let Some(cause) = self.corrupt {
            response.extensions_mut().insert(StorageCorrupt(cause));
        }
        response
    }
}

/// A serde path (`a.b[0]`) as a JSON pointer (`/a/b/0`).
pub(crate) fn pointer(path: &str) -> String {
    if path == "." || path.is_empty() {
        return String::new();
    }
    path.split(['.', '['])
        .filter(|s| !s.is_empty())
        .map(|s| format!("/{}", crate::domain::validation::pointer_token(s.trim_end_matches(']'))))
        .collect()
}

impl From<JsonRejection> for ApiError {
    fn from(rejection: JsonRejection) -> ApiError {
        match &rejection {
            JsonRejection::JsonDataError(e) => {
                // axum deserialises through serde_path_to_error: report the path.
                let mut source = std::error::Error::source(e);
                while let Some(err) = source {
                    if let Some(p) = err.downcast_ref::<serde_path_to_error::Error<serde_json::Error>>() {
                        return ApiError::invalid(pointer(&p.path().to_string()), plain_words(&p.inner().to_string()));
                    }
                    source = err.source();
                }
                ApiError::invalid("", plain_words(&e.body_text()))
            }
            JsonRejection::JsonSyntaxError(e) => ApiError::new(ProblemType::MalformedJson, e.body_text()),
            JsonRejection::MissingJsonContentType(_) => ApiError::new(
                ProblemType::UnsupportedMediaType,
                "expected a request body with `Content-Type: application/json`",
            ),
            other if other.status() == StatusCode::PAYLOAD_TOO_LARGE => {
                ApiError::new(ProblemType::PayloadTooLarge, "the request body is larger than the limit")
            }
            other => ApiError::new(ProblemType::MalformedJson, other.body_text()),
        }
    }
}

impl From<QueryRejection> for ApiError {
    fn from(rejection: QueryRejection) -> ApiError {
        // "Failed to deserialize query string: page_size: invalid digit found in string"
        let text = rejection.body_text();
        let text = text.strip_prefix("Failed to deserialize query string: ").unwrap_or(&text);
        match text.split_once(": ") {
            Some((name, message)) if !name.contains(' ') => ApiError::invalid(name, plain_words(message)),
            _ => ApiError::invalid("", plain_words(text)),
        }
    }
}

impl From<PathRejection> for ApiError {
    fn from(rejection: PathRejection) -> ApiError {
        let PathRejection::FailedToDeserializePathParams(e) = &rejection else {
            return ApiError::new(ProblemType::InternalError, "the route's path parameters are missing");
        };
        let (name, message) = match e.kind() {
            ErrorKind::InvalidUtf8InPathParam { key } => {
                (key.clone(), "must be valid UTF-8 once percent-decoded".into())
            }
            ErrorKind::ParseErrorAtKey { key, expected_type, .. } => {
                (key.clone(), format!("must be {}", plain_words(expected_type)))
            }
            ErrorKind::ParseErrorAtIndex { index, expected_type, .. } => {
                (format!("#{index}"), format!("must be {}", plain_words(expected_type)))
            }
            ErrorKind::ParseError { expected_type, .. } => {
                (String::new(), format!("must be {}", plain_words(expected_type)))
            }
            other => (String::new(), plain_words(&other.to_string())),
        };
        let mut e = ApiError::invalid(name.clone(), message.clone());
        e.problem.detail = if name.is_empty() {
            format!("a path parameter {message}")
        } else {
            format!("path parameter `{name}` {message}")
        };
        e
    }
}

/// A serde message without Rust type names: `expected u32` → `expected a
/// non-negative integer`, `struct SubmitJob` → `an object`.
pub fn plain_words(message: &str) -> String {
    let mut out = message.to_string();
    for (rust, plain) in [
        ("u8", "a non-negative integer"),
        ("u16", "a non-negative integer"),
        ("u32", "a non-negative integer"),
        ("u64", "a non-negative integer"),
        ("usize", "a non-negative integer"),
        ("i32", "an integer"),
        ("i64", "an integer"),
        ("f32", "a number"),
        ("f64", "a number"),
        ("alloc::string::String", "a string"),
        ("String", "a string"),
    ] {
        for pattern in [format!("expected {rust}"), format!("type {rust}")] {
            if out.ends_with(&pattern) || out.contains(&format!("{pattern} ")) || out.contains(&format!("{pattern},")) {
                out = out.replace(&pattern, &format!("expected {plain}"));
            }
        }
        if out == rust {
            out = plain.to_string();
        }
    }
    // `expected struct SubmitJob with 4 elements`, `expected struct Foo`
    while let Some(at) = out.find("struct ") {
        let rest = &out[at + 7..];
        let name_len = rest.find(|c: char| !c.is_alphanumeric() && c != '_').unwrap_or(rest.len());
        let mut tail = &rest[name_len..];
        if let Some(t) = tail.strip_prefix(" with ") {
            tail = t.find(" elements").map_or(tail, |e| &t[e + 9..]);
        }
        out = format!("{}an object{tail}", &out[..at]);
    }
    out.replace("expected expected", "expected")
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn serde_paths_become_json_pointers() {
        assert_eq!(pointer("parameters.population"), "/parameters/population");
        assert_eq!(pointer("plans[1].sequences"), "/plans/1/sequences");
        assert_eq!(pointer("."), "");
    }

    #[test]
    fn messages_name_no_rust_type() {
        assert_eq!(
            plain_words("invalid type: sequence, expected struct SubmitJob with 4 elements"),
            "invalid type: sequence, expected an object"
        );
        assert_eq!(
            plain_words("invalid type: string \"x\", expected u32"),
            "invalid type: string \"x\", expected a non-negative integer"
        );
        assert_eq!(plain_words("u64"), "a non-negative integer");
    }
}

//! RFC 9457 problem details: every error the API answers, as
//! `application/problem+json`, with a stable `type` per kind.

use axum::extract::rejection::{JsonRejection, QueryRejection};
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
    /// Seconds for `Retry-After`, on a full queue.
    pub retry_after: Option<u32>,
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

impl From<DbError> for ApiError {
    fn from(e: DbError) -> ApiError {
        ApiError::internal(&e)
    }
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
        response
    }
}

/// A serde path (`a.b[0]`) as a JSON pointer (`/a/b/0`).
fn pointer(path: &str) -> String {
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
                        return ApiError::invalid(pointer(&p.path().to_string()), p.inner().to_string());
                    }
                    source = err.source();
                }
                ApiError::invalid("", e.body_text())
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
        ApiError::invalid("", rejection.body_text())
    }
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
}

//! `POST /v1/states`: the start state a plan's nominal simulation has at a
//! time T, with robots going down then (`weldpath state`). States feed
//! `POST /v1/simulate` and jobs with a `start_state`.

use axum::Json;
use axum::extract::State;
use serde::{Deserialize, Serialize};
use serde_json::Value;
use utoipa::ToSchema;
use utoipa::openapi::{RefOr, Schema};

use super::AppState;
use super::error::{ApiError, Problem};
use super::extract::ApiJson;
use super::layouts::request_layout;
use crate::domain::layout::Layout;
use crate::domain::plan::Plan;
use crate::domain::simulator::{DEFAULT_LAMBDA, Simulator};
use crate::domain::start_state::{Availability, Residual, StartState, WhenDown};

/// The start-state document (see the README's "Re-planning from the shop
/// floor's state"): documented here, parsed and validated by the domain.
pub struct StartStateDocument;

impl utoipa::PartialSchema for StartStateDocument {
    fn schema() -> RefOr<Schema> {
        let time = serde_json::json!({"type": "number", "description": "s"});
        let point = serde_json::json!({"type": "array", "items": {"type": "number"}, "minItems": 2, "maxItems": 2});
        let doc = serde_json::json!({
            "type": "object",
            "description": "Where the shop floor stands at t0: the welds done, every robot's position, motion under way, pending start and availability.",
            "required": ["t0", "robots"],
            "additionalProperties": false,
            "properties": {
                "t0": time,
                "done": {"type": "array", "items": {"type": "string"}, "description": "Weld ids done; a cycle under way at t0 counts as done."},
                "not_before": {"type": "object", "additionalProperties": time, "description": "Weld id → the earliest start of its approach (late workpieces), s."},
                "robots": {"type": "array", "items": {
                    "type": "object", "required": ["id", "position", "heading"], "additionalProperties": false,
                    "properties": {
                        "id": {"type": "string"},
                        "position": point, "heading": point,
                        "in_progress": {"oneOf": [{"type": "null"}, {"type": "object", "required": ["kind", "from", "to", "start", "end"],
                            "additionalProperties": false,
                            "properties": {"kind": {"type": "string", "enum": ["approach", "descend", "sense", "weld", "ascend", "retreat", "service", "return"]},
                                "weld": {"type": ["string", "null"]}, "from": point, "to": point, "start": time, "end": time}}]},
                        "pending": {"oneOf": [{"type": "null"}, {"type": "object", "required": ["time", "rank"], "additionalProperties": false,
                            "properties": {"time": time, "rank": {"type": "integer", "minimum": 0},
                                "waiting_for": {"type": ["string", "null"]}}}]},
                        "available_from": {"oneOf": [{"type": "null"}, {"type": "number"}, {"type": "string", "enum": ["never"]}],
                            "description": "null: available; a time: down until then; \"never\": down for good."},
                        "when_down": {"type": "string", "enum": ["in_place", "absent"], "default": "in_place"}
                    }}}
            }
        });
        // A literal that is a valid schema by construction.
        serde_json::from_value(doc).map_or_else(|_| RefOr::T(Schema::default()), RefOr::T)
    }
}

impl ToSchema for StartStateDocument {}

/// A robot going down at T.
#[derive(Debug, Clone, Serialize, Deserialize, ToSchema)]
#[serde(deny_unknown_fields)]
pub struct DownRobot {
    /// The robot's id.
    pub robot: String,
    /// Until when it is down, s; omitted or null: for good.
    pub until: Option<f64>,
    /// `in_place` (default): it stands and blocks; `absent`: lifted out of the way.
    #[schema(value_type = Option<String>)]
    pub when_down: Option<WhenDown>,
}

/// `POST /v1/states`: a layout (stored or inline), a plan, a time and the robots that go down.
#[derive(Debug, Clone, Serialize, Deserialize, ToSchema)]
#[serde(deny_unknown_fields)]
pub struct StateRequest {
    /// A stored layout's id; give this or `layout`.
    pub layout_id: Option<String>,
    /// An inline layout document; give this or `layout_id`.
    #[schema(value_type = Option<Object>)]
    pub layout: Option<Value>,
    /// The plan, `{"sequences": {"R1": ["W1", ...]}}`.
    #[schema(value_type = Object)]
    pub plan: Value,
    /// The time of the state, s.
    pub at: f64,
    /// Robots that go down at `at`.
    #[serde(default)]
    pub down: Vec<DownRobot>,
}

/// Validates a start state against a layout: 422 with the pointer of each
/// problem under `prefix`.
pub fn residual(layout: &Layout, doc: &Value, prefix: &str) -> Result<Residual, ApiError> {
    let state = StartState::from_value(doc).map_err(|p| ApiError::problems(prefix, p))?;
    state.residual(layout).map_err(|p| ApiError::problems(prefix, p))
}

/// The start state of a plan's nominal simulation at `at`.
#[utoipa::path(
    post, path = "/v1/states", tag = "simulate", request_body = StateRequest,
    responses(
        (status = 200, description = "The start state at `at`, as `weldpath state` writes it.", body = StartStateDocument),
        (status = 400, description = "Malformed JSON.", body = Problem, content_type = "application/problem+json"),
        (status = 413, description = "Body too large.", body = Problem, content_type = "application/problem+json"),
        (status = 415, description = "Not `application/json`.", body = Problem, content_type = "application/problem+json"),
        (status = 422, description = "Invalid layout, plan, time or robot.", body = Problem, content_type = "application/problem+json"),
    )
)]
pub async fn create_state(
    State(state): State<AppState>,
    ApiJson(request): ApiJson<StateRequest>,
) -> Result<Json<Value>, ApiError> {
    let layout = request_layout(&state, request.layout_id.as_deref(), request.layout.as_ref()).await?;
    let plan = Plan::from_value(&layout, &request.plan).map_err(|p| ApiError::problems("/plan", p))?;
    if !(request.at.is_finite() && request.at >= 0.0) {
        return Err(ApiError::invalid("/at", "must be a finite time ≥ 0 s"));
    }
    let mut down = Vec::with_capacity(request.down.len());
    for (i, d) in request.down.iter().enumerate() {
        let Some(r) = layout.robot_index(&d.robot) else {
            return Err(ApiError::invalid(format!("/down/{i}/robot"), format!("unknown robot {:?}", d.robot)));
        };
        if down.iter().any(|&(x, _, _)| x == r) {
            return Err(ApiError::invalid(format!("/down/{i}/robot"), format!("robot {:?} is listed twice", d.robot)));
        }
        let avail = match d.until {
            None => Availability::Never,
            Some(t) if t.is_finite() && t >= 0.0 => Availability::Until(t),
            Some(_) => return Err(ApiError::invalid(format!("/down/{i}/until"), "must be a finite time ≥ 0 s")),
        };
        down.push((r, avail, d.when_down.unwrap_or_default()));
    }
    let at = request.at;
    let doc = tokio::task::spawn_blocking(move || {
        Simulator::new(&layout, DEFAULT_LAMBDA).state_at(&plan, at, &down).map(|s| s.to_value())
    })
    .await
    .map_err(|e| ApiError::internal(&e))?
    .map_err(|e| ApiError::internal(&e))?;
    Ok(Json(doc))
}

#[cfg(test)]
mod tests {
    use utoipa::PartialSchema;

    #[test]
    fn the_state_schema_is_the_documented_literal_not_an_empty_fallback() {
        let schema = serde_json::to_value(super::StartStateDocument::schema()).unwrap();
        assert_eq!(schema["required"], serde_json::json!(["t0", "robots"]));
        let robot = &schema["properties"]["robots"]["items"]["properties"];
        for key in ["id", "position", "heading", "in_progress", "pending", "available_from", "when_down"] {
            assert!(robot.get(key).is_some(), "{key}");
        }
    }
}

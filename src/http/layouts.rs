//! `/v1/layouts`: store, list, fetch and delete layouts.

use axum::extract::State;
use axum::http::{StatusCode, header};
use axum::response::IntoResponse;
use serde_json::Value;

use super::AppState;
use super::dto::{LayoutDetail, LayoutInfo, LayoutPage};
use super::error::{ApiError, Problem};
use super::extract::{ApiJson, ApiPath, ApiQuery};
use super::pagination::{PageQuery, page};
use crate::db::layouts::NewLayout;
use crate::domain::layout::Layout;

/// Validates a layout document within the service's layout limits;
/// problems are reported under `prefix` (a JSON pointer).
pub fn validate_layout(state: &AppState, doc: &Value, prefix: &str) -> Result<Layout, ApiError> {
    Layout::from_value_within(doc, &state.limits.layout).map_err(|p| ApiError::problems(prefix, p))
}

/// The layout of a request that gives either `layout_id` or an inline `layout`.
pub async fn request_layout(
    state: &AppState,
    layout_id: Option<&str>,
    layout: Option<&Value>,
) -> Result<Layout, ApiError> {
    match (layout_id, layout) {
        (Some(id), None) => {
            let (_, doc) = state
                .db
                .layout(id)
                .await?
                .ok_or_else(|| ApiError::invalid("/layout_id", format!("no stored layout with id {id:?}")))?;
            validate_layout(state, &doc, "/layout")
        }
        (None, Some(doc)) => validate_layout(state, doc, "/layout"),
        (Some(_), Some(_)) => Err(ApiError::invalid("", "give either `layout_id` or `layout`, not both")),
        (None, None) => Err(ApiError::invalid("", "give `layout_id` or `layout`")),
    }
}

/// Validates and stores a layout.
#[utoipa::path(
    post, path = "/v1/layouts", tag = "layouts",
    request_body(content = super::documents::LayoutDocument, description = "A layout document (the format `weldpath simulate` reads).",
        example = json!({"name": "cell A", "table": {"width": 2000, "height": 1000},
            "defaults": {"travel_speed": 100, "weld_speed": 10, "descend_time": 0, "sense_time": 0, "ascend_time": 0, "service_time": 0},
            "interference": {"delta_along": 100, "delta_across": 100},
            "robots": [{"id": "R1", "home": [0, 0], "reach": {"min": [0, 0], "max": [2000, 1000]}}],
            "workpieces": [{"id": "P", "origin": [0, 0], "welds": [{"id": "W1", "start": [1000, 0], "end": [1000, 300]}]}]})),
    responses(
        (status = 201, description = "Stored; `Location` names the new layout.", body = LayoutInfo,
            headers(("Location" = String, description = "`/v1/layouts/{id}`"))),
        (status = 400, description = "Malformed JSON.", body = Problem, content_type = "application/problem+json"),
        (status = 413, description = "Body too large.", body = Problem, content_type = "application/problem+json"),
        (status = 415, description = "Not `application/json`.", body = Problem, content_type = "application/problem+json"),
        (status = 422, description = "Invalid layout; `errors` lists each problem.", body = Problem, content_type = "application/problem+json"),
    )
)]
pub async fn create_layout(
    State(state): State<AppState>,
    ApiJson(doc): ApiJson<Value>,
) -> Result<impl IntoResponse, ApiError> {
    let layout = validate_layout(&state, &doc, "")?;
    let id = super::new_id();
    let record = state
        .db
        .insert_layout(NewLayout {
            id: &id,
            name: layout.name.as_deref(),
            document: layout.document(),
            welds: layout.welds.len(),
            robots: layout.robots.len(),
        })
        .await?;
    let location = format!("/v1/layouts/{id}");
    Ok((StatusCode::CREATED, [(header::LOCATION, location)], ApiJson(LayoutInfo::from(record))))
}

/// Lists stored layouts, newest first.
#[utoipa::path(
    get, path = "/v1/layouts", tag = "layouts", params(PageQuery),
    responses(
        (status = 200, description = "A page of layouts.", body = LayoutPage),
        (status = 422, description = "Bad `page_size` or `page_token`.", body = Problem, content_type = "application/problem+json"),
    )
)]
pub async fn list_layouts(
    State(state): State<AppState>,
    ApiQuery(query): ApiQuery<PageQuery>,
) -> Result<ApiJson<LayoutPage>, ApiError> {
    let (size, before) = query.resolve()?;
    let rows = state.db.layouts(before, size + 1).await?;
    let (items, next_page_token) = page(rows, size, |r| r.seq, LayoutInfo::from);
    Ok(ApiJson(LayoutPage { items, next_page_token }))
}

/// Fetches a layout with its document.
#[utoipa::path(
    get, path = "/v1/layouts/{id}", tag = "layouts",
    params(("id" = String, Path, description = "Layout id.")),
    responses(
        (status = 200, description = "The layout.", body = LayoutDetail),
        (status = 404, description = "No such layout.", body = Problem, content_type = "application/problem+json"),
    )
)]
pub async fn get_layout(
    State(state): State<AppState>,
    ApiPath(id): ApiPath<String>,
) -> Result<ApiJson<LayoutDetail>, ApiError> {
    let (record, layout) = state.db.layout(&id).await?.ok_or_else(|| ApiError::not_found("layout", &id))?;
    Ok(ApiJson(LayoutDetail { info: record.into(), layout }))
}

/// Deletes a layout; jobs keep their own copies.
#[utoipa::path(
    delete, path = "/v1/layouts/{id}", tag = "layouts",
    params(("id" = String, Path, description = "Layout id.")),
    responses(
        (status = 204, description = "Deleted."),
        (status = 404, description = "No such layout.", body = Problem, content_type = "application/problem+json"),
    )
)]
pub async fn delete_layout(
    State(state): State<AppState>,
    ApiPath(id): ApiPath<String>,
) -> Result<StatusCode, ApiError> {
    if state.db.delete_layout(&id).await? {
        Ok(StatusCode::NO_CONTENT)
    } else {
        Err(ApiError::not_found("layout", &id))
    }
}

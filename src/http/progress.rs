//! A job's progress and outcome: stored generations, the live
//! server-sent-event stream and the result.

use std::convert::Infallible;

use axum::extract::State;
use axum::http::HeaderMap;
use axum::response::sse::{Event, KeepAlive, Sse};
use futures_util::Stream;
use serde::Deserialize;
use serde_json::Value;
use tokio::sync::{mpsc, watch};
use tokio_stream::wrappers::ReceiverStream;
use utoipa::IntoParams;

use super::AppState;
use super::dto::{AnyJobResult, GenerationPage};
use super::error::{ApiError, Problem};
use super::extract::{ApiJson, ApiPath, ApiQuery};
use super::live::{Snapshot, progress_event};
use crate::db::jobs::JobStatus;

/// Default and largest `limit` of `GET /v1/jobs/{id}/generations`.
const DEFAULT_LIMIT: u32 = 100;
/// See [`DEFAULT_LIMIT`].
const MAX_LIMIT: u32 = 1000;
/// Generations read per query when replaying.
const REPLAY_CHUNK: u32 = 500;

/// The query of `GET /v1/jobs/{id}/generations`.
#[derive(Debug, Clone, Default, Deserialize, IntoParams)]
#[into_params(parameter_in = Query)]
pub struct GenerationQuery {
    /// First generation to return, at most 2⁶³ − 1 (default 0).
    pub from: Option<u64>,
    /// Most records to return, 1 to 1000 (default 100).
    #[param(minimum = 1, maximum = 1000)]
    pub limit: Option<u32>,
}

/// Lists a job's per-generation records.
#[utoipa::path(
    get, path = "/v1/jobs/{id}/generations", tag = "progress",
    params(("id" = String, Path, description = "Job id."), GenerationQuery),
    responses(
        (status = 200, description = "Records in generation order.", body = GenerationPage),
        (status = 404, description = "No such job.", body = Problem, content_type = "application/problem+json"),
        (status = 422, description = "Bad `from` or `limit`.", body = Problem, content_type = "application/problem+json"),
    )
)]
pub async fn list_generations(
    State(state): State<AppState>,
    ApiPath(id): ApiPath<String>,
    ApiQuery(query): ApiQuery<GenerationQuery>,
) -> Result<ApiJson<GenerationPage>, ApiError> {
    let limit = query.limit.unwrap_or(DEFAULT_LIMIT);
    if !(1..=MAX_LIMIT).contains(&limit) {
        return Err(ApiError::invalid("limit", format!("must be in [1, {MAX_LIMIT}], got {limit}")));
    }
    let from = query.from.unwrap_or(0);
    if i64::try_from(from).is_err() {
        return Err(ApiError::invalid("from", format!("must be at most {}, got {from}", i64::MAX)));
    }
    if state.db.job_status(&id).await?.is_none() {
        return Err(ApiError::not_found("job", &id));
    }
    let rows = state.db.generations(&id, from, limit).await?;
    let next_from = (rows.len() == limit as usize).then(|| rows.last().map(|r| r.generation + 1)).flatten();
    Ok(ApiJson(GenerationPage { items: rows, next_from }))
}

/// Streams a job's progress as server-sent events.
///
/// One `progress` event per generation (the event id is the generation
/// number), at most about 4 per second: when generations come faster, the
/// newest one is sent and older unsent ones are skipped. A final `status`
/// event with the job body ends the stream. With `Last-Event-ID`, every
/// stored generation after that id is replayed first.
#[utoipa::path(
    get, path = "/v1/jobs/{id}/events", tag = "progress",
    params(("id" = String, Path, description = "Job id."),
        ("Last-Event-ID" = Option<u64>, Header, description = "Replay stored generations after this one: a generation number, at most 2⁶³ − 1.")),
    responses(
        (status = 200, description = "`text/event-stream`: `progress` events (id: the generation, data: `Generation`, `ranked` null) and a final `status` event (data: `Job`); `x-itemSchema` describes both.",
            content_type = "text/event-stream", body = String),
        (status = 404, description = "No such job.", body = Problem, content_type = "application/problem+json"),
        (status = 422, description = "`Last-Event-ID` is not a generation number.", body = Problem, content_type = "application/problem+json"),
    )
)]
pub async fn job_events(
    State(state): State<AppState>,
    ApiPath(id): ApiPath<String>,
    headers: HeaderMap,
) -> Result<Sse<impl Stream<Item = Result<Event, Infallible>>>, ApiError> {
    let last_id = last_event_id(&headers)?;
    if state.db.job_status(&id).await?.is_none() {
        return Err(ApiError::not_found("job", &id));
    }
    // Subscribed before the replay, so nothing published meanwhile is missed.
    let live = state.live.subscribe(&state.db, state.pool.shutdown_signal(), &id);
    let (tx, rx) = mpsc::channel::<Result<Event, Infallible>>(64);
    tokio::spawn(stream_events(state, id, last_id, live, tx));
    Ok(Sse::new(ReceiverStream::new(rx)).keep_alive(KeepAlive::default()))
}

/// The `Last-Event-ID` header: a generation number up to `i64::MAX`, if given.
fn last_event_id(headers: &HeaderMap) -> Result<Option<u64>, ApiError> {
    let Some(value) = headers.get("last-event-id") else { return Ok(None) };
    let text = value.to_str().unwrap_or("").trim();
    match text.parse::<i64>() {
        Ok(n) if n >= 0 => Ok(Some(n as u64)),
        _ => Err(ApiError::invalid(
            "Last-Event-ID",
            format!("must be a generation number in [0, {}], got {text:?}", i64::MAX),
        )),
    }
}

/// Feeds one SSE stream until the job ends, the client leaves or the service stops.
///
/// The stream follows the job's shared reader ([`LiveProgress`](super::live::LiveProgress));
/// only the `Last-Event-ID` replay reads the database for this client alone.
async fn stream_events(
    state: AppState,
    id: String,
    last_id: Option<u64>,
    mut live: watch::Receiver<Snapshot>,
    tx: mpsc::Sender<Result<Event, Infallible>>,
) {
    let mut shutdown = state.pool.shutdown_signal();
    let mut sent = last_id;
    if let Some(after) = last_id {
        let mut from = after.saturating_add(1);
        loop {
            let Ok(rows) = state.db.generations(&id, from, REPLAY_CHUNK).await else { return };
            let n = rows.len();
            for row in rows {
                from = row.generation + 1;
                sent = Some(row.generation);
                if tx.send(Ok(progress_event(row))).await.is_err() {
                    return;
                }
            }
            if n < REPLAY_CHUNK as usize {
                break;
            }
        }
    }
    loop {
        let snapshot = live.borrow_and_update().clone();
        if let Some((generation, event)) = snapshot.latest
            && sent.is_none_or(|s| generation > s)
        {
            sent = Some(generation);
            if tx.send(Ok(event)).await.is_err() {
                return;
            }
        }
        if let Some(status) = snapshot.finished {
            let _ = tx.send(Ok(status)).await;
            return;
        }
        tokio::select! {
            changed = live.changed() => if changed.is_err() {
                // The reader stopped without a final value (the job is gone,
                // the database failed or the service stops).
                return;
            },
            _ = tx.closed() => return,
            _ = shutdown.changed() => return,
        }
    }
}

/// Fetches a finished job's result: the best plan and the `weldpath solve` summary.
#[utoipa::path(
    get, path = "/v1/jobs/{id}/result", tag = "progress",
    params(("id" = String, Path, description = "Job id.")),
    responses(
        (status = 200, description = "The result (for a cancelled job, the best found before it stopped). A makespan job's is `SolveResult`; a robust job's (`mode: robust`) is `RobustResult`: the fastest deadlock-free schedule (the lowest-J one if none is deadlock-free), the knee point, the most robust schedule, the front's size and hypervolume, and `plan` = the fastest schedule's plan.", body = AnyJobResult),
        (status = 404, description = "No such job.", body = Problem, content_type = "application/problem+json"),
        (status = 409, description = "The job has not finished, failed, or was cancelled before it started.", body = Problem, content_type = "application/problem+json"),
    )
)]
pub async fn job_result(
    State(state): State<AppState>,
    ApiPath(id): ApiPath<String>,
) -> Result<ApiJson<Value>, ApiError> {
    let status = state.db.job_status(&id).await?.ok_or_else(|| ApiError::not_found("job", &id))?;
    if !status.is_finished() {
        return Err(ApiError::conflict(format!("the job is {}; its result exists once it finishes", status.as_str())));
    }
    match state.db.result(&id).await? {
        Some(result) => Ok(ApiJson(result)),
        None if status == JobStatus::Failed => Err(ApiError::conflict("the job failed; it has no result")),
        None => Err(ApiError::conflict("the job was cancelled before it started; it has no result")),
    }
}

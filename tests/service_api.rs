//! The HTTP API end to end: the real service on port 0 with a temporary database.

mod app;

use std::collections::HashSet;
use std::sync::atomic::AtomicBool;
use std::time::{Duration, Instant};

use app::{Options, assert_problem, example, example_json, long_job, spawn_app, spawn_app_with};
use reqwest::StatusCode;
use serde_json::{Value, json};
use weldpath::domain::layout::{Layout, LayoutLimits};
use weldpath::domain::optimizer::params::ParameterRequest;
use weldpath::domain::optimizer::solver::{NoObserver, Solver};
use weldpath::domain::plan::Plan;
use weldpath::domain::simulator::Simulator;
use weldpath::http::Limits;

/// The result the domain solver gives for these parameters, as `weldpath solve --out` writes it.
fn reference_result(layout: &Value, request: ParameterRequest) -> Value {
    let layout = Layout::from_value(layout).unwrap();
    let params = request.resolve(0, 1).unwrap();
    let mut solver = Solver::new(&layout, params, None).unwrap();
    let reason = solver.run(&mut NoObserver, &AtomicBool::new(false)).unwrap();
    serde_json::to_value(solver.result(reason).unwrap()).unwrap()
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn a_job_runs_from_submission_to_result() {
    let app = spawn_app().await;
    let layout = example_json("tiny-deadlock.json");
    let layout_id = app.store_layout(&layout).await;

    let r = app
        .post(
            "/v1/jobs",
            &json!({"layout_id": layout_id, "parameters": {"population": 10, "generations": 60, "seed": 9}}),
        )
        .await;
    assert_eq!(r.status(), StatusCode::ACCEPTED);
    let location = r.headers()["location"].to_str().unwrap().to_string();
    let job: Value = r.json().await.unwrap();
    let id = job["id"].as_str().unwrap();
    assert_eq!(location, format!("/v1/jobs/{id}"));
    assert_eq!(job["layout_id"], json!(layout_id));
    assert_eq!(job["parameters"]["seed"], json!(9));
    assert_eq!(job["parameters"]["threads"], json!(1), "jobs are single-threaded by default");
    assert_eq!(job["parameters"]["population"], json!(10));
    assert!(job["created_at"].is_string());
    assert_eq!(job["stop_reason"], Value::Null, "not stopped yet");

    let done = app.wait_finished(id).await;
    assert_eq!(done["status"], "succeeded", "{done}");
    assert_eq!(done["stop_reason"], "generations");
    assert!(done["started_at"].is_string() && done["finished_at"].is_string());
    assert_eq!(done["progress"]["generation"], json!(60));

    let (status, result) = app.get_json(&format!("/v1/jobs/{id}/result")).await;
    assert_eq!(status, StatusCode::OK);
    let reference = reference_result(
        &layout,
        ParameterRequest {
            population: Some(10),
            generations: Some(60),
            seed: Some(9),
            threads: Some(1),
            ..Default::default()
        },
    );
    for key in
        ["objective", "makespan", "deadlocks", "plan", "generations", "evaluations", "baseline", "seed", "robots"]
    {
        assert_eq!(result[key], reference[key], "{key}");
    }
    assert_eq!(result["stop_reason"], "generations");

    // Every generation is stored, 0 to 60, with ranked values.
    let (status, page) = app.get_json(&format!("/v1/jobs/{id}/generations?from=0&limit=50")).await;
    assert_eq!(status, StatusCode::OK);
    assert_eq!(page["items"].as_array().unwrap().len(), 50);
    assert_eq!(page["next_from"], json!(50));
    let (_, rest) = app.get_json(&format!("/v1/jobs/{id}/generations?from=50&limit=50")).await;
    let rest = rest["items"].as_array().unwrap().clone();
    assert_eq!(rest.len(), 11);
    assert_eq!(rest.last().unwrap()["generation"], json!(60));
    let last = rest.last().unwrap();
    assert_eq!(last["ranked"].as_array().unwrap().len(), 10);
    assert_eq!(last["best_objective"], result["objective"]);
    assert!(last["mean_objective"].as_f64().unwrap() >= last["best_objective"].as_f64().unwrap());

    // The layout can be deleted; the job keeps its own copy.
    let r = app.client.delete(app.url(&format!("/v1/layouts/{layout_id}"))).send().await.unwrap();
    assert_eq!(r.status(), StatusCode::NO_CONTENT);
    assert_eq!(app.get_json(&format!("/v1/jobs/{id}/result")).await.0, StatusCode::OK);
    app.stop().await;
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn the_job_list_says_why_each_run_stopped() {
    let app = spawn_app().await;
    let layout_id = app.store_layout(&example_json("tiny-wait.json")).await;
    let stagnated = app
        .submit(&json!({"layout_id": layout_id, "parameters": {"population": 4, "generations": 100000, "stagnation_generations": 3}}))
        .await;
    let timed = app
        .submit(&json!({"layout_id": layout_id, "parameters": {"population": 4, "generations": 10000000, "stagnation_generations": 10000000, "time_limit_s": 0.3}}))
        .await;
    let stagnated = stagnated["id"].as_str().unwrap();
    let timed = timed["id"].as_str().unwrap();
    assert_eq!(app.wait_finished(stagnated).await["status"], "succeeded");
    assert_eq!(app.wait_finished(timed).await["status"], "succeeded");
    let (status, list) = app.get_json("/v1/jobs").await;
    assert_eq!(status, StatusCode::OK);
    let reason = |id: &str| {
        list["items"].as_array().unwrap().iter().find(|j| j["id"] == id).map(|j| j["stop_reason"].clone()).unwrap()
    };
    assert_eq!(reason(stagnated), "stagnation");
    assert_eq!(reason(timed), "time_limit");
    let (_, result) = app.get_json(&format!("/v1/jobs/{timed}/result")).await;
    assert_eq!(result["stop_reason"], "time_limit", "the list agrees with the result");
    app.stop().await;
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn an_inline_layout_and_a_warm_start_are_accepted() {
    let app = spawn_app().await;
    let warm = example_json("tiny-wait.plan.json");
    let job = app
        .submit(&json!({"layout": example_json("tiny-wait.json"), "warm_start_plan": warm,
            "parameters": {"population": 6, "generations": 5, "strategy": "paper", "local_search": false}}))
        .await;
    assert_eq!(job["layout_id"], Value::Null);
    assert_eq!(job["parameters"]["strategy"], "paper");
    let id = job["id"].as_str().unwrap();
    assert_eq!(app.wait_finished(id).await["status"], "succeeded");
    let (_, result) = app.get_json(&format!("/v1/jobs/{id}/result")).await;
    assert_eq!(result["baseline"]["source"], "warm_start");
    app.stop().await;
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn submission_is_idempotent_per_key() {
    let app = spawn_app().await;
    let layout_id = app.store_layout(&example_json("tiny-wait.json")).await;
    let body = json!({"layout_id": layout_id, "parameters": {"population": 4, "generations": 3}});
    let send = |body: Value, key: &'static str| {
        let request = app.client.post(app.url("/v1/jobs")).header("Idempotency-Key", key).json(&body);
        async move { request.send().await.unwrap() }
    };
    let first = send(body.clone(), "key-1").await;
    assert_eq!(first.status(), StatusCode::ACCEPTED);
    let first: Value = first.json().await.unwrap();
    let again = send(body.clone(), "key-1").await;
    assert_eq!(again.status(), StatusCode::OK);
    assert!(again.headers().contains_key("location"));
    let again: Value = again.json().await.unwrap();
    assert_eq!(again["id"], first["id"]);
    assert_eq!(again["parameters"]["seed"], first["parameters"]["seed"], "the original job, seed and all");

    let changed = json!({"layout_id": layout_id, "parameters": {"population": 5, "generations": 3}});
    assert_problem(
        send(changed.clone(), "key-1").await,
        StatusCode::UNPROCESSABLE_ENTITY,
        "/problems/idempotency-key-reused",
    )
    .await;
    let other = send(changed, "key-2").await;
    assert_eq!(other.status(), StatusCode::ACCEPTED);
    let other: Value = other.json().await.unwrap();
    assert_ne!(other["id"], first["id"]);
    // Without a key every submission is a new job.
    let a = app.submit(&body).await;
    let b = app.submit(&body).await;
    assert_ne!(a["id"], b["id"]);
    app.stop().await;
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn cancelling_keeps_the_best_so_far() {
    let app = spawn_app_with(Options { workers: 1, ..Options::default() }).await;
    let layout_id = app.store_layout(&example_json("tiny-wait.json")).await;
    let running = app.submit(&long_job(&layout_id)).await;
    let running_id = running["id"].as_str().unwrap();
    let queued = app.submit(&long_job(&layout_id)).await;
    let queued_id = queued["id"].as_str().unwrap();
    app.wait_for(running_id, Duration::from_secs(30), |j| j["progress"]["generation"].as_u64() > Some(5)).await;
    assert_eq!(app.get_json(&format!("/v1/jobs/{queued_id}")).await.1["status"], "queued");
    assert_problem(app.get(&format!("/v1/jobs/{running_id}/result")).await, StatusCode::CONFLICT, "/problems/conflict")
        .await;

    // A queued job is cancelled at once and has no result.
    let r = app.post(&format!("/v1/jobs/{queued_id}/cancel"), &json!({})).await;
    assert_eq!(r.status(), StatusCode::ACCEPTED);
    let body: Value = r.json().await.unwrap();
    assert_eq!(body["status"], "cancelled");
    assert_eq!(body["stop_reason"], Value::Null, "it never ran");
    assert_problem(app.get(&format!("/v1/jobs/{queued_id}/result")).await, StatusCode::CONFLICT, "/problems/conflict")
        .await;

    // A running job stops within a generation and keeps its best plan.
    let asked = Instant::now();
    let r = app.client.post(app.url(&format!("/v1/jobs/{running_id}/cancel"))).send().await.unwrap();
    assert_eq!(r.status(), StatusCode::ACCEPTED);
    let done = app.wait_finished(running_id).await;
    assert!(asked.elapsed() < Duration::from_secs(5));
    assert_eq!(done["status"], "cancelled");
    assert_eq!(done["stop_reason"], "cancelled");
    let (status, result) = app.get_json(&format!("/v1/jobs/{running_id}/result")).await;
    assert_eq!(status, StatusCode::OK);
    assert_eq!(result["stop_reason"], "cancelled");
    assert!(result["plan"]["sequences"].is_object());

    // Cancelling a finished job is a conflict; an unknown one is not found.
    assert_problem(
        app.post(&format!("/v1/jobs/{running_id}/cancel"), &json!({})).await,
        StatusCode::CONFLICT,
        "/problems/conflict",
    )
    .await;
    assert_problem(app.post("/v1/jobs/nope/cancel", &json!({})).await, StatusCode::NOT_FOUND, "/problems/not-found")
        .await;
    app.stop().await;
}

/// The events of an SSE response body: (event, id, data).
async fn read_events(mut r: reqwest::Response) -> Vec<(String, Option<u64>, Value)> {
    let mut text = String::new();
    let deadline = Instant::now() + Duration::from_secs(60);
    while let Some(chunk) =
        tokio::time::timeout_at(deadline.into(), r.chunk()).await.expect("stream ends in time").unwrap()
    {
        text.push_str(std::str::from_utf8(&chunk).unwrap());
    }
    text.split("\n\n")
        .filter_map(|block| {
            let mut event = None;
            let mut id = None;
            let mut data = None;
            for line in block.lines() {
                if let Some(v) = line.strip_prefix("event: ") {
                    event = Some(v.to_string());
                } else if let Some(v) = line.strip_prefix("id: ") {
                    id = v.parse().ok();
                } else if let Some(v) = line.strip_prefix("data: ") {
                    data = serde_json::from_str(v).ok();
                }
            }
            Some((event?, id, data?))
        })
        .collect()
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn events_stream_progress_then_status_and_replay_after_last_event_id() {
    let app = spawn_app().await;
    let layout_id = app.store_layout(&example_json("tiny-wait.json")).await;
    let job = app
        .submit(&json!({"layout_id": layout_id, "parameters": {"population": 6, "generations": 3000, "stagnation_generations": 100000, "seed": 2}}))
        .await;
    let id = job["id"].as_str().unwrap();
    let started = Instant::now();
    let r = app.get(&format!("/v1/jobs/{id}/events")).await;
    assert_eq!(r.status(), StatusCode::OK);
    assert!(r.headers()["content-type"].to_str().unwrap().starts_with("text/event-stream"));
    let events = read_events(r).await;
    let seconds = started.elapsed().as_secs_f64();
    let (last, progress) = events.split_last().expect("events");
    assert_eq!(last.0, "status");
    assert_eq!(last.2["status"], "succeeded");
    assert!(!progress.is_empty());
    assert!(progress.iter().all(|(e, id, d)| e == "progress" && *id == d["generation"].as_u64()));
    let ids: Vec<u64> = progress.iter().map(|(_, id, _)| id.unwrap()).collect();
    assert!(ids.windows(2).all(|w| w[0] < w[1]), "increasing: {ids:?}");
    assert_eq!(*ids.last().unwrap(), 3000, "the newest generation is never dropped");
    assert!(ids.len() as f64 <= seconds * 4.0 + 3.0, "throttled: {} events in {seconds:.2} s", ids.len());

    // Reconnecting with Last-Event-ID replays every stored generation after it.
    let r =
        app.client.get(app.url(&format!("/v1/jobs/{id}/events"))).header("Last-Event-ID", "2990").send().await.unwrap();
    let events = read_events(r).await;
    let ids: Vec<u64> = events.iter().filter(|e| e.0 == "progress").map(|e| e.1.unwrap()).collect();
    assert_eq!(ids, (2991..=3000).collect::<Vec<_>>());
    assert_eq!(events.last().unwrap().0, "status");
    assert_problem(app.get("/v1/jobs/unknown/events").await, StatusCode::NOT_FOUND, "/problems/not-found").await;
    app.stop().await;
}

/// A counter or gauge of `/metrics`.
async fn metric(app: &app::TestApp, name: &str) -> u64 {
    let text = app.get("/metrics").await.text().await.unwrap();
    let line = text.lines().find(|l| l.split_whitespace().next() == Some(name)).unwrap_or_else(|| panic!("{name}"));
    line.split_whitespace().nth(1).unwrap().parse().unwrap()
}

/// A service's `--recordings-mib` bounds each job's shelf of recorded runs:
/// with none, no bottleneck search finds its start plan's run, and the job
/// ends where it does with the default shelf.
#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn a_service_without_room_for_recordings_finds_none_and_solves_the_same() {
    let mut finished = Vec::new();
    for recordings in [weldpath::domain::optimizer::recordings::BUDGET_BYTES, 0] {
        let app = spawn_app_with(Options { workers: 1, recordings, ..Options::default() }).await;
        let layout_id = app.store_layout(&example_json("trans-panel.json")).await;
        let job = app
            .submit(&json!({"layout_id": layout_id,
                "parameters": {"population": 8, "generations": 12, "seed": 3, "threads": 1}}))
            .await;
        let id = job["id"].as_str().unwrap();
        assert_eq!(app.wait_finished(id).await["status"], "succeeded");
        let (status, mut result) = app.get_json(&format!("/v1/jobs/{id}/result")).await;
        assert_eq!(status, StatusCode::OK, "{result}");
        result.as_object_mut().unwrap().remove("elapsed_s");
        finished.push((metric(&app, "weldpath_recording_hits_total").await, result));
        app.stop().await;
    }
    assert!(finished[0].0 > 0, "no search found its start plan's run on the default shelf");
    assert_eq!(finished[1].0, 0, "a job without room for recordings found one");
    assert_eq!(finished[0].1, finished[1].1);
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn twenty_event_streams_of_one_job_share_one_database_reader() {
    let app = spawn_app().await;
    let layout_id = app.store_layout(&example_json("tiny-wait.json")).await;
    let job = app
        .submit(&json!({"layout_id": layout_id, "parameters": {"population": 6, "generations": 20000, "stagnation_generations": 100000, "seed": 2}}))
        .await;
    let id = job["id"].as_str().unwrap().to_string();
    assert_eq!(metric(&app, "weldpath_event_readers_started_total").await, 0);
    let started = Instant::now();
    let mut responses = Vec::new();
    for _ in 0..20 {
        let r = app.get(&format!("/v1/jobs/{id}/events")).await;
        assert_eq!(r.status(), StatusCode::OK);
        responses.push(r);
    }
    // Every stream is open: one reader serves them all.
    assert_eq!(metric(&app, "weldpath_event_readers_started_total").await, 1);
    let clients: Vec<_> = responses.into_iter().map(|r| tokio::spawn(read_events(r))).collect();
    let mut streams = Vec::new();
    for client in clients {
        streams.push(client.await.unwrap());
    }
    let seconds = started.elapsed().as_secs_f64();
    assert_eq!(metric(&app, "weldpath_event_readers_started_total").await, 1, "one reader for the 20 streams");
    assert_eq!(metric(&app, "weldpath_event_readers").await, 0, "the reader ends with the job");
    // The reader makes two queries per 250 ms tick; 20 polling streams would make 40.
    let reads = metric(&app, "weldpath_event_reads_total").await;
    let ticks = (seconds / 0.25).floor() as u64 + 1;
    assert!(reads <= 2 * ticks, "{reads} reads in {seconds:.2} s");
    assert!(reads >= 2, "{reads}");

    let (final_progress, final_status) = {
        let (last, rest) = streams[0].split_last().unwrap();
        (rest.last().unwrap().clone(), last.clone())
    };
    assert_eq!(final_progress.1, Some(20000));
    assert_eq!(final_status.0, "status");
    assert_eq!(final_status.2["status"], "succeeded");
    for events in &streams {
        let (last, progress) = events.split_last().expect("events");
        assert_eq!(last, &final_status, "every stream ends with the same status event");
        assert_eq!(progress.last(), Some(&final_progress), "every stream gets the final generation");
        assert!(progress.iter().all(|(e, id, d)| e == "progress" && *id == d["generation"].as_u64()));
        let ids: Vec<u64> = progress.iter().map(|(_, id, _)| id.unwrap()).collect();
        assert!(ids.windows(2).all(|w| w[0] < w[1]), "increasing: {ids:?}");
        assert!(ids.len() as f64 <= seconds * 4.0 + 3.0, "throttled: {} events in {seconds:.2} s", ids.len());
    }
    app.stop().await;
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn a_jobs_reader_ends_when_its_last_stream_leaves_and_restarts_for_the_next() {
    let app = spawn_app().await;
    let layout_id = app.store_layout(&example_json("tiny-wait.json")).await;
    let id = app.submit(&long_job(&layout_id)).await["id"].as_str().unwrap().to_string();
    let mut first = app.get(&format!("/v1/jobs/{id}/events")).await;
    let second = app.get(&format!("/v1/jobs/{id}/events")).await;
    assert!(first.chunk().await.unwrap().is_some(), "the stream carries progress");
    assert_eq!(metric(&app, "weldpath_event_readers").await, 1);
    drop((first, second));
    let started = Instant::now();
    while metric(&app, "weldpath_event_readers").await != 0 {
        assert!(started.elapsed() < Duration::from_secs(10), "the reader outlived its streams");
        tokio::time::sleep(Duration::from_millis(50)).await;
    }
    let (_, job) = app.get_json(&format!("/v1/jobs/{id}")).await;
    assert_eq!(job["status"], "running", "the reader left before the job ended: {job}");
    let mut third = app.get(&format!("/v1/jobs/{id}/events")).await;
    assert!(third.chunk().await.unwrap().is_some());
    assert_eq!(metric(&app, "weldpath_event_readers").await, 1);
    assert_eq!(metric(&app, "weldpath_event_readers_started_total").await, 2);
    drop(third);
    app.post(&format!("/v1/jobs/{id}/cancel"), &json!({})).await;
    app.stop().await;
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn lists_are_paginated_newest_first() {
    let app = spawn_app().await;
    let mut layout = example_json("tiny-wait.json");
    let mut ids = Vec::new();
    for i in 0..25 {
        layout["name"] = json!(format!("layout {i}"));
        ids.push(app.store_layout(&layout).await);
    }
    let (status, first) = app.get_json("/v1/layouts").await;
    assert_eq!(status, StatusCode::OK);
    let items = first["items"].as_array().unwrap();
    assert_eq!(items.len(), 20);
    assert_eq!(items[0]["id"], json!(ids[24]), "newest first");
    assert_eq!(items[0]["welds"], json!(2));
    assert_eq!(items[0]["robots"], json!(2));
    let token = first["next_page_token"].as_str().unwrap();
    let (_, second) = app.get_json(&format!("/v1/layouts?page_token={token}")).await;
    let rest = second["items"].as_array().unwrap();
    assert_eq!(rest.len(), 5);
    assert_eq!(second["next_page_token"], Value::Null);
    let seen: HashSet<&str> = items.iter().chain(rest).map(|l| l["id"].as_str().unwrap()).collect();
    assert_eq!(seen.len(), 25);

    let (_, small) = app.get_json("/v1/layouts?page_size=7").await;
    assert_eq!(small["items"].as_array().unwrap().len(), 7);
    let (_, one) = app.get_json(&format!("/v1/layouts/{}", ids[3])).await;
    assert_eq!(one["name"], "layout 3");
    assert_eq!(one["layout"]["robots"].as_array().unwrap().len(), 2);

    for bad in ["page_size=0", "page_size=101", "page_token=garbage", "page_size=x"] {
        assert_problem(
            app.get(&format!("/v1/layouts?{bad}")).await,
            StatusCode::UNPROCESSABLE_ENTITY,
            "/problems/validation-error",
        )
        .await;
    }

    // Jobs: filtered by status.
    let job = app.submit(&json!({"layout_id": ids[0], "parameters": {"population": 4, "generations": 2}})).await;
    app.wait_finished(job["id"].as_str().unwrap()).await;
    let (_, succeeded) = app.get_json("/v1/jobs?status=succeeded&page_size=5").await;
    assert_eq!(succeeded["items"].as_array().unwrap().len(), 1);
    let (_, queued) = app.get_json("/v1/jobs?status=queued").await;
    assert_eq!(queued["items"], json!([]));
    assert_eq!(queued["next_page_token"], Value::Null);
    assert_problem(
        app.get("/v1/jobs?status=done").await,
        StatusCode::UNPROCESSABLE_ENTITY,
        "/problems/validation-error",
    )
    .await;
    app.stop().await;
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn every_error_is_problem_json_with_the_right_status() {
    let limits = Limits {
        max_body_bytes: 50_000,
        layout: LayoutLimits { max_welds: 100, ..LayoutLimits::DEFAULT },
        max_work: 1_000_000,
        max_queued: 1,
    };
    let app = spawn_app_with(Options { workers: 1, limits, token: None, ..Options::default() }).await;
    let layout_id = app.store_layout(&example_json("tiny-wait.json")).await;
    let post_raw = |path: &str, ct: Option<&str>, body: String| {
        let mut r = app.client.post(app.url(path)).body(body);
        if let Some(ct) = ct {
            r = r.header("content-type", ct);
        }
        async move { r.send().await.unwrap() }
    };

    // 400 malformed JSON, 415 wrong content type.
    assert_problem(
        post_raw("/v1/jobs", Some("application/json"), "{\"layout".into()).await,
        StatusCode::BAD_REQUEST,
        "/problems/malformed-json",
    )
    .await;
    assert_problem(
        post_raw("/v1/layouts", Some("text/plain"), "{}".into()).await,
        StatusCode::UNSUPPORTED_MEDIA_TYPE,
        "/problems/unsupported-media-type",
    )
    .await;
    assert_problem(
        post_raw("/v1/simulate", None, "{}".into()).await,
        StatusCode::UNSUPPORTED_MEDIA_TYPE,
        "/problems/unsupported-media-type",
    )
    .await;

    // 413 body too large.
    let big = json!({"layout": {"name": "x".repeat(60_000)}}).to_string();
    assert_problem(
        post_raw("/v1/jobs", Some("application/json"), big).await,
        StatusCode::PAYLOAD_TOO_LARGE,
        "/problems/payload-too-large",
    )
    .await;

    // 422 invalid values, with paths.
    let p = assert_problem(
        app.post("/v1/layouts", &json!({"table": 3})).await,
        StatusCode::UNPROCESSABLE_ENTITY,
        "/problems/validation-error",
    )
    .await;
    assert!(p["errors"].as_array().unwrap().iter().any(|e| e["path"] == "/table"), "{p}");
    let p = assert_problem(
        app.post("/v1/jobs", &json!({"layout_id": layout_id, "parameters": {"population": 1, "lambda": -1}})).await,
        StatusCode::UNPROCESSABLE_ENTITY,
        "/problems/validation-error",
    )
    .await;
    let paths: Vec<&str> = p["errors"].as_array().unwrap().iter().map(|e| e["path"].as_str().unwrap()).collect();
    assert_eq!(paths, ["/parameters/population", "/parameters/lambda"]);
    let p = assert_problem(
        app.post("/v1/jobs", &json!({"layout_id": layout_id, "parameters": {"popsize": 3}})).await,
        StatusCode::UNPROCESSABLE_ENTITY,
        "/problems/validation-error",
    )
    .await;
    assert_eq!(p["errors"][0]["path"], "/parameters/popsize");
    let p = assert_problem(
        app.post("/v1/jobs", &json!({"layout_id": layout_id, "parameters": {"population": "many"}})).await,
        StatusCode::UNPROCESSABLE_ENTITY,
        "/problems/validation-error",
    )
    .await;
    assert_eq!(p["errors"][0]["path"], "/parameters/population");
    for body in [
        json!({"parameters": {}}),
        json!({"layout_id": layout_id, "layout": example_json("tiny-wait.json")}),
        json!({"layout_id": "missing"}),
        json!({"layout": {"robots": []}}),
        json!({"layout_id": layout_id, "parameters": {"threads": 2}}),
        json!({"layout_id": layout_id, "parameters": {"population": 1000, "generations": 10000}}),
        json!({"layout_id": layout_id, "warm_start_plan": {"sequences": {"R9": ["W1"]}}}),
        json!({"layout_id": layout_id, "colour": "red"}),
        json!([1, 2]),
    ] {
        assert_problem(
            app.post("/v1/jobs", &body).await,
            StatusCode::UNPROCESSABLE_ENTITY,
            "/problems/validation-error",
        )
        .await;
    }
    // Too many welds.
    let mut many = example_json("tiny-wait.json");
    let welds: Vec<Value> =
        (0..101).map(|i| json!({"id": format!("W{i}"), "start": [1000, 10 + i], "end": [1000, 10 + i]})).collect();
    many["workpieces"][0]["welds"] = json!(welds);
    let p = assert_problem(
        app.post("/v1/layouts", &many).await,
        StatusCode::UNPROCESSABLE_ENTITY,
        "/problems/validation-error",
    )
    .await;
    assert!(p["detail"].as_str().unwrap().contains("limit"), "{p}");

    // 404 unknown ids and routes, 405 wrong method.
    for path in
        ["/v1/jobs/nope", "/v1/layouts/nope", "/v1/jobs/nope/result", "/v1/jobs/nope/generations", "/v2/whatever", "/"]
    {
        assert_problem(app.get(path).await, StatusCode::NOT_FOUND, "/problems/not-found").await;
    }
    let r = app.client.delete(app.url("/v1/layouts/nope")).send().await.unwrap();
    assert_problem(r, StatusCode::NOT_FOUND, "/problems/not-found").await;
    let r = app.client.put(app.url("/v1/jobs")).send().await.unwrap();
    assert_problem(r, StatusCode::METHOD_NOT_ALLOWED, "/problems/method-not-allowed").await;
    for bad in ["limit=0", "limit=5000", "from=-1"] {
        let running =
            app.submit(&json!({"layout_id": layout_id, "parameters": {"population": 4, "generations": 1}})).await;
        app.wait_finished(running["id"].as_str().unwrap()).await;
        let path = format!("/v1/jobs/{}/generations?{bad}", running["id"].as_str().unwrap());
        assert_problem(app.get(&path).await, StatusCode::UNPROCESSABLE_ENTITY, "/problems/validation-error").await;
    }

    // 409 result before the end; 429 when the queue is full.
    let long = json!({"layout_id": layout_id, "parameters": {
        "population": 4, "generations": 200_000, "stagnation_generations": 200_000, "seed": 1
    }});
    let running = app.submit(&long).await;
    let running_id = running["id"].as_str().unwrap();
    app.wait_for(running_id, Duration::from_secs(30), |j| j["status"] == "running").await;
    assert_problem(app.get(&format!("/v1/jobs/{running_id}/result")).await, StatusCode::CONFLICT, "/problems/conflict")
        .await;
    let queued = app.submit(&long).await;
    let r = app.post("/v1/jobs", &long).await;
    let retry = r.headers().get("retry-after").map(|v| v.to_str().unwrap().to_string());
    assert_problem(r, StatusCode::TOO_MANY_REQUESTS, "/problems/queue-full").await;
    assert!(retry.unwrap().parse::<u32>().unwrap() > 0);
    for id in [queued["id"].as_str().unwrap(), running_id] {
        app.post(&format!("/v1/jobs/{id}/cancel"), &json!({})).await;
        app.wait_finished(id).await;
    }

    // Simulation errors.
    let p = assert_problem(
        app.post("/v1/simulate", &json!({"layout_id": layout_id, "plan": {"sequences": {"R1": ["W1", "W1"]}}})).await,
        StatusCode::UNPROCESSABLE_ENTITY,
        "/problems/validation-error",
    )
    .await;
    assert!(p["errors"][0]["path"].as_str().unwrap().starts_with("/plan"), "{p}");
    let plan = example_json("tiny-wait.plan.json");
    assert_problem(
        app.post("/v1/simulate/compare", &json!({"layout_id": layout_id, "plans": [plan]})).await,
        StatusCode::UNPROCESSABLE_ENTITY,
        "/problems/validation-error",
    )
    .await;
    assert_problem(
        app.post("/v1/simulate", &json!({"layout_id": layout_id, "plan": plan, "lambda": -3})).await,
        StatusCode::UNPROCESSABLE_ENTITY,
        "/problems/validation-error",
    )
    .await;
    app.stop().await;
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn simulate_matches_the_cli_summary_and_compare_gives_differences() {
    let app = spawn_app().await;
    let layout_doc = example_json("tiny-wait.json");
    let plan_doc = example_json("tiny-wait.plan.json");
    let layout = Layout::from_value(&layout_doc).unwrap();
    let plan = Plan::from_value(&layout, &plan_doc).unwrap();
    let expected = serde_json::to_value(Simulator::new(&layout, 1000.0).summarize(&plan).unwrap()).unwrap();

    let (status, summary) = app.post_json("/v1/simulate", &json!({"layout": layout_doc, "plan": plan_doc})).await;
    assert_eq!(status, StatusCode::OK, "{summary}");
    assert_eq!(summary, expected);
    let layout_id = app.store_layout(&layout_doc).await;
    let (_, by_id) = app.post_json("/v1/simulate", &json!({"layout_id": layout_id, "plan": plan_doc})).await;
    assert_eq!(by_id, expected);

    let other = json!({"sequences": {"R1": ["W1", "W2"], "R2": []}});
    let (status, cmp) =
        app.post_json("/v1/simulate/compare", &json!({"layout_id": layout_id, "plans": [plan_doc, other]})).await;
    assert_eq!(status, StatusCode::OK, "{cmp}");
    assert_eq!(cmp["summaries"][0], expected);
    let a = cmp["summaries"][0]["makespan"].as_f64().unwrap();
    let b = cmp["summaries"][1]["makespan"].as_f64().unwrap();
    assert!((cmp["differences"]["makespan"].as_f64().unwrap() - (b - a)).abs() < 1e-9);
    assert_eq!(cmp["differences"]["robots"].as_array().unwrap().len(), 2);
    assert!(["a", "b", "tie"].contains(&cmp["differences"]["better"].as_str().unwrap()));

    // The trans-panel example and its plan, as in the CLI tests.
    let (status, s) = app
        .post_json(
            "/v1/simulate",
            &json!({"layout": example_json("trans-panel.json"), "plan": example_json("trans-panel.plan.json")}),
        )
        .await;
    assert_eq!(status, StatusCode::OK, "{s}");
    assert!(s["makespan"].as_f64().unwrap() > 0.0);
    app.stop().await;
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn bearer_auth_guards_everything_but_health_and_docs() {
    let app = spawn_app_with(Options { token: Some("s3cret".into()), ..Options::default() }).await;
    for path in ["/v1/jobs", "/v1/layouts", "/metrics", "/v1/jobs/x", "/nope"] {
        let p = assert_problem(app.get(path).await, StatusCode::UNAUTHORIZED, "/problems/unauthorized").await;
        assert!(p["detail"].is_string());
        let r = app.client.get(app.url(path)).bearer_auth("wrong").send().await.unwrap();
        assert_eq!(r.headers()["www-authenticate"], "Bearer");
        assert_problem(r, StatusCode::UNAUTHORIZED, "/problems/unauthorized").await;
    }
    let r = app.client.post(app.url("/v1/layouts")).json(&example_json("tiny-wait.json")).send().await.unwrap();
    assert_eq!(r.status(), StatusCode::UNAUTHORIZED);
    let r = app.client.get(app.url("/v1/jobs")).bearer_auth("s3cret").send().await.unwrap();
    assert_eq!(r.status(), StatusCode::OK);
    let r = app
        .client
        .post(app.url("/v1/layouts"))
        .bearer_auth("s3cret")
        .json(&example_json("tiny-wait.json"))
        .send()
        .await
        .unwrap();
    assert_eq!(r.status(), StatusCode::CREATED);
    for path in ["/healthz", "/readyz", "/docs/", "/docs/openapi.json", "/openapi.json"] {
        assert_eq!(app.get(path).await.status(), StatusCode::OK, "{path}");
    }
    app.stop().await;

    let open = spawn_app().await;
    for path in ["/v1/jobs", "/metrics", "/openapi.json", "/healthz"] {
        assert_eq!(open.get(path).await.status(), StatusCode::OK, "{path}");
    }
    open.stop().await;
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn fifty_concurrent_submissions_are_all_accounted_for() {
    let app = spawn_app().await;
    let layout_id = app.store_layout(&example_json("tiny-deadlock.json")).await;
    let mut tasks = Vec::new();
    for i in 0..50 {
        let client = app.client.clone();
        let url = app.url("/v1/jobs");
        let body = json!({"layout_id": layout_id, "parameters": {"population": 4, "generations": 5, "seed": i}});
        let key = format!("burst-{}", i % 45); // five repeats of earlier keys
        tasks.push(tokio::spawn(async move {
            let r = client.post(url).header("Idempotency-Key", key).json(&body).send().await.unwrap();
            (r.status(), r.json::<Value>().await.unwrap())
        }));
    }
    let mut ids = HashSet::new();
    let mut rejected = 0;
    for t in tasks {
        let (status, body) = t.await.unwrap();
        match status {
            StatusCode::ACCEPTED => assert!(ids.insert(body["id"].as_str().unwrap().to_string())),
            StatusCode::UNPROCESSABLE_ENTITY => {
                assert_eq!(body["type"], "/problems/idempotency-key-reused");
                rejected += 1;
            }
            other => panic!("unexpected {other}: {body}"),
        }
    }
    assert_eq!(ids.len(), 45);
    assert_eq!(rejected, 5);
    let mut listed = HashSet::new();
    let mut token: Option<String> = None;
    loop {
        let path = match &token {
            Some(t) => format!("/v1/jobs?page_size=100&page_token={t}"),
            None => "/v1/jobs?page_size=100".to_string(),
        };
        let (_, page) = app.get_json(&path).await;
        for j in page["items"].as_array().unwrap() {
            listed.insert(j["id"].as_str().unwrap().to_string());
        }
        match page["next_page_token"].as_str() {
            Some(t) => token = Some(t.to_string()),
            None => break,
        }
    }
    assert_eq!(listed, ids);
    for id in &ids {
        assert_eq!(app.wait_finished(id).await["status"], "succeeded");
    }
    app.stop().await;
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn health_readiness_metrics_and_docs_answer() {
    let app = spawn_app().await;
    assert_eq!(app.get_json("/healthz").await, (StatusCode::OK, json!({"status": "ok"})));
    assert_eq!(app.get_json("/readyz").await, (StatusCode::OK, json!({"status": "ready"})));
    let layout_id = app.store_layout(&example_json("tiny-wait.json")).await;
    let job = app.submit(&json!({"layout_id": layout_id, "parameters": {"population": 4, "generations": 3}})).await;
    app.wait_finished(job["id"].as_str().unwrap()).await;
    let r = app.get("/metrics").await;
    assert!(r.headers()["content-type"].to_str().unwrap().starts_with("text/plain"));
    let text = r.text().await.unwrap();
    for needle in [
        "weldpath_jobs{status=\"succeeded\"} 1",
        "weldpath_queue_depth 0",
        "weldpath_evaluations_per_second",
        "weldpath_http_request_duration_seconds_bucket{method=\"POST\",route=\"/v1/jobs\",status=\"2xx\",le=\"+Inf\"} 1",
    ] {
        assert!(text.contains(needle), "{needle} in\n{text}");
    }
    let (status, doc) = app.get_json("/openapi.json").await;
    assert_eq!(status, StatusCode::OK);
    assert_eq!(doc, serde_json::from_str::<Value>(&weldpath::http::openapi_json()).unwrap());
    let docs = app.get("/docs/").await;
    assert_eq!(docs.status(), StatusCode::OK);
    assert!(docs.text().await.unwrap().contains("swagger"));
    let _ = example("tiny-wait.json");
    app.stop().await;
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn a_job_with_n_threads_takes_n_slots() {
    let app = spawn_app().await; // two worker slots
    let layout_id = app.store_layout(&example_json("tiny-wait.json")).await;
    let mut wide = long_job(&layout_id);
    wide["parameters"]["threads"] = json!(2);
    let wide = app.submit(&wide).await;
    let wide_id = wide["id"].as_str().unwrap();
    assert_eq!(wide["parameters"]["threads"], json!(2));
    app.wait_for(wide_id, Duration::from_secs(30), |j| j["status"] == "running").await;
    let first = app.submit(&long_job(&layout_id)).await;
    let second = app.submit(&long_job(&layout_id)).await;
    tokio::time::sleep(Duration::from_millis(300)).await;
    for j in [&first, &second] {
        let id = j["id"].as_str().unwrap();
        assert_eq!(app.get_json(&format!("/v1/jobs/{id}")).await.1["status"], "queued", "both slots are taken");
    }
    let m = app.get("/metrics").await.text().await.unwrap();
    assert!(m.contains("weldpath_worker_slots_busy 2"), "{m}");
    app.post(&format!("/v1/jobs/{wide_id}/cancel"), &json!({})).await;
    for j in [&first, &second] {
        app.wait_for(j["id"].as_str().unwrap(), Duration::from_secs(30), |j| j["status"] == "running").await;
    }
    for id in [first["id"].as_str().unwrap(), second["id"].as_str().unwrap()] {
        app.post(&format!("/v1/jobs/{id}/cancel"), &json!({})).await;
        assert_eq!(app.wait_finished(id).await["status"], "cancelled");
    }
    app.stop().await;
}

/// Every leaf pointer of a JSON document.
fn leaves(v: &Value, path: String, out: &mut Vec<String>) {
    match v {
        Value::Object(m) => m.iter().for_each(|(k, v)| leaves(v, format!("{path}/{k}"), out)),
        Value::Array(a) => a.iter().enumerate().for_each(|(i, v)| leaves(v, format!("{path}/{i}"), out)),
        _ => out.push(path),
    }
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn no_input_gives_a_server_error() {
    let app = spawn_app().await;
    let layout_id = app.store_layout(&example_json("tiny-wait.json")).await;
    let deep = format!("{}{}", "[".repeat(5000), "]".repeat(5000));
    let raw = [
        "",
        "null",
        "[]",
        "\"x\"",
        "1e999",
        "-0",
        "{\"layout\":null}",
        "{\"layout_id\":5}",
        "{\"plans\":\"x\"}",
        "{\"plan\":{\"sequences\":{\"R1\":[null]}}}",
        "{\"parameters\":{\"population\":18446744073709551616}}",
        "\u{feff}{}",
        "{\"a\":\"\\ud800\"}",
        &deep,
    ];
    let routes = ["/v1/layouts", "/v1/jobs", "/v1/simulate", "/v1/simulate/compare"];
    let check = |r: reqwest::Response, what: String| async move {
        let status = r.status();
        assert!(status.as_u16() < 500, "{what}: {status}");
        if status.as_u16() >= 400 {
            assert_eq!(r.headers()["content-type"], "application/problem+json", "{what}");
        }
    };
    for route in routes {
        for body in raw {
            let r = app
                .client
                .post(app.url(route))
                .header("content-type", "application/json")
                .body(body.to_string())
                .send()
                .await
                .unwrap();
            // None of these bodies is a valid request: each one is a 4xx problem.
            let what = format!("{route} {}", &body[..body.len().min(40)]);
            assert!(r.status().is_client_error(), "{what}: {}", r.status());
            check(r, what).await;
        }
    }
    // Every value of a valid layout and plan replaced by junk of every type.
    let layout = example_json("tiny-wait.json");
    let plan = example_json("tiny-wait.plan.json");
    let mut pointers = Vec::new();
    leaves(&layout, String::new(), &mut pointers);
    let junk = [json!(null), json!(-1), json!(1e308), json!("x"), json!([]), json!({}), json!(0), json!(true)];
    for p in &pointers {
        for j in &junk {
            let mut l = layout.clone();
            *l.pointer_mut(p).unwrap() = j.clone();
            check(app.post("/v1/layouts", &l).await, format!("layout {p} = {j}")).await;
            check(app.post("/v1/simulate", &json!({"layout": l, "plan": plan})).await, format!("simulate {p} = {j}"))
                .await;
        }
    }
    let mut plan_pointers = Vec::new();
    leaves(&plan, String::new(), &mut plan_pointers);
    for p in &plan_pointers {
        for j in &junk {
            let mut bad = plan.clone();
            *bad.pointer_mut(p).unwrap() = j.clone();
            let body = json!({"layout_id": layout_id, "plan": bad});
            check(app.post("/v1/simulate", &body).await, format!("plan {p} = {j}")).await;
            let body = json!({"layout_id": layout_id, "warm_start_plan": bad, "parameters": {"population": 4, "generations": 2}});
            check(app.post("/v1/jobs", &body).await, format!("warm start {p} = {j}")).await;
        }
    }
    for query in ["page_size=-1", "page_size=1e3", "page_token=%00", "status=", "page_size=4294967296"] {
        check(app.get(&format!("/v1/jobs?{query}")).await, query.to_string()).await;
    }
    for query in ["from=18446744073709551615", "from=x", "limit=-5"] {
        let r = app.get(&format!("/v1/jobs/none/generations?{query}")).await;
        check(r, query.to_string()).await;
    }
    let r = app
        .client
        .get(app.url("/v1/jobs/none/events"))
        .header("Last-Event-ID", "18446744073709551615")
        .send()
        .await
        .unwrap();
    check(r, "last event id".into()).await;
    app.stop().await;
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn long_runs_keep_ranked_values_for_at_most_2000_generations_thinned_by_the_generations_run() {
    let app = spawn_app().await;
    let layout_id = app.store_layout(&example_json("tiny-wait.json")).await;
    let body = json!({"layout_id": layout_id, "parameters": {"population": 4, "generations": 2500, "stagnation_generations": 100000}});
    let job = app.submit(&body).await;
    let id = job["id"].as_str().unwrap();
    assert_eq!(app.wait_finished(id).await["status"], "succeeded");
    let (mut all, mut from) = (Vec::new(), Some(0));
    while let Some(f) = from {
        let (status, page) = app.get_json(&format!("/v1/jobs/{id}/generations?from={f}&limit=1000")).await;
        assert_eq!(status, StatusCode::OK);
        all.extend(page["items"].as_array().unwrap().clone());
        from = page["next_from"].as_u64();
    }
    assert_eq!(all.len(), 2501, "best, mean and worst of every generation");
    assert!(all.iter().all(|g| g["best_objective"].is_number() && g["worst_objective"].is_number()));
    let ranked: Vec<u64> =
        all.iter().filter(|g| g["ranked"].is_array()).map(|g| g["generation"].as_u64().unwrap()).collect();
    // 2000 rows held them at generation 1999; generation 2000 dropped every second one.
    assert_eq!(ranked, (0..=2500).step_by(2).collect::<Vec<u64>>(), "every second generation keeps them");
    app.stop().await;
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn a_queued_job_wider_than_the_pool_still_runs_after_a_restart_with_fewer_workers() {
    use weldpath::service::{Config, Service};
    let dir = tempfile::tempdir().unwrap();
    let config = |workers| Config {
        addr: "127.0.0.1:0".into(),
        db: dir.path().join("w.db").into(),
        workers,
        recordings: weldpath::domain::optimizer::recordings::BUDGET_BYTES,
        limits: Limits::default(),
        token: None,
        demo: false,
        allow_corrupt: false,
        node: Default::default(),
    };
    let client = reqwest::Client::new();
    let wide = Service::start(config(2)).await.unwrap();
    let body = json!({"layout": example_json("tiny-wait.json"), "parameters": {"population": 4, "generations": 300, "threads": 2}});
    let r = client.post(format!("http://{}/v1/jobs", wide.addr())).json(&body).send().await.unwrap();
    assert_eq!(r.status(), StatusCode::ACCEPTED);
    let id = r.json::<Value>().await.unwrap()["id"].as_str().unwrap().to_string();
    wide.stop().await;

    let narrow = Service::start(config(1)).await.unwrap();
    let started = Instant::now();
    loop {
        let job: Value =
            client.get(format!("http://{}/v1/jobs/{id}", narrow.addr())).send().await.unwrap().json().await.unwrap();
        if job["status"] == "succeeded" {
            break;
        }
        assert!(started.elapsed() < Duration::from_secs(30), "{job}");
        tokio::time::sleep(Duration::from_millis(20)).await;
    }
    narrow.stop().await;
}

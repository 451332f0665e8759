//! Trace downloads and the embedded viewer, over HTTP against the real service.

mod app;

use app::{Options, example_json, spawn_app, spawn_app_with};
use reqwest::StatusCode;
use serde_json::{Value, json};

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn a_finished_jobs_trace_downloads_in_every_format() {
    let app = spawn_app().await;
    let layout = example_json("tiny-deadlock.json");
    let job =
        app.submit(&json!({"layout": layout, "parameters": {"population": 6, "generations": 5, "seed": 2}})).await;
    let id = job["id"].as_str().unwrap().to_string();
    app.wait_finished(&id).await;
    let (_, result) = app.get_json(&format!("/v1/jobs/{id}/result")).await;

    let r = app.get(&format!("/v1/jobs/{id}/trace")).await;
    assert_eq!(r.status(), StatusCode::OK);
    assert!(r.headers()["content-type"].to_str().unwrap().starts_with("application/json"));
    let trace: Value = r.json().await.unwrap();
    assert_eq!(trace["format"], "weldpath-trace");
    assert_eq!(trace["summary"]["objective"], result["objective"]);
    assert!(!trace["motions"].as_array().unwrap().is_empty());
    assert!(trace["occupancy"].is_array() && trace["boundary_regions"].is_array());

    // The same plan through /v1/simulate?trace gives the same file.
    let (_, direct) =
        app.post_json("/v1/simulate?trace=json", &json!({"layout": layout, "plan": result["plan"]})).await;
    assert_eq!(direct, trace);

    let chrome: Value = app.get(&format!("/v1/jobs/{id}/trace?format=chrome")).await.json().await.unwrap();
    assert!(chrome["traceEvents"].as_array().unwrap().iter().any(|e| e["ph"] == "X"));

    let r = app.get(&format!("/v1/jobs/{id}/trace?format=csv")).await;
    assert!(r.headers()["content-type"].to_str().unwrap().starts_with("text/csv"));
    let csv = r.text().await.unwrap();
    assert_eq!(
        csv.lines().next().unwrap(),
        "robot,weld,kind,start,end,from_x,from_y,to_x,to_y,wait_before,waited_for,deadlock"
    );
    assert_eq!(csv.lines().count() - 1, trace["motions"].as_array().unwrap().len());
    app.stop().await;
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn trace_errors_are_problem_json() {
    let app = spawn_app().await;
    let (status, body) = app.get_json("/v1/jobs/nope/trace").await;
    assert_eq!(status, StatusCode::NOT_FOUND);
    assert_eq!(body["status"], 404);

    let layout = example_json("trans-panel.json");
    let job = app
        .submit(&json!({"layout": layout, "parameters": {"population": 20, "generations": 100000, "seed": 1}}))
        .await;
    let id = job["id"].as_str().unwrap();
    let (status, body) = app.get_json(&format!("/v1/jobs/{id}/trace")).await;
    assert_eq!(status, StatusCode::CONFLICT, "{body}");
    assert!(body["type"].as_str().unwrap().starts_with("/problems/"));

    let r = app.get(&format!("/v1/jobs/{id}/trace?format=xml")).await;
    assert_eq!(r.status(), StatusCode::UNPROCESSABLE_ENTITY);
    assert_eq!(r.headers()["content-type"], "application/problem+json");

    let plan = example_json("tiny-wait.plan.json");
    let (status, body) =
        app.post_json("/v1/simulate?trace=pdf", &json!({"layout": example_json("tiny-wait.json"), "plan": plan})).await;
    assert_eq!(status, StatusCode::UNPROCESSABLE_ENTITY, "{body}");
    app.client.post(app.url(&format!("/v1/jobs/{id}/cancel"))).send().await.unwrap();
    app.stop().await;
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn the_viewer_is_served_without_a_token_and_the_api_still_needs_one() {
    let app = spawn_app_with(Options { token: Some("s3cret".into()), ..Options::default() }).await;
    for (path, kind) in [
        ("/viewer", "text/html"),
        ("/viewer/main.js", "text/javascript"),
        ("/viewer/views/player.js", "text/javascript"),
        ("/viewer/viewer.css", "text/css"),
    ] {
        let r = app.get(path).await;
        assert_eq!(r.status(), StatusCode::OK, "{path}");
        assert!(r.headers()["content-type"].to_str().unwrap().starts_with(kind), "{path}");
        assert_eq!(r.headers()["cache-control"], "no-cache", "{path}");
        assert!(!r.text().await.unwrap().is_empty());
    }
    assert!(app.get("/viewer").await.text().await.unwrap().contains(r#"type="module" src="/viewer/main.js""#));
    assert_eq!(app.get("/v1/jobs").await.status(), StatusCode::UNAUTHORIZED);
    // Not in the table: not open, so the token is asked for before anything is said about it.
    assert_eq!(app.get("/viewer/secret.js").await.status(), StatusCode::UNAUTHORIZED);
    app.stop().await;
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn viewer_assets_revalidate_by_content_hash() {
    let app = spawn_app().await;
    let r = app.get("/viewer/model/trace-model.js").await;
    let etag = r.headers()["etag"].to_str().unwrap().to_string();
    assert!(etag.starts_with('"') && etag.len() == 34, "{etag}");
    let again =
        app.client.get(app.url("/viewer/model/trace-model.js")).header("if-none-match", &etag).send().await.unwrap();
    assert_eq!(again.status(), StatusCode::NOT_MODIFIED);
    assert_eq!(again.headers()["etag"].to_str().unwrap(), etag);
    assert!(again.text().await.unwrap().is_empty());
    let other = app.client.get(app.url("/viewer/main.js")).header("if-none-match", &etag).send().await.unwrap();
    assert_eq!(other.status(), StatusCode::OK, "another asset has another tag");
    let missing = app.get("/viewer/nope.js").await;
    assert_eq!(missing.status(), StatusCode::NOT_FOUND);
    assert_eq!(missing.headers()["content-type"], "application/problem+json");
    app.stop().await;
}

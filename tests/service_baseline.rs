//! `GET /v1/jobs/{id}/baseline/trace`: the plan a job's result is compared
//! with, playable like the result itself.

mod app;

use app::{example_json, spawn_app};
use reqwest::StatusCode;
use serde_json::{Value, json};

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn the_baseline_trace_is_the_naive_plan_or_the_warm_start() {
    let app = spawn_app().await;
    let layout = example_json("trans-panel.json");
    let job =
        app.submit(&json!({"layout": layout, "parameters": {"population": 6, "generations": 2, "seed": 3}})).await;
    let id = job["id"].as_str().unwrap().to_string();
    app.wait_finished(&id).await;
    let (_, result) = app.get_json(&format!("/v1/jobs/{id}/result")).await;
    assert_eq!(result["baseline"]["source"], "naive");

    let r = app.get(&format!("/v1/jobs/{id}/baseline/trace")).await;
    assert_eq!(r.status(), StatusCode::OK);
    let trace: Value = r.json().await.unwrap();
    // The naive trans-panel plan: its figures are the result's baseline figures.
    assert_eq!(trace["summary"]["makespan"], result["baseline"]["makespan"]);
    assert_eq!(trace["summary"]["deadlocks"], result["baseline"]["deadlocks"]);
    assert_eq!(trace["summary"]["deadlocks"], 3);
    let (_, naive) = app
        .post_json("/v1/simulate?trace=json", &json!({"layout": layout, "plan": example_json("trans-panel.plan.json")}))
        .await;
    assert_eq!(naive, trace);
    let csv = app.get(&format!("/v1/jobs/{id}/baseline/trace?format=csv")).await;
    assert!(csv.headers()["content-type"].to_str().unwrap().starts_with("text/csv"));

    // With a warm start, the baseline is that plan: here the job's own result.
    let warm = app
        .submit(&json!({"layout": layout, "warm_start_plan": result["plan"], "parameters": {"population": 6, "generations": 1, "seed": 4}}))
        .await;
    let wid = warm["id"].as_str().unwrap().to_string();
    app.wait_finished(&wid).await;
    let (_, wres) = app.get_json(&format!("/v1/jobs/{wid}/result")).await;
    assert_eq!(wres["baseline"]["source"], "warm_start");
    let (_, wtrace) = app.get_json(&format!("/v1/jobs/{wid}/baseline/trace")).await;
    assert_eq!(wtrace["summary"]["makespan"], result["makespan"]);
    assert_eq!(wtrace["summary"]["makespan"], wres["baseline"]["makespan"]);

    let (status, body) = app.get_json("/v1/jobs/nope/baseline/trace").await;
    assert_eq!(status, StatusCode::NOT_FOUND, "{body}");
    let r = app.get(&format!("/v1/jobs/{id}/baseline/trace?format=pdf")).await;
    assert_eq!(r.status(), StatusCode::UNPROCESSABLE_ENTITY);
    app.stop().await;
}

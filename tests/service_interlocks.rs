//! The controller programs through the API: any plan, a job's best plan and a
//! robust job's schedules, as JSON and CSV; a deadlocking plan has none.

use reqwest::StatusCode;
use serde_json::{Value, json};

use app::{assert_problem, example_json, spawn_app};

mod app;

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn any_plan_gets_its_program_and_a_deadlocking_one_a_clear_error() {
    let app = spawn_app().await;
    let body = json!({"layout": example_json("trans-panel.json"), "plan": example_json("trans-panel.best.plan.json")});
    let r = app.post("/v1/interlocks", &body).await;
    assert_eq!(r.status(), StatusCode::OK);
    assert_eq!(r.headers()["content-type"], "application/json");
    let program: Value = r.json().await.unwrap();
    assert_eq!(program["format"], "weldpath-interlocks");
    assert_eq!(program["version"], 1);
    let robots = program["robots"].as_array().unwrap();
    assert_eq!(robots.len(), 10);
    let waits: usize = robots
        .iter()
        .flat_map(|r| r["steps"].as_array().unwrap())
        .map(|s| s["wait_for"].as_array().unwrap().len())
        .sum();
    assert_eq!(program["dependencies"].as_u64(), Some(waits as u64));
    assert!(waits > 0 && program["dependencies_before_reduction"].as_u64().unwrap() >= waits as u64);

    let r = app.post("/v1/interlocks?format=csv", &body).await;
    assert_eq!(r.status(), StatusCode::OK);
    assert!(r.headers()["content-type"].to_str().unwrap().starts_with("text/csv"));
    let csv = r.text().await.unwrap();
    let mut lines = csv.lines();
    assert_eq!(lines.next(), Some("robot,step,kind,weld,waits_for_robot,waits_for_step,progress,nominal_wait"));
    assert_eq!(lines.count(), waits);

    let deadlocking =
        json!({"layout": example_json("tiny-deadlock.json"), "plan": example_json("tiny-deadlock.plan.json")});
    let problem = assert_problem(
        app.post("/v1/interlocks", &deadlocking).await,
        StatusCode::UNPROCESSABLE_ENTITY,
        "/problems/validation-error",
    )
    .await;
    assert_eq!(problem["errors"][0]["path"], "/plan");
    assert!(problem["errors"][0]["message"].as_str().unwrap().contains("deadlock"), "{problem}");
    assert_problem(
        app.post("/v1/interlocks?format=pdf", &body).await,
        StatusCode::UNPROCESSABLE_ENTITY,
        "/problems/validation-error",
    )
    .await;
    app.stop().await;
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn finished_jobs_and_robust_schedules_serve_their_programs() {
    let app = spawn_app().await;
    let layout = example_json("tiny-wait.json");
    let job =
        app.submit(&json!({"layout": layout, "parameters": {"population": 4, "generations": 3, "seed": 1}})).await;
    let id = job["id"].as_str().unwrap();
    let done = app.wait_finished(id).await;
    assert_eq!(done["status"], "succeeded");
    let (status, program) = app.get_json(&format!("/v1/jobs/{id}/interlocks")).await;
    assert_eq!(status, StatusCode::OK, "{program}");
    assert_eq!(program["format"], "weldpath-interlocks");
    // The same program as for the job's plan posted directly.
    let (_, result) = app.get_json(&format!("/v1/jobs/{id}/result")).await;
    let (_, direct) = app.post_json("/v1/interlocks", &json!({"layout": layout, "plan": result["plan"]})).await;
    assert_eq!(program, direct);

    let robust = app
        .submit(&json!({"layout": layout, "parameters": {"objective": "robust", "population": 6, "generations": 2,
            "seed": 2, "final_samples": 5}}))
        .await;
    let rid = robust["id"].as_str().unwrap();
    app.wait_finished(rid).await;
    let (status, program) = app.get_json(&format!("/v1/jobs/{rid}/schedules/0/interlocks")).await;
    assert_eq!(status, StatusCode::OK, "{program}");
    assert_eq!(program["format"], "weldpath-interlocks");
    let r = app.get(&format!("/v1/jobs/{rid}/schedules/99/interlocks")).await;
    assert_problem(r, StatusCode::NOT_FOUND, "/problems/not-found").await;
    app.stop().await;
}

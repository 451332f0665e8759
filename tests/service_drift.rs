//! Drift playbacks through the API: one scenario of any plan, of a job's
//! best plan and of a robust job's schedules, free-running and interlocked;
//! a deadlocking plan and out-of-range parameters get clear errors.

use reqwest::StatusCode;
use serde_json::{Value, json};

use app::{assert_problem, example_json, spawn_app};

mod app;

fn count(trace: &Value, kind: &str) -> usize {
    trace["events"].as_array().unwrap().iter().filter(|e| e["kind"] == kind).count()
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn any_plan_plays_one_scenario_both_ways_with_the_monte_carlo_figures() {
    let app = spawn_app().await;
    let body = json!({"layout": example_json("trans-panel.json"), "plan": example_json("trans-panel.best.plan.json")});
    let mut deadlocked = None;
    for scenario in 0..10 {
        let (status, doc) = app.post_json(&format!("/v1/drift?scenario={scenario}&samples=50"), &body).await;
        assert_eq!(status, StatusCode::OK, "{doc}");
        assert_eq!((doc["format"].as_str(), doc["version"].as_u64()), (Some("weldpath-drift"), Some(1)));
        assert_eq!((doc["seed"].as_u64(), doc["scenario"].as_u64()), (Some(1), Some(scenario)));
        assert_eq!((doc["distribution"].as_str(), doc["perturbation"].as_f64()), (Some("uniform"), Some(0.1)));
        let (free, locked) = (&doc["free"], &doc["interlocked"]);
        for t in [free, locked] {
            assert_eq!((t["format"].as_str(), t["version"].as_u64()), (Some("weldpath-trace"), Some(2)));
        }
        assert_eq!((free["execution"].as_str(), locked["execution"].as_str()), (Some("free"), Some("interlocked")));
        assert_eq!(free["interlocks"], json!([]));
        assert!(!locked["interlocks"].as_array().unwrap().is_empty());
        assert_eq!(locked["summary"]["deadlocks"], 0);
        assert_eq!(count(locked, "wait") + count(locked, "deadlock"), 0);
        assert_eq!(free["motions"].as_array().unwrap().len(), locked["motions"].as_array().unwrap().len());
        let held = locked["interlocks"].as_array().unwrap().iter().filter(|l| l["held"] == true).count();
        assert_eq!(held, count(locked, "interlock_wait"));
        assert_eq!(doc["figures"]["free"]["samples"], 50);
        assert_eq!(doc["figures"]["interlocked"]["deadlock_probability"], 0.0);
        if free["summary"]["deadlocks"].as_u64().unwrap() > 0 {
            assert!(count(free, "deadlock") > 0);
            deadlocked = Some(scenario);
        }
    }
    assert!(deadlocked.is_some(), "the best plan deadlocks free-running in some of 10 scenarios at ±10 %");

    let (_, normal) = app.post_json("/v1/drift?distribution=normal&perturbation=0.2&seed=7&samples=5", &body).await;
    assert_eq!((normal["distribution"].as_str(), normal["seed"].as_u64()), (Some("normal"), Some(7)));

    for query in ["perturbation=1", "perturbation=-0.1", "samples=0", "samples=5001", "distribution=cauchy"] {
        let r = app.post(&format!("/v1/drift?{query}"), &body).await;
        let problem = assert_problem(r, StatusCode::UNPROCESSABLE_ENTITY, "/problems/validation-error").await;
        let path = problem["errors"][0]["path"].as_str().unwrap().to_string();
        assert!(query.starts_with(path.trim_start_matches('?')), "{query}: {problem}");
    }
    let r = app.post("/v1/drift?scenario=x", &body).await;
    assert_problem(r, StatusCode::UNPROCESSABLE_ENTITY, "/problems/validation-error").await;

    let deadlocking =
        json!({"layout": example_json("tiny-deadlock.json"), "plan": example_json("tiny-deadlock.plan.json")});
    let problem = assert_problem(
        app.post("/v1/drift", &deadlocking).await,
        StatusCode::UNPROCESSABLE_ENTITY,
        "/problems/validation-error",
    )
    .await;
    assert_eq!(problem["errors"][0]["path"], "/plan");
    assert!(problem["errors"][0]["message"].as_str().unwrap().contains("deadlock"), "{problem}");
    app.stop().await;
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn finished_jobs_and_robust_schedules_serve_their_drift_playbacks() {
    let app = spawn_app().await;
    let layout = example_json("tiny-wait.json");
    let job =
        app.submit(&json!({"layout": layout, "parameters": {"population": 4, "generations": 3, "seed": 1}})).await;
    let id = job["id"].as_str().unwrap();
    assert_eq!(app.wait_finished(id).await["status"], "succeeded");
    let (status, doc) = app.get_json(&format!("/v1/jobs/{id}/drift?scenario=3&perturbation=0.3&samples=20")).await;
    assert_eq!(status, StatusCode::OK, "{doc}");
    // The same playback as for the job's plan posted directly.
    let (_, result) = app.get_json(&format!("/v1/jobs/{id}/result")).await;
    let (_, direct) = app
        .post_json(
            "/v1/drift?scenario=3&perturbation=0.3&samples=20",
            &json!({"layout": layout, "plan": result["plan"]}),
        )
        .await;
    assert_eq!(doc, direct);

    let robust = app
        .submit(&json!({"layout": layout, "parameters": {"objective": "robust", "population": 6, "generations": 2,
            "seed": 2, "final_samples": 5}}))
        .await;
    let rid = robust["id"].as_str().unwrap();
    app.wait_finished(rid).await;
    let (status, doc) = app.get_json(&format!("/v1/jobs/{rid}/schedules/0/drift?samples=10")).await;
    assert_eq!(status, StatusCode::OK, "{doc}");
    assert_eq!(doc["interlocked"]["execution"], "interlocked");
    let r = app.get(&format!("/v1/jobs/{rid}/schedules/99/drift")).await;
    assert_problem(r, StatusCode::NOT_FOUND, "/problems/not-found").await;
    assert_problem(app.get("/v1/jobs/nope/drift").await, StatusCode::NOT_FOUND, "/problems/not-found").await;
    app.stop().await;
}

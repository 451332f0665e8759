//! Re-planning jobs: `POST /v1/jobs` with a `start_state` re-plans the
//! remaining work on the worker, its result carries the `replan` comparison
//! (the same document `weldpath solve --from` prints), bad states get 422
//! with their pointer and store nothing, and a killed job resumes from its
//! checkpoint on the same residual layout with the same result.

use std::path::Path;
use std::time::{Duration, Instant};

use app::binary::Server;
use app::replan::{assert_same_run, reference};
use app::{assert_problem, example_json, spawn_app};
use reqwest::StatusCode;
use serde_json::{Value, json};
use sqlx::sqlite::SqliteConnectOptions;
use sqlx::{ConnectOptions, Connection};
use weldpath::domain::layout::Layout;

mod app;

/// The state of trans-panel's best plan at 1 200 s with R5 down until 1 800 s, from the API.
async fn outage_state(app: &app::TestApp, layout: &Value, plan: &Value) -> Value {
    let body = json!({"layout": layout, "plan": plan, "at": 1200, "down": [{"robot": "R5", "until": 1800}]});
    let (status, state) = app.post_json("/v1/states", &body).await;
    assert_eq!(status, StatusCode::OK, "{state}");
    state
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn a_job_with_a_start_state_replans_the_remaining_work_and_bad_states_store_nothing() {
    let app = spawn_app().await;
    let layout = example_json("trans-panel.json");
    let plan = example_json("trans-panel.best.plan.json");
    let state = outage_state(&app, &layout, &plan).await;
    let parameters = json!({"population": 12, "generations": 15, "stagnation_generations": 1_000_000, "seed": 7});

    // Bad states, a robust re-plan and a plan that does not fit: 422 with the pointer, no job stored.
    let mut cases: Vec<(Value, &str)> = Vec::new();
    let mut unknown = state.clone();
    unknown["done"].as_array_mut().unwrap().push(json!("nope"));
    cases.push((json!({"layout": layout, "warm_start_plan": plan, "start_state": unknown}), "/start_state/done/"));
    let mut outside = state.clone();
    outside["robots"][0]["position"] = json!([15000, 7000]);
    cases.push((
        json!({"layout": layout, "warm_start_plan": plan, "start_state": outside}),
        "/start_state/robots/0/position",
    ));
    let mut never = state.clone();
    never["robots"][4]["available_from"] = json!("never");
    cases.push((
        json!({"layout": layout, "warm_start_plan": plan, "start_state": never}),
        "/start_state/robots/4/available_from",
    ));
    cases.push((json!({"layout": layout, "start_state": {"t0": 5}}), "/start_state"));
    cases.push((
        json!({"layout": layout, "start_state": state, "parameters": {"objective": "robust", "population": 8}}),
        "/start_state",
    ));
    cases.push((
        json!({"layout": layout, "start_state": state, "warm_start_plan": {"sequences": {"R1": ["nope"]}}}),
        "/warm_start_plan",
    ));
    for (body, pointer) in cases {
        let problem = assert_problem(
            app.post("/v1/jobs", &body).await,
            StatusCode::UNPROCESSABLE_ENTITY,
            "/problems/validation-error",
        )
        .await;
        let paths: Vec<&str> =
            problem["errors"].as_array().unwrap().iter().map(|e| e["path"].as_str().unwrap()).collect();
        assert!(!paths.is_empty() && paths.iter().all(|p| p.starts_with(pointer)), "{pointer}: {problem}");
    }
    let (status, page) = app.get_json("/v1/jobs").await;
    assert_eq!(status, StatusCode::OK);
    assert_eq!(page["items"], json!([]), "a refused job is not stored");

    // The re-plan: the worker's result is the CLI's, with its comparison.
    let job = app
        .submit(&json!({"layout": layout, "warm_start_plan": plan, "start_state": state, "parameters": parameters}))
        .await;
    let id = job["id"].as_str().unwrap();
    let done = app.wait_finished(id).await;
    assert_eq!(done["status"], "succeeded", "{done}");
    let (status, result) = app.get_json(&format!("/v1/jobs/{id}/result")).await;
    assert_eq!(status, StatusCode::OK, "{result}");
    let expected = tokio::task::spawn_blocking({
        let (layout, plan, state) = (layout.clone(), plan.clone(), state.clone());
        move || reference(&layout, &plan, &state, 12, 15, 7)
    })
    .await
    .unwrap();
    assert_same_run(&result, &expected);
    let r = &result["replan"];
    assert_eq!(r["t0"], 1200.0);
    let (cont, replanned) =
        (r["continuation"]["objective"].as_f64().unwrap(), r["replanned"]["objective"].as_f64().unwrap());
    assert!(replanned <= cont + 1e-9, "J_replan {replanned} > J_continuation {cont}");
    let (cm, rm) = (r["continuation"]["makespan"].as_f64().unwrap(), r["replanned"]["makespan"].as_f64().unwrap());
    assert!((r["difference"].as_f64().unwrap() - (cm - rm)).abs() < 1e-9, "{r}");
    assert!(r["lower_bound"].as_f64().unwrap() <= rm + 1e-9, "{r}");
    assert_eq!(result["makespan"].as_f64().unwrap(), r["replanned"]["end"].as_f64().unwrap());
    // The result's plan sequences only the remaining welds.
    let done_welds = state["done"].as_array().unwrap().len();
    let planned: usize =
        result["plan"]["sequences"].as_object().unwrap().values().map(|s| s.as_array().unwrap().len()).sum();
    assert_eq!(planned + done_welds, Layout::from_value(&layout).unwrap().welds.len());
    // Its trace and its baseline's (the continuation) run on the residual cell from t0.
    for (path, end) in [
        (format!("/v1/jobs/{id}/trace.json"), &r["replanned"]["end"]),
        (format!("/v1/jobs/{id}/baseline/trace.json"), &r["continuation"]["end"]),
    ] {
        let (status, trace) = app.get_json(&path).await;
        assert_eq!(status, StatusCode::OK, "{path}: {trace}");
        assert_eq!(&trace["summary"]["makespan"], end, "{path}");
        let motions = trace["motions"].as_array().unwrap();
        assert!(!motions.is_empty());
        assert!(motions.iter().all(|m| m["end"].as_f64().unwrap() >= 1200.0 - 1e-9), "{path}: a motion ends before t0");
        assert_eq!(trace["cell"]["welds"].as_array().unwrap().len(), planned, "{path}");
    }
    app.stop().await;
}

/// The latest checkpoint's generation, read from the database file.
async fn checkpoint_generation(db: &Path, job: &str) -> Option<i64> {
    let mut conn = SqliteConnectOptions::new().filename(db).connect().await.ok()?;
    let row: Option<(i64,)> = sqlx::query_as("SELECT generation FROM checkpoints WHERE job_id = ?")
        .bind(job)
        .fetch_optional(&mut conn)
        .await
        .ok()?;
    let _ = conn.close().await;
    row.map(|(g,)| g)
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn a_killed_replanning_job_resumes_from_its_checkpoint_with_the_same_result() {
    const POPULATION: usize = 16;
    const GENERATIONS: u64 = 300;
    const SEED: u64 = 3;
    let dir = tempfile::tempdir().unwrap();
    let db = dir.path().join("weldpath.db");
    let client = reqwest::Client::new();
    let layout = example_json("trans-panel.json");
    let plan = example_json("trans-panel.best.plan.json");

    let mut server = Server::start(&db, &[]);
    let get = |url: String| {
        let client = client.clone();
        async move { client.get(url).send().await.unwrap().json::<Value>().await.unwrap() }
    };
    let body = json!({"layout": layout, "plan": plan, "at": 1200, "down": [{"robot": "R5", "until": 1800}]});
    let r = client.post(format!("{}/v1/states", server.base)).json(&body).send().await.unwrap();
    assert_eq!(r.status(), 200);
    let state: Value = r.json().await.unwrap();
    let reference = tokio::task::spawn_blocking({
        let (layout, plan, state) = (layout.clone(), plan.clone(), state.clone());
        move || reference(&layout, &plan, &state, POPULATION, GENERATIONS, SEED)
    });

    let parameters = json!({"population": POPULATION, "generations": GENERATIONS, "stagnation_generations": 1_000_000, "seed": SEED});
    let body = json!({"layout": layout, "warm_start_plan": plan, "start_state": state, "parameters": parameters});
    let r = client.post(format!("{}/v1/jobs", server.base)).json(&body).send().await.unwrap();
    assert_eq!(r.status(), 202);
    let id = r.json::<Value>().await.unwrap()["id"].as_str().unwrap().to_string();

    // Kill it once it has checkpointed mid-run.
    let started = Instant::now();
    let first = loop {
        if let Some(g) = checkpoint_generation(&db, &id).await {
            let job = get(format!("{}/v1/jobs/{id}", server.base)).await;
            assert_eq!(job["status"], "running", "still running when killed: {job}");
            break g;
        }
        assert!(started.elapsed() < Duration::from_secs(60), "no checkpoint was written");
        tokio::time::sleep(Duration::from_millis(50)).await;
    };
    server.kill();
    assert!((first as u64) < GENERATIONS, "killed mid-run");

    // Restarted, it resumes on the residual layout its stored state gives, and finishes.
    let server = Server::start(&db, &[]);
    let started = Instant::now();
    let done = loop {
        let job = get(format!("{}/v1/jobs/{id}", server.base)).await;
        if job["status"] != "queued" && job["status"] != "running" {
            break job;
        }
        assert!(started.elapsed() < Duration::from_secs(180), "the job did not finish: {job}");
        tokio::time::sleep(Duration::from_millis(100)).await;
    };
    assert_eq!(done["status"], "succeeded", "{done}");
    assert!(server.log_count(&["job started", "resumed=true"]) >= 1, "the job resumed from its checkpoint");
    let result = get(format!("{}/v1/jobs/{id}/result", server.base)).await;
    assert_same_run(&result, &reference.await.unwrap());
}

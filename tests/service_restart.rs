//! Crash recovery and graceful shutdown with the real binary: a
//! generation-bounded job killed with SIGKILL, resumed, stopped with SIGTERM
//! and resumed again ends with exactly the result of an uninterrupted run.

use std::path::Path;
use std::sync::atomic::AtomicBool;
use std::time::{Duration, Instant};

use app::binary::Server;
use serde_json::{Value, json};
use sqlx::sqlite::SqliteConnectOptions;
use sqlx::{ConnectOptions, Connection};
use weldpath::domain::layout::Layout;
use weldpath::domain::optimizer::params::ParameterRequest;
use weldpath::domain::optimizer::solver::{NoObserver, Solver};
use weldpath::jobs::observer::ranked_stride;

mod app;

const POPULATION: usize = 16;
/// Long enough for checkpoints mid-run (one at least every 2 s or 250
/// generations): a release build runs these 250 generations in about a
/// second, so it runs ten times as many.
const GENERATIONS: u64 = if cfg!(debug_assertions) { 250 } else { 2_500 };
const SEED: u64 = 11;

/// GET a URL as JSON.
async fn get(client: &reqwest::Client, url: String) -> Value {
    client.get(url).send().await.unwrap().json().await.unwrap()
}

/// The latest checkpoint's generation, read from the database file.
async fn checkpoint_generation(db: &Path, job: &str) -> Option<i64> {
    let mut conn = match SqliteConnectOptions::new().filename(db).connect().await {
        Ok(c) => c,
        Err(e) => {
            eprintln!("cannot open {}: {e}", db.display());
            return None;
        }
    };
    let row: Option<(i64,)> = match sqlx::query_as("SELECT generation FROM checkpoints WHERE job_id = ?")
        .bind(job)
        .fetch_optional(&mut conn)
        .await
    {
        Ok(r) => r,
        Err(e) => {
            eprintln!("cannot read checkpoints: {e}");
            None
        }
    };
    let _ = conn.close().await;
    row.map(|(g,)| g)
}

/// Waits until the job has a checkpoint and has gone past it.
async fn wait_for_checkpoint(client: &reqwest::Client, server: &Server, db: &Path, job: &str, after: i64) -> i64 {
    let started = Instant::now();
    loop {
        if let Some(g) = checkpoint_generation(db, job).await.filter(|&g| g > after) {
            let body = get(client, format!("{}/v1/jobs/{job}", server.base)).await;
            assert_eq!(body["status"], "running", "still running when interrupted: {body}");
            return g;
        }
        assert!(started.elapsed() < Duration::from_secs(60), "no checkpoint was written");
        tokio::time::sleep(Duration::from_millis(50)).await;
    }
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn a_killed_job_resumes_from_its_checkpoint_with_the_same_result() {
    let dir = tempfile::tempdir().unwrap();
    let db = dir.path().join("weldpath.db");
    let client = reqwest::Client::new();
    let layout_doc: Value = serde_json::from_str(
        &std::fs::read_to_string(concat!(env!("CARGO_MANIFEST_DIR"), "/examples/trans-panel.json")).unwrap(),
    )
    .unwrap();

    // The uninterrupted run with the same seed, computed meanwhile.
    let reference = tokio::task::spawn_blocking({
        let layout_doc = layout_doc.clone();
        move || {
            let layout = Layout::from_value(&layout_doc).unwrap();
            let params = ParameterRequest {
                population: Some(POPULATION),
                generations: Some(GENERATIONS),
                // Runs to the generation limit: the search may stagnate before it.
                stagnation_generations: Some(GENERATIONS),
                seed: Some(SEED),
                threads: Some(1),
                ..Default::default()
            }
            .resolve(0, 1)
            .unwrap();
            let mut solver = Solver::new(&layout, params, None).unwrap();
            let reason = solver.run(&mut NoObserver, &AtomicBool::new(false)).unwrap();
            serde_json::to_value(solver.result(reason).unwrap()).unwrap()
        }
    });

    // Start, submit, let it checkpoint, then SIGKILL.
    let mut server = Server::start(&db, &[]);
    let body = json!({"layout": layout_doc, "parameters": {"population": POPULATION, "generations": GENERATIONS, "stagnation_generations": GENERATIONS, "seed": SEED}});
    let r = client.post(format!("{}/v1/jobs", server.base)).json(&body).send().await.unwrap();
    assert_eq!(r.status(), 202);
    let job: Value = r.json().await.unwrap();
    let id = job["id"].as_str().unwrap().to_string();
    let first = wait_for_checkpoint(&client, &server, &db, &id, -1).await;
    server.kill();
    assert!((first as u64) < GENERATIONS, "killed mid-run");

    // Restart: the job resumes from the checkpoint; interrupt it again, gracefully.
    let mut server = Server::start(&db, &[]);
    let second = wait_for_checkpoint(&client, &server, &db, &id, first).await;
    server.terminate();
    let after_term = checkpoint_generation(&db, &id).await.expect("a checkpoint after SIGTERM");
    assert!(after_term >= second);

    // Restart again: it finishes.
    let server = Server::start(&db, &[]);
    let started = Instant::now();
    let done = loop {
        let body = get(&client, format!("{}/v1/jobs/{id}", server.base)).await;
        if body["status"] != "queued" && body["status"] != "running" {
            break body;
        }
        assert!(started.elapsed() < Duration::from_secs(120), "the job did not finish: {body}");
        tokio::time::sleep(Duration::from_millis(100)).await;
    };
    assert_eq!(done["status"], "succeeded", "{done}");
    let result = get(&client, format!("{}/v1/jobs/{id}/result", server.base)).await;

    let reference = reference.await.unwrap();
    for key in [
        "plan",
        "objective",
        "makespan",
        "deadlocks",
        "generations",
        "evaluations",
        "incremental_evaluations",
        "abandoned_evaluations",
        "screened_candidates",
        "restarts",
        "stop_reason",
        "robots",
    ] {
        assert_eq!(result[key], reference[key], "{key}");
    }
    // Every generation is stored exactly once.
    let (mut gens, mut from) = (Vec::new(), Some(0));
    while let Some(f) = from {
        let page = get(&client, format!("{}/v1/jobs/{id}/generations?from={f}&limit=1000", server.base)).await;
        gens.extend(page["items"].as_array().unwrap().iter().map(|g| g["generation"].as_u64().unwrap()));
        from = page["next_from"].as_u64();
    }
    assert_eq!(gens, (0..=GENERATIONS).collect::<Vec<_>>());
    assert!(checkpoint_generation(&db, &id).await.is_none(), "a finished job keeps no checkpoint");
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn the_binary_takes_its_settings_from_the_environment_and_runs_the_demo() {
    let dir = tempfile::tempdir().unwrap();
    let db = dir.path().join("demo.db");
    let mut server = Server::start(&db, &[("WELDPATH_DEMO", "true"), ("WELDPATH_API_TOKEN", "tok")]);
    let client = reqwest::Client::new();
    let r = client.get(format!("{}/v1/jobs", server.base)).send().await.unwrap();
    assert_eq!(r.status(), 401);
    assert_eq!(client.get(format!("{}/healthz", server.base)).send().await.unwrap().status(), 200);
    let jobs: Value =
        client.get(format!("{}/v1/jobs", server.base)).bearer_auth("tok").send().await.unwrap().json().await.unwrap();
    let job = &jobs["items"][0];
    assert!(matches!(job["status"].as_str(), Some("queued" | "running")), "{jobs}");
    let layout_id = job["layout_id"].as_str().unwrap();
    let layout: Value = client
        .get(format!("{}/v1/layouts/{layout_id}", server.base))
        .bearer_auth("tok")
        .send()
        .await
        .unwrap()
        .json()
        .await
        .unwrap();
    assert_eq!(
        layout["welds"].as_u64(),
        Some(Layout::from_json_str(weldpath::service::DEMO_LAYOUT).unwrap().welds.len() as u64)
    );
    server.terminate();
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn a_killed_long_job_keeps_the_same_thinned_ranked_values_after_its_resume() {
    // Long enough to be running still when its first checkpoint past generation 2000 is seen.
    const LONG: u64 = 40_000;
    let dir = tempfile::tempdir().unwrap();
    let db = dir.path().join("weldpath.db");
    let client = reqwest::Client::new();
    let layout_doc: Value = serde_json::from_str(
        &std::fs::read_to_string(concat!(env!("CARGO_MANIFEST_DIR"), "/examples/tiny-wait.json")).unwrap(),
    )
    .unwrap();
    let mut server = Server::start(&db, &[]);
    let body = json!({"layout": layout_doc, "parameters": {"population": 4, "generations": LONG, "stagnation_generations": 10_000_000, "seed": 3}});
    let r = client.post(format!("{}/v1/jobs", server.base)).json(&body).send().await.unwrap();
    assert_eq!(r.status(), 202);
    let id = r.json::<Value>().await.unwrap()["id"].as_str().unwrap().to_string();
    // Killed past the first thinning (generation 2000), resumed from the checkpoint before the kill.
    let at = wait_for_checkpoint(&client, &server, &db, &id, 2000).await;
    server.kill();
    assert!((at as u64) < LONG, "killed mid-run");
    let server = Server::start(&db, &[]);
    let started = Instant::now();
    let done = loop {
        let body = get(&client, format!("{}/v1/jobs/{id}", server.base)).await;
        if body["status"] != "queued" && body["status"] != "running" {
            break body;
        }
        assert!(started.elapsed() < Duration::from_secs(120), "the job did not finish: {body}");
        tokio::time::sleep(Duration::from_millis(100)).await;
    };
    assert_eq!(done["status"], "succeeded", "{done}");
    let mut ranked = Vec::new();
    let mut from = Some(0);
    while let Some(f) = from {
        let page = get(&client, format!("{}/v1/jobs/{id}/generations?from={f}&limit=1000", server.base)).await;
        for g in page["items"].as_array().unwrap() {
            if g["ranked"].is_array() {
                ranked.push(g["generation"].as_u64().unwrap());
            }
        }
        from = page["next_from"].as_u64();
    }
    // The stride doubled at 2000, 4000, … 32 000: 32 at the end, whatever the kill.
    assert_eq!(ranked_stride(LONG), 32);
    assert_eq!(ranked, (0..=LONG).step_by(32).collect::<Vec<_>>());
}

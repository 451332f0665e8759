//! Crash loops with the real binary: a job whose process dies before it
//! writes a checkpoint is not retried for ever. Its third such crash fails
//! it with the reason; crashes after a checkpoint and SIGTERM requeues never
//! count, so exact resume after `kill -9` still holds.

use std::path::Path;
use std::time::{Duration, Instant};

use app::binary::Server;
use serde_json::{Value, json};

mod app;

fn trans_panel() -> Value {
    let text = std::fs::read_to_string(concat!(env!("CARGO_MANIFEST_DIR"), "/examples/trans-panel.json")).unwrap();
    serde_json::from_str(&text).unwrap()
}

async fn job(client: &reqwest::Client, server: &Server, id: &str) -> Value {
    client.get(format!("{}/v1/jobs/{id}", server.base)).send().await.unwrap().json().await.unwrap()
}

async fn wait_until(client: &reqwest::Client, server: &Server, id: &str, done: impl Fn(&Value) -> bool) -> Value {
    let started = Instant::now();
    loop {
        let body = job(client, server, id).await;
        if done(&body) {
            return body;
        }
        assert!(started.elapsed() < Duration::from_secs(60), "timed out: {body}");
        tokio::time::sleep(Duration::from_millis(20)).await;
    }
}

/// Submits a long job on trans-panel; returns its id.
async fn submit(client: &reqwest::Client, server: &Server) -> String {
    let body = json!({"layout": trans_panel(), "parameters": {
        "population": 200, "generations": 400_000, "stagnation_generations": 10_000_000, "time_limit_s": 600.0}});
    let r = client.post(format!("{}/v1/jobs", server.base)).json(&body).send().await.unwrap();
    assert_eq!(r.status(), 202);
    r.json::<Value>().await.unwrap()["id"].as_str().unwrap().to_string()
}

async fn checkpointed(db: &Path, id: &str) -> bool {
    checkpoint_generation(db, id).await.is_some()
}

async fn checkpoint_generation(db: &Path, id: &str) -> Option<i64> {
    use sqlx::Connection;
    let Ok(mut conn) = sqlx::SqliteConnection::connect(&format!("sqlite://{}", db.display())).await else {
        return None;
    };
    let row: Option<(i64,)> = sqlx::query_as("SELECT generation FROM checkpoints WHERE job_id = ?")
        .bind(id)
        .fetch_optional(&mut conn)
        .await
        .unwrap_or(None);
    let _ = conn.close().await;
    row.map(|(g,)| g)
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn a_job_that_crashes_the_service_before_any_checkpoint_fails_on_its_third_crash() {
    let dir = tempfile::tempdir().unwrap();
    let db = dir.path().join("weldpath.db");
    let client = reqwest::Client::new();
    let mut server = Server::start(&db, &[]);
    let id = submit(&client, &server).await;
    for crash in 1..=3 {
        if crash > 1 {
            server = Server::start(&db, &[]);
        }
        let before = checkpoint_generation(&db, &id).await;
        wait_until(&client, &server, &id, |j| j["status"] == "running").await;
        assert_eq!(checkpoint_generation(&db, &id).await, before, "crash {crash} must come before a checkpoint");
        server.kill();
        if crash == 2 {
            // A SIGTERM requeue in between does not count (it writes a checkpoint).
            server = Server::start(&db, &[]);
            wait_until(&client, &server, &id, |j| j["status"] == "running").await;
            server.terminate();
            assert!(checkpointed(&db, &id).await);
        }
    }
    let server = Server::start(&db, &[]);
    let failed = job(&client, &server, &id).await;
    assert_eq!(failed["status"], "failed", "{failed}");
    assert!(failed["error"].as_str().unwrap().contains("3 times"), "{failed}");
    assert_eq!(server.log_count(&["job started", &id]), 0, "a failed job is not started again");
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn crashes_after_a_checkpoint_never_count() {
    let dir = tempfile::tempdir().unwrap();
    let db = dir.path().join("weldpath.db");
    let client = reqwest::Client::new();
    let mut server = Server::start(&db, &[]);
    let id = submit(&client, &server).await;
    for crash in 1..=4 {
        if crash > 1 {
            server = Server::start(&db, &[]);
        }
        wait_until(&client, &server, &id, |j| j["status"] == "running").await;
        // Wait for a checkpoint written during this claim: the generation moves on.
        let before = job(&client, &server, &id).await["progress"]["generation"].as_u64().unwrap_or(0);
        let started = Instant::now();
        while !(checkpointed(&db, &id).await
            && job(&client, &server, &id).await["progress"]["generation"].as_u64().unwrap_or(0) > before
            && started.elapsed() > Duration::from_millis(2500))
        {
            assert!(started.elapsed() < Duration::from_secs(60), "no checkpoint");
            tokio::time::sleep(Duration::from_millis(100)).await;
        }
        server.kill();
    }
    let server = Server::start(&db, &[]);
    let body = wait_until(&client, &server, &id, |j| j["status"] == "running").await;
    assert_eq!(body["error"], Value::Null, "{body}");
}

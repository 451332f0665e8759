//! Crash recovery and graceful shutdown with the real binary: a
//! generation-bounded job killed with SIGKILL, resumed, stopped with SIGTERM
//! and resumed again ends with exactly the result of an uninterrupted run.

use std::io::{BufRead, BufReader};
use std::path::Path;
use std::process::{Child, Command, Stdio};
use std::sync::atomic::AtomicBool;
use std::time::{Duration, Instant};

use serde_json::{Value, json};
use sqlx::sqlite::SqliteConnectOptions;
use sqlx::{ConnectOptions, Connection};
use weldpath::domain::layout::Layout;
use weldpath::domain::optimizer::params::ParameterRequest;
use weldpath::domain::optimizer::report::result_details;
use weldpath::domain::optimizer::solver::{NoObserver, Solver};

const POPULATION: usize = 16;
const GENERATIONS: u64 = 250;
const SEED: u64 = 11;

/// The binary serving on a free port; killed when dropped.
struct Server {
    child: Child,
    base: String,
}

impl Server {
    fn start(db: &Path) -> Server {
        let mut child = Command::new(env!("CARGO_BIN_EXE_weldpath"))
            .args(["serve", "--addr", "127.0.0.1:0", "--workers", "1", "--db"])
            .arg(db)
            .env("RUST_LOG", "info")
            .env_remove("WELDPATH_API_TOKEN")
            .stdout(Stdio::null())
            .stderr(Stdio::piped())
            .spawn()
            .expect("the binary starts");
        let stderr = child.stderr.take().unwrap();
        let (tx, rx) = std::sync::mpsc::channel();
        std::thread::spawn(move || {
            for line in BufReader::new(stderr).lines().map_while(Result::ok) {
                if let Some(addr) = line.split("addr=").nth(1).filter(|_| line.contains("listening")) {
                    let _ = tx.send(addr.trim().to_string());
                }
            }
        });
        let addr = rx.recv_timeout(Duration::from_secs(30)).expect("the server logs its address");
        Server { child, base: format!("http://{addr}") }
    }

    fn kill(&mut self) {
        self.child.kill().expect("SIGKILL");
        self.child.wait().expect("reaped");
    }

    fn terminate(&mut self) {
        let status = Command::new("kill").args(["-TERM", &self.child.id().to_string()]).status().expect("kill runs");
        assert!(status.success());
        let started = Instant::now();
        loop {
            if let Some(code) = self.child.try_wait().expect("waitable") {
                assert!(code.success(), "graceful exit, got {code}");
                return;
            }
            assert!(started.elapsed() < Duration::from_secs(20), "no exit after SIGTERM");
            std::thread::sleep(Duration::from_millis(20));
        }
    }
}

impl Drop for Server {
    fn drop(&mut self) {
        let _ = self.child.kill();
        let _ = self.child.wait();
    }
}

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
                seed: Some(SEED),
                threads: Some(1),
                ..Default::default()
            }
            .resolve(0, 1)
            .unwrap();
            let mut solver = Solver::new(&layout, params, None).unwrap();
            let reason = solver.run(&mut NoObserver, &AtomicBool::new(false)).unwrap();
            result_details(&layout, &solver.result(reason).unwrap())
        }
    });

    // Start, submit, let it checkpoint, then SIGKILL.
    let mut server = Server::start(&db);
    let body = json!({"layout": layout_doc, "parameters": {"population": POPULATION, "generations": GENERATIONS, "seed": SEED}});
    let r = client.post(format!("{}/v1/jobs", server.base)).json(&body).send().await.unwrap();
    assert_eq!(r.status(), 202);
    let job: Value = r.json().await.unwrap();
    let id = job["id"].as_str().unwrap().to_string();
    let first = wait_for_checkpoint(&client, &server, &db, &id, -1).await;
    server.kill();
    assert!((first as u64) < GENERATIONS, "killed mid-run");

    // Restart: the job resumes from the checkpoint; interrupt it again, gracefully.
    let mut server = Server::start(&db);
    let second = wait_for_checkpoint(&client, &server, &db, &id, first).await;
    server.terminate();
    let after_term = checkpoint_generation(&db, &id).await.expect("a checkpoint after SIGTERM");
    assert!(after_term >= second);

    // Restart again: it finishes.
    let server = Server::start(&db);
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
    for key in ["plan", "objective", "makespan", "deadlocks", "generations", "evaluations", "stop_reason", "robots"] {
        assert_eq!(result[key], reference[key], "{key}");
    }
    // Every generation is stored exactly once.
    let page = get(&client, format!("{}/v1/jobs/{id}/generations?limit=1000", server.base)).await;
    let gens: Vec<u64> = page["items"].as_array().unwrap().iter().map(|g| g["generation"].as_u64().unwrap()).collect();
    assert_eq!(gens, (0..=GENERATIONS).collect::<Vec<_>>());
    assert!(checkpoint_generation(&db, &id).await.is_none(), "a finished job keeps no checkpoint");
}

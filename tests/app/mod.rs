//! Spawns the real service in-process on port 0 with a temporary database
//! (zero-to-production's `spawn_app`), plus small HTTP helpers.
#![allow(dead_code)]

pub mod binary;
pub mod postgres;
pub mod replan;

use std::time::{Duration, Instant};

use reqwest::{Client, Response, StatusCode};
use serde_json::{Value, json};
use weldpath::http::Limits;
use weldpath::service::{Config, Service};

/// A running service and a client for it.
pub struct TestApp {
    /// `http://127.0.0.1:PORT`.
    pub base: String,
    /// The HTTP client.
    pub client: Client,
    /// The service, stopped on [`TestApp::stop`].
    pub service: Option<Service>,
    /// The temporary directory holding the database.
    pub dir: tempfile::TempDir,
}

/// How a test app is set up.
pub struct Options {
    /// Worker slots.
    pub workers: usize,
    /// The limits.
    pub limits: Limits,
    /// The bearer token.
    pub token: Option<String>,
    /// Bytes of recorded runs per running job.
    pub recordings: usize,
}

impl Default for Options {
    fn default() -> Options {
        Options {
            workers: 2,
            limits: Limits { max_body_bytes: 200_000, ..Limits::default() },
            token: None,
            recordings: weldpath::domain::optimizer::recordings::BUDGET_BYTES,
        }
    }
}

/// Starts a service with default options.
pub async fn spawn_app() -> TestApp {
    spawn_app_with(Options::default()).await
}

/// Starts a service.
pub async fn spawn_app_with(options: Options) -> TestApp {
    let dir = tempfile::tempdir().expect("a temporary directory");
    let config = Config {
        addr: "127.0.0.1:0".into(),
        db: dir.path().join("weldpath.db").into(),
        workers: options.workers,
        recordings: options.recordings,
        limits: options.limits,
        token: options.token,
        demo: false,
        allow_corrupt: false,
        node: Default::default(),
    };
    let service = Service::start(config).await.expect("the service starts");
    let base = format!("http://{}", service.addr());
    TestApp { base, client: Client::new(), service: Some(service), dir }
}

/// The text of an example file.
pub fn example(name: &str) -> String {
    std::fs::read_to_string(format!("{}/examples/{name}", env!("CARGO_MANIFEST_DIR"))).expect("example exists")
}

/// An example file as JSON.
pub fn example_json(name: &str) -> Value {
    serde_json::from_str(&example(name)).expect("example is JSON")
}

impl TestApp {
    /// The absolute URL of a path.
    pub fn url(&self, path: &str) -> String {
        format!("{}{path}", self.base)
    }

    /// GET.
    pub async fn get(&self, path: &str) -> Response {
        self.client.get(self.url(path)).send().await.expect("request")
    }

    /// POST a JSON body.
    pub async fn post(&self, path: &str, body: &Value) -> Response {
        self.client.post(self.url(path)).json(body).send().await.expect("request")
    }

    /// POST a JSON body and return the status and the body as JSON.
    pub async fn post_json(&self, path: &str, body: &Value) -> (StatusCode, Value) {
        let r = self.post(path, body).await;
        let status = r.status();
        (status, r.json().await.unwrap_or(Value::Null))
    }

    /// GET and return the status and the body as JSON.
    pub async fn get_json(&self, path: &str) -> (StatusCode, Value) {
        let r = self.get(path).await;
        let status = r.status();
        (status, r.json().await.unwrap_or(Value::Null))
    }

    /// Stores a layout and returns its id.
    pub async fn store_layout(&self, layout: &Value) -> String {
        let (status, body) = self.post_json("/v1/layouts", layout).await;
        assert_eq!(status, StatusCode::CREATED, "{body}");
        body["id"].as_str().expect("an id").to_string()
    }

    /// Submits a job and returns its body.
    pub async fn submit(&self, body: &Value) -> Value {
        let (status, job) = self.post_json("/v1/jobs", body).await;
        assert_eq!(status, StatusCode::ACCEPTED, "{job}");
        job
    }

    /// Polls a job until `done` holds for its body (at most `timeout`).
    pub async fn wait_for(&self, id: &str, timeout: Duration, done: impl Fn(&Value) -> bool) -> Value {
        let started = Instant::now();
        loop {
            let (status, job) = self.get_json(&format!("/v1/jobs/{id}")).await;
            assert_eq!(status, StatusCode::OK, "{job}");
            if done(&job) {
                return job;
            }
            assert!(started.elapsed() < timeout, "timed out waiting for job {id}: {job}");
            tokio::time::sleep(Duration::from_millis(20)).await;
        }
    }

    /// Polls a job until it has finished.
    pub async fn wait_finished(&self, id: &str) -> Value {
        self.wait_for(id, Duration::from_secs(60), |j| {
            matches!(j["status"].as_str(), Some("succeeded" | "failed" | "cancelled"))
        })
        .await
    }

    /// Stops the service gracefully.
    pub async fn stop(mut self) {
        if let Some(s) = self.service.take() {
            s.stop().await;
        }
    }
}

/// Asserts a response is problem+json with this status and returns the problem.
pub async fn assert_problem(r: Response, status: StatusCode, kind: &str) -> Value {
    assert_eq!(r.status(), status);
    let ct = r.headers().get("content-type").and_then(|v| v.to_str().ok()).unwrap_or("").to_string();
    assert_eq!(ct, "application/problem+json");
    let body: Value = r.json().await.expect("problem body is JSON");
    assert_eq!(body["status"], json!(status.as_u16()), "{body}");
    assert_eq!(body["type"], json!(kind), "{body}");
    assert!(body["title"].is_string() && body["detail"].is_string(), "{body}");
    body
}

/// A job on the tiny layout that runs until cancelled (or about a minute).
pub fn long_job(layout_id: &str) -> Value {
    json!({"layout_id": layout_id, "parameters": {
        "population": 4, "generations": 10_000_000, "stagnation_generations": 10_000_000, "time_limit_s": 120.0, "seed": 1
    }})
}

//! Several nodes of the real binary on one PostgreSQL database, with short
//! leases: jobs submitted through both nodes survive a SIGKILL of one node
//! and succeed exactly once with the results of uninterrupted runs; the
//! event stream and cancel work through a node that does not run the job.
//!
//! They need a server: `#[ignore]`d here, run by `.ci/run` with
//! `WELDPATH_TEST_POSTGRES_URL` and `--ignored`, where a missing URL fails.

use std::sync::atomic::AtomicBool;
use std::time::{Duration, Instant};

use app::binary::Server;
use serde_json::{Value, json};
use weldpath::domain::layout::Layout;
use weldpath::domain::optimizer::params::ParameterRequest;
use weldpath::domain::optimizer::solver::{NoObserver, Solver};

mod app;

/// Leases short enough for a test: 2 s, renewed every 0.5 s.
const LEASES: [&str; 4] = ["--lease-ttl", "2", "--lease-renew", "0.5"];

/// A node `name` with one worker on the database `url`.
fn node(url: &str, name: &str) -> Server {
    node_with(url, name, 1)
}

/// A node `name` with `workers` workers and the test's short leases on the database `url`.
fn node_with(url: &str, name: &str, workers: usize) -> Server {
    node_leased(url, name, workers, &LEASES)
}

/// A node `name` with `workers` workers and lease arguments `leases` on the database `url`.
fn node_leased(url: &str, name: &str, workers: usize, leases: &[&str]) -> Server {
    let mut command = std::process::Command::new(env!("CARGO_BIN_EXE_weldpath"));
    command.args(["serve", "--addr", "127.0.0.1:0", "--db", url, "--node-id", name, "--workers"]);
    command.arg(workers.to_string()).args(leases);
    Server::spawn(command, &[])
}

fn tiny_wait() -> Value {
    serde_json::from_str(
        &std::fs::read_to_string(concat!(env!("CARGO_MANIFEST_DIR"), "/examples/tiny-wait.json")).unwrap(),
    )
    .unwrap()
}

async fn get(client: &reqwest::Client, url: String) -> Value {
    client.get(url).send().await.unwrap().json().await.unwrap()
}

async fn submit(client: &reqwest::Client, server: &Server, parameters: Value) -> String {
    let r = client
        .post(format!("{}/v1/jobs", server.base))
        .json(&json!({"layout": tiny_wait(), "parameters": parameters}))
        .send()
        .await
        .unwrap();
    assert_eq!(r.status(), 202);
    r.json::<Value>().await.unwrap()["id"].as_str().unwrap().to_string()
}

/// Waits until `check` accepts job `id` as seen through `server`; returns it.
async fn wait_for(
    client: &reqwest::Client,
    server: &Server,
    id: &str,
    limit: Duration,
    check: impl Fn(&Value) -> bool,
) -> Value {
    let started = Instant::now();
    loop {
        let job = get(client, format!("{}/v1/jobs/{id}", server.base)).await;
        if check(&job) {
            return job;
        }
        assert!(started.elapsed() < limit, "job {id} never got there: {job}");
        tokio::time::sleep(Duration::from_millis(50)).await;
    }
}

/// The parameters of the test's job `i`: sizes differ.
fn parameters(i: u64) -> Value {
    json!({"population": 4 + i % 4, "generations": 300 + 120 * i, "stagnation_generations": 100000, "seed": 100 + i})
}

/// The result of an uninterrupted run of job `i`.
fn reference(i: u64) -> Value {
    let layout = Layout::from_value(&tiny_wait()).unwrap();
    let request: ParameterRequest = serde_json::from_value(parameters(i)).unwrap();
    let params = ParameterRequest { threads: Some(1), ..request }.resolve(0, 1).unwrap();
    let mut solver = Solver::new(&layout, params, None).unwrap();
    let reason = solver.run(&mut NoObserver, &AtomicBool::new(false)).unwrap();
    serde_json::to_value(solver.result(reason).unwrap()).unwrap()
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
#[ignore = "needs PostgreSQL: WELDPATH_TEST_POSTGRES_URL (.ci/run)"]
async fn twenty_jobs_on_two_nodes_survive_a_sigkill_and_succeed_exactly_once() {
    let url = app::postgres::fresh_database().await;
    let client = reqwest::Client::new();
    let mut a = node(&url, "node-a");
    let b = node(&url, "node-b");
    let references = tokio::task::spawn_blocking(|| (0..20).map(reference).collect::<Vec<_>>());
    let mut ids = Vec::new();
    for i in 0..20 {
        ids.push(submit(&client, if i % 2 == 0 { &a } else { &b }, parameters(i)).await);
    }

    // SIGKILL node a while it runs a job past its first checkpoint, and with
    // 1 000 generations to go: a job this small runs ~3 000 generations a
    // second, and one that finishes before the signal lands is no victim.
    let started = Instant::now();
    let victim = loop {
        let page = get(&client, format!("{}/v1/jobs?status=running", b.base)).await;
        let on_a = page["items"].as_array().unwrap().iter().find(|j| {
            j["node"] == "node-a"
                && j["progress"]["generation"]
                    .as_u64()
                    .is_some_and(|g| g > 260 && g + 1000 < j["parameters"]["generations"].as_u64().unwrap())
        });
        if let Some(job) = on_a {
            break job["id"].as_str().unwrap().to_string();
        }
        assert!(started.elapsed() < Duration::from_secs(120), "node a never ran a job past a checkpoint");
        tokio::time::sleep(Duration::from_millis(20)).await;
    };
    a.kill();
    let killed = Instant::now();
    let resumed = wait_for(&client, &b, &victim, Duration::from_secs(60), |j| {
        j["node"] == "node-b" && (j["status"] == "running" || j["status"] == "succeeded")
    })
    .await;
    let took = killed.elapsed();
    eprintln!("SIGKILL to resumed on node b: {:.2} s (lease TTL 2 s)", took.as_secs_f64());
    // The lease was renewed at most 0.5 s before the kill, so it outlived the node by 1.5 s at least.
    assert!(took >= Duration::from_millis(1400), "the job was taken before its lease expired: {took:?}");
    assert_eq!(resumed["node"], "node-b");

    // Node a comes back later and takes its share again.
    tokio::time::sleep(Duration::from_secs(1)).await;
    let a = node(&url, "node-a");
    let references = references.await.unwrap();
    for (i, id) in ids.iter().enumerate() {
        let server = if i % 2 == 0 { &a } else { &b };
        let done = wait_for(&client, server, id, Duration::from_secs(600), |j| {
            j["status"] != "queued" && j["status"] != "running"
        })
        .await;
        assert_eq!(done["status"], "succeeded", "{done}");
        let result = get(&client, format!("{}/v1/jobs/{id}/result", server.base)).await;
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
        ] {
            assert_eq!(result[key], references[i][key], "job {i}: {key}");
        }
        let generations = parameters(i as u64)["generations"].as_u64().unwrap();
        let mut stored: Vec<u64> = Vec::new();
        let mut from = Some(0);
        while let Some(f) = from {
            let page = get(&client, format!("{}/v1/jobs/{id}/generations?from={f}&limit=1000", server.base)).await;
            stored.extend(page["items"].as_array().unwrap().iter().map(|g| g["generation"].as_u64().unwrap()));
            from = page["next_from"].as_u64();
        }
        assert_eq!(stored, (0..=generations).collect::<Vec<_>>(), "job {i}: every generation once");
    }

    for (name, server) in [("a", &a), ("b", &b)] {
        let lost: Vec<String> =
            server.log.lock().unwrap().iter().filter(|l| l.contains("lost the job's lease")).cloned().collect();
        assert!(lost.is_empty(), "live node {name} lost no lease: {lost:?}");
    }

    // The lease history: no job was held by two nodes at once, and every claim has ended.
    let pool = sqlx::PgPool::connect(&url).await.unwrap();
    let claims: Vec<(String, i64, String, f64, Option<f64>)> = sqlx::query_as(
        "SELECT job_id, epoch, node, EXTRACT(EPOCH FROM claimed_at)::float8, EXTRACT(EPOCH FROM ended_at)::float8 \
         FROM claims ORDER BY job_id, epoch",
    )
    .fetch_all(&pool)
    .await
    .unwrap();
    for pair in claims.windows(2).filter(|w| w[0].0 == w[1].0) {
        let ended = pair[0].4.expect("an earlier claim has ended");
        assert!(ended <= pair[1].3, "overlapping claims of job {}: {pair:?}", pair[0].0);
    }
    assert!(claims.iter().all(|c| c.4.is_some()), "every claim ended");
    let victim_claims: Vec<&str> = claims.iter().filter(|c| c.0 == victim).map(|c| c.2.as_str()).collect();
    assert_eq!(victim_claims.first(), Some(&"node-a"));
    assert!(victim_claims.len() >= 2, "the killed node's job was claimed again: {victim_claims:?}");
    let nodes: std::collections::HashSet<&str> = claims.iter().map(|c| c.2.as_str()).collect();
    assert_eq!(nodes.len(), 2, "both nodes ran jobs");
}

/// The events of an SSE response body: (event, id, data).
async fn read_events(mut r: reqwest::Response) -> Vec<(String, Option<u64>, Value)> {
    let mut text = String::new();
    let deadline = Instant::now() + Duration::from_secs(120);
    while let Some(chunk) =
        tokio::time::timeout_at(deadline.into(), r.chunk()).await.expect("stream ends in time").unwrap()
    {
        text.push_str(std::str::from_utf8(&chunk).unwrap());
    }
    text.split("\n\n")
        .filter_map(|block| {
            let (mut event, mut id, mut data) = (None, None, None);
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
#[ignore = "needs PostgreSQL: WELDPATH_TEST_POSTGRES_URL (.ci/run)"]
async fn events_and_cancel_through_a_node_that_does_not_run_the_job() {
    let url = app::postgres::fresh_database().await;
    let client = reqwest::Client::new();
    let a = node_with(&url, "node-a", 2);
    let streamed = submit(
        &client,
        &a,
        json!({"population": 6, "generations": 20000, "stagnation_generations": 1000000, "seed": 2}),
    )
    .await;
    let long = submit(
        &client,
        &a,
        json!({"population": 6, "generations": 1000000, "stagnation_generations": 10000000, "seed": 3}),
    )
    .await;
    for id in [&streamed, &long] {
        wait_for(&client, &a, id, Duration::from_secs(60), |j| j["node"] == "node-a" && j["status"] == "running").await;
    }
    // Node b starts with nothing left to claim.
    let b = node(&url, "node-b");

    // SSE on b for the job on a: increasing generations, then the final status.
    let r = client.get(format!("{}/v1/jobs/{streamed}/events", b.base)).send().await.unwrap();
    assert_eq!(r.status(), 200);
    let events = read_events(r).await;
    let (last, progress) = events.split_last().expect("events");
    assert_eq!(
        (last.0.as_str(), &last.2["status"], &last.2["node"]),
        ("status", &json!("succeeded"), &json!("node-a"))
    );
    assert!(progress.iter().all(|(e, _, _)| e == "progress"));
    let ids: Vec<u64> = progress.iter().map(|(_, id, _)| id.unwrap()).collect();
    assert!(ids.len() >= 2 && ids.windows(2).all(|w| w[0] < w[1]), "strictly increasing: {ids:?}");
    assert_eq!(ids.last(), Some(&20000));
    // Last-Event-ID replays every generation after it exactly once.
    let r = client
        .get(format!("{}/v1/jobs/{streamed}/events", b.base))
        .header("Last-Event-ID", "19900")
        .send()
        .await
        .unwrap();
    let events = read_events(r).await;
    let replayed: Vec<u64> = events.iter().filter(|e| e.0 == "progress").map(|e| e.1.unwrap()).collect();
    assert_eq!(replayed, (19901..=20000).collect::<Vec<_>>());
    assert_eq!(events.last().unwrap().0, "status");

    // A cancel sent to b stops the job running on a.
    let cancelled_at = Instant::now();
    let r = client.post(format!("{}/v1/jobs/{long}/cancel", b.base)).json(&json!({})).send().await.unwrap();
    assert_eq!(r.status(), 202);
    let done = wait_for(&client, &b, &long, Duration::from_secs(10), |j| j["status"] != "running").await;
    eprintln!("cancel through node b to cancelled on node a: {:.2} s", cancelled_at.elapsed().as_secs_f64());
    assert_eq!((&done["status"], &done["node"]), (&json!("cancelled"), &json!("node-a")));
    let result = get(&client, format!("{}/v1/jobs/{long}/result", b.base)).await;
    assert_eq!(result["stop_reason"], "cancelled", "{result}");
}

/// `weldpath serve --db URL`: the exit code and stderr, and how long it took.
fn serve_fails(url: &str) -> (Option<i32>, String, Duration) {
    let started = Instant::now();
    let out = std::process::Command::new(env!("CARGO_BIN_EXE_weldpath"))
        .args(["serve", "--addr", "127.0.0.1:0", "--db", url])
        .env("RUST_LOG", "off")
        .output()
        .unwrap();
    (out.status.code(), String::from_utf8_lossy(&out.stderr).into_owned(), started.elapsed())
}

#[test]
fn an_unreachable_or_wrong_url_fails_start_up_at_once_with_exit_1() {
    // Port 1 on the loopback refuses connections; no server is needed.
    let (code, stderr, took) = serve_fails("postgres://weld:secret@127.0.0.1:1/weldpath");
    assert_eq!(code, Some(1), "{stderr}");
    assert!(
        stderr.contains("cannot open the database postgres://weld:***@127.0.0.1:1/weldpath: cannot connect"),
        "{stderr}"
    );
    assert!(!stderr.contains("secret"), "the password is never shown: {stderr}");
    assert!(took < Duration::from_secs(20), "fails fast, took {took:?}");
    let (code, stderr, _) = serve_fails("postgres://db:notaport/weldpath");
    assert_eq!(code, Some(1), "{stderr}");
    assert!(stderr.contains("it is not a valid PostgreSQL URL"), "{stderr}");
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
#[ignore = "needs PostgreSQL: WELDPATH_TEST_POSTGRES_URL (.ci/run)"]
async fn a_graceful_shutdown_releases_the_lease_so_another_node_resumes_at_once() {
    let url = app::postgres::fresh_database().await;
    let client = reqwest::Client::new();
    // The default 30 s leases: only a released lease explains a quick resume.
    let mut a = node_leased(&url, "node-a", 1, &[]);
    let id = submit(
        &client,
        &a,
        json!({"population": 6, "generations": 1000000, "stagnation_generations": 10000000, "seed": 4}),
    )
    .await;
    wait_for(&client, &a, &id, Duration::from_secs(60), |j| {
        j["node"] == "node-a" && j["progress"]["generation"].as_u64().is_some_and(|g| g > 300)
    })
    .await;
    a.terminate();
    let stopped = Instant::now();
    let b = node_leased(&url, "node-b", 1, &[]);
    let job =
        wait_for(&client, &b, &id, Duration::from_secs(20), |j| j["node"] == "node-b" && j["status"] == "running")
            .await;
    let took = stopped.elapsed();
    eprintln!("SIGTERM to resumed on node b: {:.2} s (lease TTL 30 s)", took.as_secs_f64());
    assert!(took < Duration::from_secs(20), "resumed long before the 30 s lease would have expired: {took:?}");
    let generation = job["progress"]["generation"].as_u64().unwrap();
    assert!(generation > 300, "resumed from the checkpoint taken at shutdown, not from scratch: {job}");
    let r = client.post(format!("{}/v1/jobs/{id}/cancel", b.base)).json(&json!({})).send().await.unwrap();
    assert_eq!(r.status(), 202);
    wait_for(&client, &b, &id, Duration::from_secs(10), |j| j["status"] == "cancelled").await;
    let pool = sqlx::PgPool::connect(&url).await.unwrap();
    let claims: Vec<(String, bool)> =
        sqlx::query_as("SELECT node, ended_at IS NOT NULL FROM claims ORDER BY epoch").fetch_all(&pool).await.unwrap();
    assert_eq!(claims, vec![("node-a".to_string(), true), ("node-b".to_string(), true)]);
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
#[ignore = "needs PostgreSQL: WELDPATH_TEST_POSTGRES_URL (.ci/run)"]
async fn a_replanning_job_moved_to_another_node_rebuilds_its_residual_layout_and_ends_the_same() {
    let url = app::postgres::fresh_database().await;
    let client = reqwest::Client::new();
    let layout = app::example_json("trans-panel.json");
    let plan = app::example_json("trans-panel.best.plan.json");
    let mut a = node_leased(&url, "node-a", 1, &[]);
    let body = json!({"layout": layout, "plan": plan, "at": 1200, "down": [{"robot": "R5", "until": 1800}]});
    let r = client.post(format!("{}/v1/states", a.base)).json(&body).send().await.unwrap();
    assert_eq!(r.status(), 200);
    let state: Value = r.json().await.unwrap();
    let (population, generations, seed) = (12, 400, 9);
    let reference = tokio::task::spawn_blocking({
        let (layout, plan, state) = (layout.clone(), plan.clone(), state.clone());
        move || app::replan::reference(&layout, &plan, &state, population, generations, seed)
    });
    let parameters = json!({"population": population, "generations": generations,
        "stagnation_generations": 1_000_000, "seed": seed});
    let body = json!({"layout": layout, "warm_start_plan": plan, "start_state": state, "parameters": parameters});
    let r = client.post(format!("{}/v1/jobs", a.base)).json(&body).send().await.unwrap();
    assert_eq!(r.status(), 202);
    let id = r.json::<Value>().await.unwrap()["id"].as_str().unwrap().to_string();
    wait_for(&client, &a, &id, Duration::from_secs(60), |j| {
        j["node"] == "node-a" && j["progress"]["generation"].as_u64().is_some_and(|g| g > 20)
    })
    .await;
    // A graceful stop checkpoints the job and releases its lease; node b resumes it.
    a.terminate();
    let b = node_leased(&url, "node-b", 1, &[]);
    let done =
        wait_for(&client, &b, &id, Duration::from_secs(180), |j| j["status"] != "queued" && j["status"] != "running")
            .await;
    assert_eq!((done["status"].as_str(), done["node"].as_str()), (Some("succeeded"), Some("node-b")), "{done}");
    assert!(b.log_count(&["job started", "resumed=true"]) >= 1, "node b resumed the checkpoint");
    let result = get(&client, format!("{}/v1/jobs/{id}/result", b.base)).await;
    app::replan::assert_same_run(&result, &reference.await.unwrap());
}

/// A PostgreSQL server of the test's own, which it can stop and start.
struct OwnServer {
    /// Its data directory.
    dir: std::path::PathBuf,
    /// Its port.
    port: u16,
}

impl OwnServer {
    fn script(args: &[&str]) {
        let status = std::process::Command::new(concat!(env!("CARGO_MANIFEST_DIR"), "/.ci/postgres"))
            .args(args)
            .status()
            .expect(".ci/postgres runs");
        assert!(status.success(), ".ci/postgres {args:?}");
    }

    /// Starts a server of its own on a port that was free a moment ago.
    fn start() -> OwnServer {
        let port = std::net::TcpListener::bind("127.0.0.1:0").unwrap().local_addr().unwrap().port();
        let dir = std::env::temp_dir().join(format!("weldpath-own-pg-{}", uuid::Uuid::new_v4().simple()));
        let server = OwnServer { dir, port };
        Self::script(&["start", server.dir.to_str().unwrap(), &port.to_string()]);
        server
    }

    fn url(&self) -> String {
        format!("postgres://postgres@127.0.0.1:{}/postgres", self.port)
    }

    fn halt(&self) {
        Self::script(&["halt", self.dir.to_str().unwrap()]);
    }

    fn resume(&self) {
        Self::script(&["resume", self.dir.to_str().unwrap(), &self.port.to_string()]);
    }
}

impl Drop for OwnServer {
    fn drop(&mut self) {
        Self::script(&["stop", self.dir.to_str().unwrap()]);
    }
}

/// `GET /readyz`'s status code.
async fn readyz(client: &reqwest::Client, server: &Server) -> u16 {
    client.get(format!("{}/readyz", server.base)).send().await.unwrap().status().as_u16()
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
#[ignore = "needs PostgreSQL: WELDPATH_TEST_POSTGRES_URL (.ci/run)"]
async fn a_lost_connection_is_retried_and_readyz_is_not_ready_meanwhile() {
    let pg = OwnServer::start();
    let client = reqwest::Client::new();
    let a = node(&pg.url(), "node-a");
    assert_eq!(readyz(&client, &a).await, 200);
    let i = 19;
    let reference = tokio::task::spawn_blocking(move || reference(i));
    let id = submit(&client, &a, parameters(i)).await;
    wait_for(&client, &a, &id, Duration::from_secs(60), |j| j["status"] == "running").await;
    pg.halt();
    let started = Instant::now();
    while readyz(&client, &a).await != 503 {
        assert!(started.elapsed() < Duration::from_secs(30), "/readyz never noticed the lost server");
        tokio::time::sleep(Duration::from_millis(200)).await;
    }
    tokio::time::sleep(Duration::from_secs(3)).await;
    pg.resume();
    let started = Instant::now();
    while readyz(&client, &a).await != 200 {
        assert!(started.elapsed() < Duration::from_secs(60), "/readyz never recovered");
        tokio::time::sleep(Duration::from_millis(200)).await;
    }
    let done =
        wait_for(&client, &a, &id, Duration::from_secs(300), |j| j["status"] != "running" && j["status"] != "queued")
            .await;
    assert_eq!(done["status"], "succeeded", "{done}");
    let result = get(&client, format!("{}/v1/jobs/{id}/result", a.base)).await;
    let reference = reference.await.unwrap();
    for key in ["plan", "objective", "makespan", "generations", "evaluations"] {
        assert_eq!(result[key], reference[key], "{key}");
    }
}

/// Sends `signal` (`STOP`, `CONT`) to a node.
fn signal(server: &Server, signal: &str) {
    let status = std::process::Command::new("kill")
        .args([&format!("-{signal}"), &server.child.id().to_string()])
        .status()
        .expect("kill runs");
    assert!(status.success());
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
#[ignore = "needs PostgreSQL: WELDPATH_TEST_POSTGRES_URL (.ci/run)"]
async fn a_node_that_lost_its_lease_stops_the_job_without_writing() {
    let url = app::postgres::fresh_database().await;
    let client = reqwest::Client::new();
    let parameters = json!({"population": 6, "generations": 30000, "stagnation_generations": 1000000, "seed": 9});
    let reference = tokio::task::spawn_blocking({
        let parameters = parameters.clone();
        move || {
            let layout = Layout::from_value(&tiny_wait()).unwrap();
            let request: ParameterRequest = serde_json::from_value(parameters).unwrap();
            let params = ParameterRequest { threads: Some(1), ..request }.resolve(0, 1).unwrap();
            let mut solver = Solver::new(&layout, params, None).unwrap();
            let reason = solver.run(&mut NoObserver, &AtomicBool::new(false)).unwrap();
            serde_json::to_value(solver.result(reason).unwrap()).unwrap()
        }
    });
    let a = node(&url, "node-a");
    let id = submit(&client, &a, parameters).await;
    wait_for(&client, &a, &id, Duration::from_secs(60), |j| {
        j["node"] == "node-a" && j["progress"]["generation"].as_u64().is_some_and(|g| g > 300)
    })
    .await;
    // Node a freezes past its lease; node b takes the job over.
    signal(&a, "STOP");
    let b = node(&url, "node-b");
    wait_for(&client, &b, &id, Duration::from_secs(30), |j| j["node"] == "node-b").await;
    signal(&a, "CONT");
    let started = Instant::now();
    while a.log_count(&["lost the job's lease"]) == 0 {
        assert!(started.elapsed() < Duration::from_secs(20), "node a never noticed its lost lease");
        tokio::time::sleep(Duration::from_millis(50)).await;
    }
    let done = wait_for(&client, &b, &id, Duration::from_secs(300), |j| j["status"] != "running").await;
    assert_eq!((&done["status"], &done["node"]), (&json!("succeeded"), &json!("node-b")), "{done}");
    assert_eq!(a.log_count(&["job stopped before its end"]), 1, "node a stopped the job");
    assert_eq!(a.log_count(&["job ended"]), 0, "node a never finished it");
    let result = get(&client, format!("{}/v1/jobs/{id}/result", a.base)).await;
    let reference = reference.await.unwrap();
    for key in ["plan", "objective", "makespan", "generations", "evaluations", "stop_reason"] {
        assert_eq!(result[key], reference[key], "{key}");
    }
    let pool = sqlx::PgPool::connect(&url).await.unwrap();
    let claims: Vec<(String, f64, Option<f64>)> = sqlx::query_as(
        "SELECT node, EXTRACT(EPOCH FROM claimed_at)::float8, EXTRACT(EPOCH FROM ended_at)::float8 \
         FROM claims ORDER BY epoch",
    )
    .fetch_all(&pool)
    .await
    .unwrap();
    assert_eq!(claims.iter().map(|c| c.0.as_str()).collect::<Vec<_>>(), ["node-a", "node-b"]);
    assert!(claims[0].2.is_some_and(|ended| ended <= claims[1].1), "no overlap: {claims:?}");
}

//! Storage faults with the real binary: start-up names the database file and
//! the cause (missing directory, a directory, not a database, a newer schema,
//! a read-only mount, a corrupt file) and exits with 1; a corrupt file found
//! at run time turns `/readyz` to 503; a full disk (a small tmpfs in a
//! private mount namespace) never gets a claim acted on or a job left
//! `running` without a worker, and the service recovers once space is back.

use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};
use std::time::{Duration, Instant};

use app::binary::{Server, serve_command};
use serde_json::{Value, json};
use sqlx::{Connection, SqliteConnection};

mod app;

/// Runs `weldpath serve` on `db`, expecting it to refuse to start; returns its stderr.
fn refused(mut command: Command) -> String {
    let out = command
        .env_remove("WELDPATH_API_TOKEN")
        .stdout(Stdio::null())
        .stderr(Stdio::piped())
        .output()
        .expect("the binary runs");
    let stderr = String::from_utf8_lossy(&out.stderr).to_string();
    assert_eq!(out.status.code(), Some(1), "exit code; stderr:\n{stderr}");
    stderr
}

fn example(name: &str) -> Value {
    let text = std::fs::read_to_string(format!("{}/examples/{name}", env!("CARGO_MANIFEST_DIR"))).unwrap();
    serde_json::from_str(&text).unwrap()
}

/// Creates a database with one finished job; returns its path.
async fn a_database(dir: &Path) -> PathBuf {
    let db = dir.join("weldpath.db");
    let mut server = Server::start(&db, &[]);
    let client = reqwest::Client::new();
    let job: Value = client
        .post(format!("{}/v1/jobs", server.base))
        .json(&json!({"layout": example("tiny-wait.json"), "parameters": {"population": 4, "generations": 2}}))
        .send()
        .await
        .unwrap()
        .json()
        .await
        .unwrap();
    let url = format!("{}/v1/jobs/{}", server.base, job["id"].as_str().unwrap());
    let started = Instant::now();
    while client.get(&url).send().await.unwrap().json::<Value>().await.unwrap()["status"] != "succeeded" {
        assert!(started.elapsed() < Duration::from_secs(30));
        tokio::time::sleep(Duration::from_millis(50)).await;
    }
    server.terminate();
    db
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn start_up_names_the_file_and_the_cause() {
    let dir = tempfile::tempdir().unwrap();
    let missing = dir.path().join("no/such/dir/weldpath.db");
    let err = refused(serve_command(&missing, &[]));
    assert!(err.contains(&missing.display().to_string()) && err.contains("does not exist"), "{err}");

    let as_dir = dir.path().join("a-directory");
    std::fs::create_dir(&as_dir).unwrap();
    let err = refused(serve_command(&as_dir, &[]));
    assert!(err.contains("it is a directory, not a file"), "{err}");

    let garbage = dir.path().join("garbage.db");
    std::fs::write(&garbage, vec![0x5a; 8192]).unwrap();
    let err = refused(serve_command(&garbage, &[]));
    assert!(err.contains(&garbage.display().to_string()) && err.contains("not a weldpath database"), "{err}");

    let newer = a_database(dir.path()).await;
    {
        let mut conn = SqliteConnection::connect(&format!("sqlite://{}", newer.display())).await.unwrap();
        sqlx::query(
            "INSERT INTO _sqlx_migrations (version, description, installed_on, success, checksum, execution_time) \
             VALUES (9999, 'from the future', CURRENT_TIMESTAMP, 1, x'00', 0)",
        )
        .execute(&mut conn)
        .await
        .unwrap();
        conn.close().await.unwrap();
    }
    let err = refused(serve_command(&newer, &[]));
    assert!(err.contains("schema is newer") && err.contains("9999"), "{err}");
}

/// Damages the root page of the `jobs` table in a closed database file.
async fn corrupt_jobs_table(db: &Path) {
    let mut conn = SqliteConnection::connect(&format!("sqlite://{}", db.display())).await.unwrap();
    let (page_size,): (i64,) = sqlx::query_as("PRAGMA page_size").fetch_one(&mut conn).await.unwrap();
    let (root,): (i64,) =
        sqlx::query_as("SELECT rootpage FROM sqlite_master WHERE name = 'jobs'").fetch_one(&mut conn).await.unwrap();
    conn.close().await.unwrap();
    let mut bytes = std::fs::read(db).unwrap();
    let at = ((root - 1) * page_size) as usize;
    // An invalid b-tree page type, and garbage over the cell pointers.
    bytes[at] = 0x07;
    bytes[at + 1..at + 64].fill(0xff);
    std::fs::write(db, bytes).unwrap();
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn a_corrupt_file_is_refused_unless_allowed_and_then_reported_not_ready() {
    let dir = tempfile::tempdir().unwrap();
    let db = a_database(dir.path()).await;
    corrupt_jobs_table(&db).await;
    let err = refused(serve_command(&db, &[]));
    assert!(err.contains("corrupt") && err.contains("quick_check") && err.contains("--allow-corrupt"), "{err}");

    let server = Server::spawn(serve_command(&db, &["--allow-corrupt"]), &[]);
    let client = reqwest::Client::new();
    let r = client.get(format!("{}/v1/jobs", server.base)).send().await.unwrap();
    assert_eq!(r.status(), 500);
    assert_eq!(r.headers()["content-type"], "application/problem+json");
    let r = client.get(format!("{}/readyz", server.base)).send().await.unwrap();
    assert_eq!(r.status(), 503);
    let body: Value = r.json().await.unwrap();
    assert!(body["detail"].as_str().unwrap().contains("corrupt"), "{body}");
}

/// `unshare -m` runs here as root; where it is refused, the tests that need
/// a private mount say so and skip.
fn can_mount() -> bool {
    let ok = Command::new("unshare")
        .args(["-m", "sh", "-c", "d=$(mktemp -d) && mount -t tmpfs -o size=1m tmpfs \"$d\" && umount \"$d\""])
        .stdout(Stdio::null())
        .stderr(Stdio::null())
        .status()
        .is_ok_and(|s| s.success());
    if !ok {
        eprintln!("SKIPPED: cannot mount a tmpfs in a private mount namespace here (needs root and unshare -m)");
    }
    ok
}

/// `weldpath serve` inside a private mount namespace with a tmpfs of
/// `size` at `mount`, after `then` (shell) ran there.
fn in_tmpfs(mount: &Path, size: &str, then: &str, db: &Path, args: &[&str]) -> Command {
    let serve = serve_command(db, args);
    let mut words: Vec<String> = vec![serve.get_program().to_string_lossy().to_string()];
    words.extend(serve.get_args().map(|a| a.to_string_lossy().to_string()));
    let script = format!(
        "mount -t tmpfs -o size={size} tmpfs {m} && {then} exec {cmd}",
        m = mount.display(),
        cmd = words.iter().map(|w| format!("'{w}'")).collect::<Vec<_>>().join(" ")
    );
    let mut c = Command::new("unshare");
    c.args(["-m", "--propagation", "private", "sh", "-c", &script]);
    c
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn a_read_only_mount_is_named_at_start_up() {
    if !can_mount() {
        return;
    }
    let dir = tempfile::tempdir().unwrap();
    let db = dir.path().join("weldpath.db");
    let err =
        refused(in_tmpfs(dir.path(), "4m", &format!("mount -o remount,ro {} &&", dir.path().display()), &db, &[]));
    assert!(err.contains(&db.display().to_string()) && err.contains("read-only"), "{err}");
}

/// GETs a URL as JSON with its status.
async fn get(client: &reqwest::Client, url: String) -> (u16, Value) {
    let r = client.get(url).send().await.unwrap();
    (r.status().as_u16(), r.json().await.unwrap_or(Value::Null))
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn a_full_disk_degrades_the_service_and_it_recovers_when_space_is_back() {
    if !can_mount() {
        return;
    }
    let dir = tempfile::tempdir().unwrap();
    let db = dir.path().join("weldpath.db");
    let server = Server::spawn(in_tmpfs(dir.path(), "6m", "", &db, &[]), &[]);
    // The service's view of the tmpfs, from outside its mount namespace.
    let inside = PathBuf::from(format!("/proc/{}/root{}", server.child.id(), dir.path().display()));
    let client = reqwest::Client::new();
    let base = server.base.clone();
    let submit = |body: Value| {
        let r = client.post(format!("{base}/v1/jobs")).json(&body);
        async move { r.send().await.unwrap() }
    };
    let long: Value = submit(json!({"layout": example("tiny-wait.json"), "parameters": {
        "population": 4, "generations": 10_000_000, "stagnation_generations": 10_000_000, "time_limit_s": 120.0}}))
    .await
    .json()
    .await
    .unwrap();
    let long_id = long["id"].as_str().unwrap().to_string();
    let tiny: Value =
        submit(json!({"layout": example("tiny-wait.json"), "parameters": {"population": 4, "generations": 2}}))
            .await
            .json()
            .await
            .unwrap();
    let tiny_id = tiny["id"].as_str().unwrap().to_string();
    let started = Instant::now();
    while get(&client, format!("{base}/v1/jobs/{long_id}")).await.1["status"] != "running" {
        assert!(started.elapsed() < Duration::from_secs(20));
        tokio::time::sleep(Duration::from_millis(50)).await;
    }

    // Fill the disk, then cancel the long job: its slot frees for the tiny
    // job, whose claim cannot commit, and the long job's finish cannot be stored.
    let fill = inside.join("fill");
    let _ = Command::new("dd").arg("if=/dev/zero").arg(format!("of={}", fill.display())).args(["bs=64k"]).status();
    assert_eq!(client.post(format!("{base}/v1/jobs/{long_id}/cancel")).send().await.unwrap().status(), 202);
    let started = Instant::now();
    let not_ready = loop {
        let (status, body) = get(&client, format!("{base}/readyz")).await;
        if status == 503 {
            break body;
        }
        assert!(started.elapsed() < Duration::from_secs(60), "the service never noticed the full disk");
        tokio::time::sleep(Duration::from_millis(200)).await;
    };
    assert!(not_ready["detail"].as_str().unwrap().contains("does not take writes"), "{not_ready}");
    let r = submit(json!({"layout": example("tiny-wait.json")})).await;
    assert_eq!(r.status(), 503);
    assert!(r.headers().contains_key("retry-after"));
    assert_eq!(r.headers()["content-type"], "application/problem+json");
    assert_eq!(server.log_count(&["job started", &tiny_id]), 0, "a claim that never committed was acted on");

    // Space is back: the lost finish is stored, the tiny job runs once.
    std::fs::remove_file(&fill).unwrap();
    let started = Instant::now();
    loop {
        let (_, long) = get(&client, format!("{base}/v1/jobs/{long_id}")).await;
        let (_, tiny) = get(&client, format!("{base}/v1/jobs/{tiny_id}")).await;
        if long["status"] == "cancelled" && tiny["status"] == "succeeded" {
            break;
        }
        assert!(started.elapsed() < Duration::from_secs(60), "no recovery: {long} {tiny}");
        tokio::time::sleep(Duration::from_millis(200)).await;
    }
    // Readiness follows within one probe period: a probe answer is kept for
    // `PROBE_EVERY` (5 s), so a failed probe taken just before the space came
    // back may still be the answer for a moment.
    let started = Instant::now();
    loop {
        let (status, body) = get(&client, format!("{base}/readyz")).await;
        if status == 200 {
            break;
        }
        assert!(started.elapsed() < Duration::from_secs(15), "still not ready after recovery: {body}");
        tokio::time::sleep(Duration::from_millis(200)).await;
    }
    assert_eq!(server.log_count(&["job started", &tiny_id]), 1, "the tiny job ran exactly once");
}

//! The repository suite: every test runs on both backends. The SQLite ones
//! run everywhere; the PostgreSQL ones need a server and are `#[ignore]`d,
//! so `cargo test` needs no database. `.ci/run` starts a throwaway server
//! and runs them with `--ignored` and `WELDPATH_TEST_POSTGRES_URL`; there a
//! missing URL fails the test instead of skipping it. Each PostgreSQL test
//! gets a database of its own.

use std::time::Duration;

use serde_json::{Value, json};

use super::generations::Generation;
use super::jobs::{BodyHash, CancelOutcome, JobStatus, NewJob, Submitted};
use super::layouts::NewLayout;
use super::writes::WriteOp;
use super::{Db, LeaseSettings, Location, OpenOptions};
use crate::domain::optimizer::params::{ParameterRequest, Parameters};
use crate::domain::optimizer::solver::StopReason;

/// A store and what keeps it alive.
struct Store {
    /// The store.
    db: Db,
    /// The SQLite file's directory.
    _dir: Option<tempfile::TempDir>,
    /// Where it is, to open more nodes on it.
    location: Location,
}

impl Store {
    /// Another node on the same store, with its own id and leases.
    async fn node(&self, node: &str, lease: LeaseSettings) -> Db {
        let options = OpenOptions { node: node.into(), lease, ..OpenOptions::default() };
        Db::open(&self.location, &options).await.expect("a second node opens the store")
    }
}

/// Short leases, so that expiry is testable.
const SHORT: LeaseSettings = LeaseSettings { ttl: Duration::from_millis(1500), renew: Duration::from_millis(200) };

async fn sqlite(node: &str) -> Store {
    let dir = tempfile::tempdir().expect("a temporary directory");
    let location = Location::Sqlite(dir.path().join("w.db"));
    let options = OpenOptions { node: node.into(), lease: SHORT, ..OpenOptions::default() };
    let db = Db::open(&location, &options).await.expect("the SQLite store opens");
    Store { db, _dir: Some(dir), location }
}

async fn postgres(node: &str) -> Store {
    let admin = std::env::var("WELDPATH_TEST_POSTGRES_URL")
        .expect("WELDPATH_TEST_POSTGRES_URL names a PostgreSQL server (.ci/run starts one)");
    let name = format!("weldpath_test_{}", uuid::Uuid::new_v4().simple());
    let pool = sqlx::PgPool::connect(&admin).await.expect("the test server answers");
    sqlx::query(sqlx::AssertSqlSafe(format!("CREATE DATABASE {name}")))
        .execute(&pool)
        .await
        .expect("a test database is created");
    pool.close().await;
    let base = admin.rsplit_once('/').map_or(admin.as_str(), |(base, _)| base);
    let location = Location::Postgres(format!("{base}/{name}"));
    let options = OpenOptions { node: node.into(), lease: SHORT, ..OpenOptions::default() };
    let db = Db::open(&location, &options).await.expect("the PostgreSQL store opens");
    Store { db, _dir: None, location }
}

fn parameters(threads: u32, seed: u64) -> Parameters {
    ParameterRequest {
        threads: Some(threads as usize),
        population: Some(4),
        generations: Some(5),
        ..Default::default()
    }
    .resolve(seed, 1)
    .expect("valid parameters")
}

/// A layout document whose keys are out of alphabetical order.
fn layout() -> Value {
    json!({"name": "cell", "z": [1.5, 2], "a": {"y": null, "b": "x"}})
}

fn hash(tag: &str) -> BodyHash {
    BodyHash { v1: format!("v1-{tag}"), v2: format!("v2-{tag}") }
}

async fn submit(db: &Db, id: &str, threads: u32, key: Option<(&str, &BodyHash)>, max_queued: u64) -> Submitted {
    let layout = layout();
    let params = parameters(threads, 7);
    let job = NewJob {
        id,
        layout_id: None,
        layout: &layout,
        parameters: &params,
        warm_start_plan: None,
        start_state: None,
        idempotency: key,
    };
    db.submit_job(job, max_queued).await.expect("the submission is stored")
}

fn generation(g: u64) -> Generation {
    Generation {
        generation: g,
        elapsed_s: 0.5 * g as f64,
        evaluations: 10 * g,
        best_objective: 100.0 - g as f64,
        best_makespan: 90.0 - g as f64,
        best_deadlocks: 0,
        mean_objective: 120.0,
        worst_objective: 150.0,
        ranked: Some(vec![1.5, 2.5, f32::INFINITY]),
        front: Some(vec![[1.0, 0.25], [2.0, 0.125]]),
        front_size: Some(2),
        hypervolume: Some(0.75),
    }
}

async fn layouts_round_trip(s: Store) {
    let db = &s.db;
    let doc = layout();
    for id in ["l1", "l2"] {
        let record =
            db.insert_layout(NewLayout { id, name: Some("cell"), document: &doc, welds: 3, robots: 2 }).await.unwrap();
        assert_eq!((record.id.as_str(), record.welds, record.robots), (id, 3, 2));
    }
    let (record, stored) = db.layout("l1").await.unwrap().expect("the layout is stored");
    assert_eq!(record.name.as_deref(), Some("cell"));
    assert_eq!(serde_json::to_string(&stored).unwrap(), serde_json::to_string(&doc).unwrap());
    let listed = db.layouts(None, 10).await.unwrap();
    assert_eq!(listed.iter().map(|l| l.id.as_str()).collect::<Vec<_>>(), ["l2", "l1"]);
    assert_eq!(db.layouts(Some(listed[0].seq), 10).await.unwrap().len(), 1);
    assert!(db.delete_layout("l1").await.unwrap());
    assert!(!db.delete_layout("l1").await.unwrap());
    assert!(db.layout("l1").await.unwrap().is_none());
}

async fn jobs_round_trip_byte_for_byte(s: Store) {
    let db = &s.db;
    let Submitted::Created(job) = submit(db, "j1", 1, None, 10).await else { panic!("the job is created") };
    assert_eq!((job.status, job.node.as_deref()), (JobStatus::Queued, None));
    let read = db.job("j1").await.unwrap().expect("the job is stored");
    assert_eq!(read, job);
    let stored = db.job_layout("j1").await.unwrap().expect("its layout");
    assert_eq!(serde_json::to_string(&stored).unwrap(), serde_json::to_string(&layout()).unwrap());
    assert_eq!(db.job_warm_start_plan("j1").await.unwrap(), Some(None));
    assert_eq!(db.job_status("j1").await.unwrap(), Some(JobStatus::Queued));
    assert_eq!(db.job_status("nope").await.unwrap(), None);
    assert_eq!(read.parameters.0, parameters(1, 7));
    submit(db, "j2", 1, None, 10).await;
    let all = db.jobs(None, None, 10).await.unwrap();
    assert_eq!(all.iter().map(|j| j.id.as_str()).collect::<Vec<_>>(), ["j2", "j1"]);
    assert_eq!(db.jobs(Some(JobStatus::Running), None, 10).await.unwrap(), Vec::new());
    assert_eq!(db.jobs(None, Some(all[0].seq), 10).await.unwrap().len(), 1);
    assert_eq!(db.job_counts().await.unwrap(), vec![(JobStatus::Queued, 2)]);
}

async fn start_states_are_stored_and_claimed_with_their_job(s: Store) {
    let db = &s.db;
    let layout = layout();
    let params = parameters(1, 7);
    let state = json!({"t0": 12.5, "done": ["W1"], "robots": [{"id": "R1", "position": [1, 2], "heading": [1, 0],
        "available_from": "never"}], "not_before": {"W2": 30.0}});
    let plan = json!({"sequences": {"R1": ["W2"]}});
    let job = NewJob {
        id: "re",
        layout_id: None,
        layout: &layout,
        parameters: &params,
        warm_start_plan: Some(&plan),
        start_state: Some(&state),
        idempotency: None,
    };
    assert!(matches!(db.submit_job(job, 10).await.unwrap(), Submitted::Created(_)));
    submit(db, "plain", 1, None, 10).await;
    assert_eq!(db.job_start_state("re").await.unwrap(), Some(Some(state.clone())));
    assert_eq!(db.job_start_state("plain").await.unwrap(), Some(None));
    assert_eq!(db.job_start_state("nope").await.unwrap(), None);
    let claimed = db.claim_job(1).await.unwrap().expect("the oldest job is claimed");
    assert_eq!(claimed.id, "re");
    assert_eq!(claimed.start_state.map(|j| j.0), Some(state));
    assert_eq!(claimed.warm_start_plan.map(|j| j.0), Some(plan));
    let other = db.claim_job(1).await.unwrap().expect("the next job is claimed");
    assert_eq!((other.id.as_str(), other.start_state), ("plain", None));
}

async fn idempotency_keys_and_the_queue_limit(s: Store) {
    let db = &s.db;
    let h = hash("a");
    let Submitted::Created(first) = submit(db, "j1", 1, Some(("k", &h)), 10).await else { panic!("created") };
    assert_eq!(submit(db, "j2", 1, Some(("k", &h)), 10).await, Submitted::Replayed(first.clone()));
    assert_eq!(submit(db, "j3", 1, Some(("k", &hash("b"))), 10).await, Submitted::KeyReused);
    assert_eq!(db.job_by_idempotency_key("k", &h).await.unwrap(), Some((first.clone(), true)));
    assert_eq!(db.job_by_idempotency_key("k", &hash("b")).await.unwrap(), Some((first, false)));
    assert_eq!(db.job_by_idempotency_key("other", &h).await.unwrap(), None);
    assert!(matches!(submit(db, "j4", 1, None, 2).await, Submitted::Created(_)));
    assert_eq!(submit(db, "j5", 1, None, 2).await, Submitted::QueueFull);
    assert_eq!(db.job_counts().await.unwrap(), vec![(JobStatus::Queued, 2)]);
}

async fn claims_keep_submission_order(s: Store) {
    let db = &s.db;
    submit(db, "wide", 2, None, 10).await;
    submit(db, "narrow", 1, None, 10).await;
    assert!(db.claim_job(1).await.unwrap().is_none(), "the oldest job does not fit: nothing is claimed");
    let claimed = db.claim_job(2).await.unwrap().expect("the wide job fits two slots");
    assert_eq!((claimed.id.as_str(), claimed.threads), ("wide", 2));
    assert_eq!(serde_json::to_string(&claimed.layout.0).unwrap(), serde_json::to_string(&layout()).unwrap());
    let job = db.job("wide").await.unwrap().unwrap();
    assert_eq!((job.status, job.node.as_deref()), (JobStatus::Running, Some("node-a")));
    assert!(job.started_at.is_some());
    assert_eq!(db.claim_job(1).await.unwrap().map(|j| j.id), Some("narrow".to_string()));
    assert!(db.claim_job(8).await.unwrap().is_none());
}

async fn writes_store_generations_checkpoints_and_results(s: Store) {
    let db = &s.db;
    submit(db, "j", 1, None, 10).await;
    db.claim_job(1).await.unwrap().expect("claimed");
    let mut batch: Vec<WriteOp> =
        (0..4).map(|g| WriteOp::Generation { job_id: "j".into(), row: generation(g) }).collect();
    batch.push(WriteOp::Checkpoint { job_id: "j".into(), generation: 3, state: "{\"s\":3}".into() });
    db.apply(&batch).await.unwrap();
    assert_eq!(db.checkpoint("j").await.unwrap(), Some((3, "{\"s\":3}".to_string())));
    // A resumed run writes generations again: they replace the stored ones.
    db.apply(&[WriteOp::Generation { job_id: "j".into(), row: generation(3) }]).await.unwrap();
    let rows = db.generations("j", 1, 2).await.unwrap();
    assert_eq!(rows, vec![generation(1), generation(2)]);
    assert_eq!(db.latest_generation("j").await.unwrap(), Some(generation(3)));
    let progress = db.job("j").await.unwrap().unwrap().progress.expect("progress").0;
    assert_eq!((progress.generation, progress.evaluations, progress.front_size), (3, 30, Some(2)));
    let plan = json!({"robots": [{"z": 1, "a": 2}]});
    let summary = json!({"makespan": 12.5, "b": 1, "a": 0});
    db.apply(&[WriteOp::Finish {
        job_id: "j".into(),
        status: JobStatus::Succeeded,
        stop_reason: Some(StopReason::Stagnation),
        result: Some((plan, summary.clone())),
        schedules: vec![json!({"n": 0}), json!({"n": 1, "plan": {}})],
        error: None,
    }])
    .await
    .unwrap();
    let job = db.job("j").await.unwrap().unwrap();
    assert_eq!(job.status, JobStatus::Succeeded);
    assert_eq!(job.stop_reason.as_deref(), Some("stagnation"));
    assert!(job.finished_at.is_some());
    let stored = db.result("j").await.unwrap().expect("a result");
    assert_eq!(serde_json::to_string(&stored).unwrap(), serde_json::to_string(&summary).unwrap());
    assert_eq!(db.schedule("j", 1).await.unwrap(), Some(json!({"n": 1, "plan": {}})));
    assert_eq!(db.schedule("j", 2).await.unwrap(), None);
    assert_eq!(db.checkpoint("j").await.unwrap(), None, "a finished job keeps no checkpoint");
}

async fn thinning_keeps_the_ranked_values_of_the_stride(s: Store) {
    let db = &s.db;
    submit(db, "j", 1, None, 10).await;
    db.claim_job(1).await.unwrap().expect("claimed");
    db.apply(&(0..3).map(|g| WriteOp::Generation { job_id: "j".into(), row: generation(g) }).collect::<Vec<_>>())
        .await
        .unwrap();
    // Rows stored before the thinning and rows of the same batch are thinned alike.
    let mut batch: Vec<WriteOp> =
        (3..6).map(|g| WriteOp::Generation { job_id: "j".into(), row: generation(g) }).collect();
    batch.push(WriteOp::ThinRanked { job_id: "j".into(), stride: 2 });
    batch.push(WriteOp::Generation { job_id: "j".into(), row: generation(6) });
    db.apply(&batch).await.unwrap();
    let rows = db.generations("j", 0, 7).await.unwrap();
    assert_eq!(rows.len(), 7);
    for row in &rows {
        let kept = row.generation % 2 == 0;
        assert_eq!(row.ranked.is_some(), kept, "ranked of generation {}", row.generation);
        assert_eq!(row.front.is_some(), kept, "front of generation {}", row.generation);
        assert_eq!(row.best_objective, generation(row.generation).best_objective, "the figures stay");
    }
}

async fn cancels_and_requeues(s: Store) {
    let db = &s.db;
    submit(db, "q", 1, None, 10).await;
    submit(db, "r", 1, None, 10).await;
    assert_eq!(db.cancel_job("q").await.unwrap(), CancelOutcome::CancelledQueued);
    assert_eq!(db.job_status("q").await.unwrap(), Some(JobStatus::Cancelled));
    assert_eq!(db.cancel_job("q").await.unwrap(), CancelOutcome::Finished(JobStatus::Cancelled));
    assert_eq!(db.cancel_job("nope").await.unwrap(), CancelOutcome::NotFound);
    db.claim_job(1).await.unwrap().expect("r is claimed");
    db.apply(&[WriteOp::Requeue { job_id: "r".into() }]).await.unwrap();
    assert_eq!(db.job_status("r").await.unwrap(), Some(JobStatus::Queued));
    db.claim_job(1).await.unwrap().expect("r is claimed again");
    assert_eq!(db.cancel_job("r").await.unwrap(), CancelOutcome::Running);
    db.probe_write().await.unwrap();
}

/// Generates one test per backend for each suite function.
macro_rules! on_both_backends {
    ($($name:ident),* $(,)?) => {
        mod on_sqlite {
            $(#[tokio::test]
            async fn $name() {
                super::$name(super::sqlite("node-a").await).await
            })*
        }
        mod on_postgres {
            $(#[tokio::test]
            #[ignore = "needs PostgreSQL: WELDPATH_TEST_POSTGRES_URL (.ci/run)"]
            async fn $name() {
                super::$name(super::postgres("node-a").await).await
            })*
        }
    };
}

on_both_backends!(
    layouts_round_trip,
    jobs_round_trip_byte_for_byte,
    idempotency_keys_and_the_queue_limit,
    start_states_are_stored_and_claimed_with_their_job,
    claims_keep_submission_order,
    writes_store_generations_checkpoints_and_results,
    thinning_keeps_the_ranked_values_of_the_stride,
    cancels_and_requeues,
);

#[tokio::test]
async fn sqlite_start_up_requeues_every_running_job() {
    let s = sqlite("node-a").await;
    submit(&s.db, "j", 1, None, 10).await;
    s.db.claim_job(1).await.unwrap();
    assert_eq!(s.db.recover_crashed().await.unwrap().requeued, 1);
    assert_eq!(s.db.job_status("j").await.unwrap(), Some(JobStatus::Queued));
    assert_eq!(s.db.lease_tick().await.unwrap(), super::LeaseTick::default());
}

mod postgres_nodes {
    //! What only a shared store does: leases, fencing, cross-node cancel,
    //! concurrent claims and submissions.
    use super::*;

    /// Runs `sql` on a connection of its own from another thread, while
    /// this test's runtime is blocked: what a second node sees at once,
    /// before anything queued on this runtime (a dropped transaction's
    /// lazy rollback) had a chance to run.
    fn seen_by_another_node_now(location: &Location, sql: &str) -> Option<String> {
        let Location::Postgres(url) = location else { panic!("a PostgreSQL store") };
        let (url, sql) = (url.clone(), sql.to_string());
        std::thread::spawn(move || {
            let runtime = tokio::runtime::Builder::new_current_thread().enable_all().build().expect("a runtime");
            runtime.block_on(async move {
                use sqlx::Connection;
                let mut conn = sqlx::PgConnection::connect(&url).await.expect("another connection");
                let mut tx = conn.begin().await.expect("a transaction");
                let seen: Option<(String,)> =
                    sqlx::query_as(sqlx::AssertSqlSafe(sql)).fetch_optional(&mut *tx).await.expect("the query");
                tx.rollback().await.expect("rolled back");
                seen.map(|(v,)| v)
            })
        })
        .join()
        .expect("the other node's thread")
    }

    /// A claim that does not fit, and a submission refused for a full
    /// queue or a replayed key, end their transactions before they
    /// return: another node must not find the oldest job locked (and skip
    /// it for a younger one) or wait on the submission lock.
    #[tokio::test]
    #[ignore = "needs PostgreSQL: WELDPATH_TEST_POSTGRES_URL (.ci/run)"]
    async fn refusals_release_their_locks_before_they_return() {
        let s = postgres("node-a").await;
        submit(&s.db, "wide", 2, None, 10).await;
        submit(&s.db, "narrow", 1, None, 10).await;
        assert!(s.db.claim_job(1).await.unwrap().is_none(), "the oldest job does not fit");
        let oldest = "SELECT id FROM jobs WHERE status = 'queued' ORDER BY seq LIMIT 1 FOR UPDATE SKIP LOCKED";
        assert_eq!(seen_by_another_node_now(&s.location, oldest).as_deref(), Some("wide"));
        assert_eq!(submit(&s.db, "third", 1, None, 2).await, Submitted::QueueFull);
        let lock = &format!("SELECT pg_try_advisory_xact_lock({})::text", crate::db::postgres::SUBMIT_LOCK);
        assert_eq!(seen_by_another_node_now(&s.location, lock).as_deref(), Some("true"), "a full queue");
        let h = hash("a");
        let Submitted::Created(first) = submit(&s.db, "k1", 1, Some(("k", &h)), 10).await else { panic!("created") };
        assert_eq!(submit(&s.db, "k2", 1, Some(("k", &h)), 10).await, Submitted::Replayed(first));
        assert_eq!(seen_by_another_node_now(&s.location, lock).as_deref(), Some("true"), "a replayed key");
        assert_eq!(submit(&s.db, "k3", 1, Some(("k", &hash("b"))), 10).await, Submitted::KeyReused);
        assert_eq!(seen_by_another_node_now(&s.location, lock).as_deref(), Some("true"), "a reused key");
    }

    #[tokio::test]
    #[ignore = "needs PostgreSQL: WELDPATH_TEST_POSTGRES_URL (.ci/run)"]
    async fn only_expired_leases_are_requeued_and_the_old_owner_cannot_write() {
        let s = postgres("node-a").await;
        let b = s.node("node-b", SHORT).await;
        submit(&s.db, "j", 1, None, 10).await;
        s.db.claim_job(1).await.unwrap().expect("a claims it");
        assert_eq!(b.recover_crashed().await.unwrap().requeued, 0, "a live lease is left alone");
        // a renews within the TTL: still not expired.
        for _ in 0..10 {
            tokio::time::sleep(Duration::from_millis(250)).await;
            assert!(s.db.lease_tick().await.unwrap().lost.is_empty());
        }
        assert_eq!(b.recover_crashed().await.unwrap().requeued, 0, "a renewed lease is left alone");
        // a stops renewing; after the TTL, b re-queues and claims it.
        tokio::time::sleep(SHORT.ttl + Duration::from_millis(300)).await;
        assert_eq!(b.recover_crashed().await.unwrap().requeued, 1);
        b.claim_job(1).await.unwrap().expect("b claims it");
        assert_eq!(b.job("j").await.unwrap().unwrap().node.as_deref(), Some("node-b"));
        // a's late writes are dropped, and a learns it lost the job.
        s.db.apply(&[
            WriteOp::Generation { job_id: "j".into(), row: generation(9) },
            WriteOp::Finish {
                job_id: "j".into(),
                status: JobStatus::Succeeded,
                stop_reason: Some(StopReason::Generations),
                result: None,
                schedules: vec![],
                error: None,
            },
        ])
        .await
        .unwrap();
        assert_eq!(b.latest_generation("j").await.unwrap(), None);
        assert_eq!(b.job_status("j").await.unwrap(), Some(JobStatus::Running));
        assert_eq!(s.db.lease_tick().await.unwrap().lost, vec!["j".to_string()]);
        // b's writes go through.
        b.apply(&[WriteOp::Generation { job_id: "j".into(), row: generation(1) }]).await.unwrap();
        assert_eq!(b.latest_generation("j").await.unwrap(), Some(generation(1)));
        // The lease history: two claims that do not overlap.
        let Location::Postgres(url) = &s.location else { unreachable!() };
        let pool = sqlx::PgPool::connect(url).await.unwrap();
        let claims: Vec<(String, bool)> = sqlx::query_as(
            "SELECT node, ended_at IS NOT NULL AND ended_at <= (SELECT MAX(claimed_at) FROM claims) \
             FROM claims ORDER BY epoch",
        )
        .fetch_all(&pool)
        .await
        .unwrap();
        assert_eq!(claims, vec![("node-a".to_string(), true), ("node-b".to_string(), false)]);
    }

    #[tokio::test]
    #[ignore = "needs PostgreSQL: WELDPATH_TEST_POSTGRES_URL (.ci/run)"]
    async fn a_cancel_through_another_node_reaches_the_owner() {
        let s = postgres("node-a").await;
        let b = s.node("node-b", SHORT).await;
        submit(&s.db, "j", 1, None, 10).await;
        s.db.claim_job(1).await.unwrap().expect("a claims it");
        assert!(s.db.lease_tick().await.unwrap().cancelled.is_empty());
        assert_eq!(b.cancel_job("j").await.unwrap(), CancelOutcome::Running);
        assert_eq!(s.db.lease_tick().await.unwrap().cancelled, vec!["j".to_string()]);
        assert!(b.lease_tick().await.unwrap().cancelled.is_empty(), "b does not run it");
    }

    #[tokio::test]
    #[ignore = "needs PostgreSQL: WELDPATH_TEST_POSTGRES_URL (.ci/run)"]
    async fn concurrent_claims_take_each_job_once() {
        let s = postgres("node-a").await;
        let b = s.node("node-b", SHORT).await;
        for i in 0..20 {
            submit(&s.db, &format!("j{i:02}"), 1, None, 100).await;
        }
        let take = |db: Db| async move {
            let mut got = Vec::new();
            while let Some(job) = db.claim_job(1).await.unwrap() {
                got.push(job.id);
            }
            got
        };
        let (a, b) = tokio::join!(take(s.db.clone()), take(b));
        let mut all: Vec<String> = a.iter().chain(&b).cloned().collect();
        all.sort();
        assert_eq!(all, (0..20).map(|i| format!("j{i:02}")).collect::<Vec<_>>());
        let mut sorted_a = a.clone();
        sorted_a.sort();
        assert_eq!(a, sorted_a, "each node claims in submission order");
    }

    #[tokio::test]
    #[ignore = "needs PostgreSQL: WELDPATH_TEST_POSTGRES_URL (.ci/run)"]
    async fn concurrent_submissions_share_one_key_and_one_queue_limit() {
        let s = postgres("node-a").await;
        let b = s.node("node-b", SHORT).await;
        let h = hash("same");
        let tasks: Vec<_> = (0..10)
            .map(|i| {
                let db = if i % 2 == 0 { s.db.clone() } else { b.clone() };
                let h = h.clone();
                tokio::spawn(async move { submit(&db, &format!("k{i}"), 1, Some(("key", &h)), 100).await })
            })
            .collect();
        let mut created = 0;
        for t in tasks {
            if matches!(t.await.unwrap(), Submitted::Created(_)) {
                created += 1;
            }
        }
        assert_eq!(created, 1, "one key, one job");
        let tasks: Vec<_> = (0..20)
            .map(|i| {
                let db = if i % 2 == 0 { s.db.clone() } else { b.clone() };
                tokio::spawn(async move { submit(&db, &format!("q{i}"), 1, None, 6).await })
            })
            .collect();
        let mut full = 0;
        for t in tasks {
            if t.await.unwrap() == Submitted::QueueFull {
                full += 1;
            }
        }
        assert_eq!(full, 15, "1 + 5 queued jobs fill a limit of 6");
        assert_eq!(s.db.job_counts().await.unwrap(), vec![(JobStatus::Queued, 6)]);
    }
}

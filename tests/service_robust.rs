//! Robust jobs (`objective: robust`) through the HTTP API: submission,
//! progress with the per-generation front, the result, the Pareto front,
//! each schedule and its trace, the error paths, and an exact resume after a
//! graceful shutdown.

mod app;

use std::path::Path;
use std::sync::atomic::AtomicBool;
use std::time::{Duration, Instant};

use app::{Options, assert_problem, example_json, spawn_app, spawn_app_with};
use reqwest::StatusCode;
use serde_json::{Value, json};
use weldpath::domain::layout::Layout;
use weldpath::domain::optimizer::params::{Objective, ParameterRequest, Robustness};
use weldpath::domain::robust::pareto::hypervolume;
use weldpath::domain::robust::solver::{NoRobustObserver, RobustSolver};
use weldpath::http::Limits;
use weldpath::service::{Config, Service};

/// The summary the domain gives for these robust parameters, as `weldpath solve --objective robust` prints it.
fn reference_summary(layout: &Value, population: usize, generations: u64, seed: u64, final_samples: usize) -> Value {
    let layout = Layout::from_value(layout).unwrap();
    let params = ParameterRequest {
        population: Some(population),
        generations: Some(generations),
        seed: Some(seed),
        threads: Some(1),
        objective: Some(Objective::Robust),
        robustness: Some(Robustness::Slack),
        final_samples: Some(final_samples),
        ..Default::default()
    }
    .resolve(0, 1)
    .unwrap();
    let mut solver = RobustSolver::new(&layout, params, None).unwrap();
    serde_json::to_value(solver.complete(&mut NoRobustObserver, &AtomicBool::new(false)).unwrap()).unwrap()
}

/// The keys of a robust summary that do not depend on wall time.
const DETERMINISTIC: [&str; 13] = [
    "mode",
    "robustness",
    "front_size",
    "hypervolume",
    "reference",
    "fastest",
    "knee",
    "most_robust",
    "front",
    "generations",
    "evaluations",
    "stop_reason",
    "plan",
];

/// The parameters of a small robust job on trans-panel.
fn robust_job(layout: &Value, population: usize, generations: u64, seed: u64, final_samples: usize) -> Value {
    json!({"layout": layout, "parameters": {
        "objective": "robust", "robustness": "slack", "population": population, "generations": generations,
        "seed": seed, "final_samples": final_samples
    }})
}

/// The events of an SSE response body: (event, data).
async fn read_events(mut r: reqwest::Response) -> Vec<(String, Value)> {
    let mut text = String::new();
    let deadline = Instant::now() + Duration::from_secs(60);
    while let Some(chunk) =
        tokio::time::timeout_at(deadline.into(), r.chunk()).await.expect("stream ends in time").unwrap()
    {
        text.push_str(std::str::from_utf8(&chunk).unwrap());
    }
    text.split("\n\n")
        .filter_map(|block| {
            let event = block.lines().find_map(|l| l.strip_prefix("event: "))?.to_string();
            let data =
                block.lines().find_map(|l| l.strip_prefix("data: ")).and_then(|d| serde_json::from_str(d).ok())?;
            Some((event, data))
        })
        .collect()
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn a_robust_job_runs_end_to_end_through_the_api() {
    let app = spawn_app().await;
    let layout = example_json("trans-panel.json");
    let (population, generations, seed, final_samples) = (10, 12, 5, 40);
    let reference = tokio::task::spawn_blocking({
        let layout = layout.clone();
        move || reference_summary(&layout, population, generations, seed, final_samples)
    });
    let job = app.submit(&robust_job(&layout, population, generations, seed, final_samples)).await;
    let id = job["id"].as_str().unwrap().to_string();
    let p = &job["parameters"];
    assert_eq!(p["objective"], "robust");
    assert_eq!(p["robustness"], "slack");
    assert_eq!(p["final_samples"], json!(final_samples));
    assert_eq!(p["mc_samples"], json!(30));
    assert_eq!(p["perturbation"], json!(0.1));
    assert_eq!(p["distribution"], "uniform");
    assert_eq!(p["archive_size"], json!(100));

    // The event stream: progress events with the front, then the final status.
    let events = read_events(app.get(&format!("/v1/jobs/{id}/events")).await).await;
    let (last, progress) = events.split_last().expect("events");
    assert_eq!(last.0, "status");
    assert_eq!(last.1["status"], "succeeded", "{}", last.1);
    assert!(!progress.is_empty());
    for (kind, data) in progress {
        assert_eq!(kind, "progress");
        let front = data["front"].as_array().expect("a front in every progress event");
        assert!(!front.is_empty());
        assert_eq!(data["front_size"].as_u64(), Some(front.len() as u64));
        assert!(front.iter().all(|p| p.as_array().map(Vec::len) == Some(2)));
    }

    let done = app.wait_finished(&id).await;
    let pr = &done["progress"];
    assert_eq!(pr["generation"], json!(generations));
    assert!(pr["front_size"].as_u64().unwrap() >= 1, "{pr}");
    assert!(pr["hypervolume"].is_number() && pr["best_makespan"].is_number(), "{pr}");

    // The result: the robust summary, exactly the domain's.
    let (status, result) = app.get_json(&format!("/v1/jobs/{id}/result")).await;
    assert_eq!(status, StatusCode::OK);
    let reference = reference.await.unwrap();
    for key in DETERMINISTIC {
        assert_eq!(result[key], reference[key], "{key}");
    }
    assert_eq!(result["mode"], "robust");
    // Each event's hypervolume is the area its (J, -slack) front dominates up
    // to the run's fixed reference point, and the front improves on it.
    let corner = |k: usize| result["reference"][k].as_f64().unwrap();
    let reference_point = [corner(0), corner(1)];
    for (_, data) in progress {
        let front: Vec<[f64; 2]> = data["front"]
            .as_array()
            .unwrap()
            .iter()
            .map(|p| [p[0].as_f64().unwrap(), -p[1].as_f64().unwrap()])
            .collect();
        let expected = hypervolume(&front, reference_point);
        let got = data["hypervolume"].as_f64().unwrap();
        assert!(expected > 0.0, "{data}");
        assert!((got - expected).abs() <= 1e-9 * expected, "{got} != {expected}: {data}");
    }
    assert_eq!(result["front_size"], pr["front_size"]);
    assert_eq!(result["hypervolume"], pr["hypervolume"]);
    assert_eq!(result["fastest"]["deadlocks"], json!(0));
    assert!(result["knee"]["plan"]["sequences"].is_object());

    // The Pareto front: sorted by makespan, numbered from 0, Monte Carlo figures on each.
    let (status, pareto) = app.get_json(&format!("/v1/jobs/{id}/pareto")).await;
    assert_eq!(status, StatusCode::OK, "{pareto}");
    let items = pareto["items"].as_array().unwrap();
    assert_eq!(items.len() as u64, result["front_size"].as_u64().unwrap());
    assert_eq!(pareto["hypervolume"], result["hypervolume"]);
    assert_eq!(pareto["robustness"], "slack");
    assert_eq!(pareto["fastest"], result["fastest"]["schedule_id"]);
    assert_eq!(pareto["knee"], result["knee"]["schedule_id"]);
    for (n, p) in items.iter().enumerate() {
        assert_eq!(p["schedule_id"], json!(n));
        assert_eq!(p["index"], json!(n));
        assert!(p.get("plan").is_none());
        let mc = &p["monte_carlo"];
        assert_eq!(mc["samples"], json!(final_samples));
        for k in ["nominal_makespan", "mean_makespan", "p95_makespan", "mean_added_wait", "deadlock_probability"] {
            assert!(mc[k].is_number(), "{k}: {mc}");
        }
        assert_eq!(mc["nominal_makespan"], p["makespan"]);
    }
    let makespans: Vec<f64> = items.iter().map(|p| p["makespan"].as_f64().unwrap()).collect();
    assert!(makespans.windows(2).all(|w| w[0] <= w[1]), "sorted by makespan: {makespans:?}");

    // Each schedule: its figures and a plan the simulator agrees with.
    for (n, point) in items.iter().enumerate() {
        let (status, schedule) = app.get_json(&format!("/v1/jobs/{id}/schedules/{n}")).await;
        assert_eq!(status, StatusCode::OK, "{schedule}");
        let mut figures = schedule.clone();
        figures.as_object_mut().unwrap().remove("plan");
        assert_eq!(&figures, point);
        let (status, sim) = app.post_json("/v1/simulate", &json!({"layout": layout, "plan": schedule["plan"]})).await;
        assert_eq!(status, StatusCode::OK, "{sim}");
        assert_eq!(sim["makespan"], point["makespan"], "schedule {n}");
        assert_eq!(sim["deadlocks"], point["deadlocks"], "schedule {n}");
    }

    // Schedule traces in every format; the job's own trace is the fastest schedule's.
    let r = app.get(&format!("/v1/jobs/{id}/schedules/0/trace")).await;
    assert_eq!(r.status(), StatusCode::OK);
    assert!(r.headers()["content-type"].to_str().unwrap().starts_with("application/json"));
    let trace: Value = r.json().await.unwrap();
    assert_eq!(trace["format"], "weldpath-trace");
    assert_eq!(trace["summary"]["makespan"], items[0]["makespan"]);
    let chrome: Value = app.get(&format!("/v1/jobs/{id}/schedules/0/trace?format=chrome")).await.json().await.unwrap();
    assert!(chrome["traceEvents"].as_array().unwrap().iter().any(|e| e["ph"] == "X"));
    let r = app.get(&format!("/v1/jobs/{id}/schedules/0/trace?format=csv")).await;
    assert!(r.headers()["content-type"].to_str().unwrap().starts_with("text/csv"));
    assert_eq!(r.text().await.unwrap().lines().count() - 1, trace["motions"].as_array().unwrap().len());
    let fastest = result["fastest"]["schedule_id"].as_u64().unwrap();
    let (_, job_trace) = app.get_json(&format!("/v1/jobs/{id}/trace")).await;
    let (_, fastest_trace) = app.get_json(&format!("/v1/jobs/{id}/schedules/{fastest}/trace")).await;
    assert_eq!(job_trace, fastest_trace);

    // Generation rows carry the front and its hypervolume.
    let (_, page) = app.get_json(&format!("/v1/jobs/{id}/generations?limit=1000")).await;
    let rows = page["items"].as_array().unwrap();
    assert_eq!(rows.len() as u64, generations + 1);
    for (g, row) in rows.iter().enumerate() {
        assert_eq!(row["generation"], json!(g));
        assert_eq!(row["front"].as_array().map(|f| f.len() as u64), row["front_size"].as_u64(), "{row}");
        assert!(row["hypervolume"].is_number() && row["ranked"].is_array(), "{row}");
    }
    assert_eq!(rows.last().unwrap()["hypervolume"], result["hypervolume"]);
    app.stop().await;
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn robust_routes_answer_problems_for_missing_unfinished_and_makespan_jobs() {
    let app = spawn_app().await;
    for path in ["/v1/jobs/nope/pareto", "/v1/jobs/nope/schedules/0", "/v1/jobs/nope/schedules/0/trace"] {
        assert_problem(app.get(path).await, StatusCode::NOT_FOUND, "/problems/not-found").await;
    }

    // A makespan job has no front.
    let tiny = example_json("tiny-deadlock.json");
    let job = app.submit(&json!({"layout": tiny, "parameters": {"population": 4, "generations": 3, "seed": 1}})).await;
    let id = job["id"].as_str().unwrap().to_string();
    assert_eq!(job["parameters"]["objective"], "makespan");
    app.wait_finished(&id).await;
    let problem =
        assert_problem(app.get(&format!("/v1/jobs/{id}/pareto")).await, StatusCode::CONFLICT, "/problems/conflict")
            .await;
    assert!(problem["detail"].as_str().unwrap().contains("makespan only"), "{problem}");
    assert_problem(app.get(&format!("/v1/jobs/{id}/schedules/0")).await, StatusCode::CONFLICT, "/problems/conflict")
        .await;

    // A running robust job: 409 until it ends; cancelled, it keeps the front found so far.
    let layout = example_json("trans-panel.json");
    let mut body = robust_job(&layout, 6, 10_000_000, 2, 10);
    body["parameters"]["stagnation_generations"] = json!(10_000_000);
    body["parameters"]["time_limit_s"] = json!(120.0);
    let job = app.submit(&body).await;
    let id = job["id"].as_str().unwrap().to_string();
    app.wait_for(&id, Duration::from_secs(60), |j| j["progress"]["generation"].as_u64().is_some_and(|g| g >= 2)).await;
    for path in ["pareto", "schedules/0", "schedules/0/trace"] {
        let problem =
            assert_problem(app.get(&format!("/v1/jobs/{id}/{path}")).await, StatusCode::CONFLICT, "/problems/conflict")
                .await;
        assert!(problem["detail"].as_str().unwrap().contains("running"), "{problem}");
    }
    let r = app.client.post(app.url(&format!("/v1/jobs/{id}/cancel"))).send().await.unwrap();
    assert_eq!(r.status(), StatusCode::ACCEPTED);
    let done = app.wait_finished(&id).await;
    assert_eq!(done["status"], "cancelled");
    let (status, pareto) = app.get_json(&format!("/v1/jobs/{id}/pareto")).await;
    assert_eq!(status, StatusCode::OK, "{pareto}");
    let n = pareto["items"].as_array().unwrap().len();
    assert!(n >= 1);
    let (_, result) = app.get_json(&format!("/v1/jobs/{id}/result")).await;
    assert_eq!(result["stop_reason"], "cancelled");
    assert_eq!(app.get(&format!("/v1/jobs/{id}/schedules/{}", n - 1)).await.status(), StatusCode::OK);
    for bad in [n.to_string(), "-1".to_string(), "x".to_string()] {
        assert_problem(
            app.get(&format!("/v1/jobs/{id}/schedules/{bad}")).await,
            StatusCode::NOT_FOUND,
            "/problems/not-found",
        )
        .await;
        assert_problem(
            app.get(&format!("/v1/jobs/{id}/schedules/{bad}/trace")).await,
            StatusCode::NOT_FOUND,
            "/problems/not-found",
        )
        .await;
    }
    assert_problem(
        app.get(&format!("/v1/jobs/{id}/schedules/0/trace?format=xml")).await,
        StatusCode::UNPROCESSABLE_ENTITY,
        "/problems/validation-error",
    )
    .await;
    app.stop().await;
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn bad_robust_parameters_are_422_with_their_paths() {
    let limits = Limits { max_body_bytes: 200_000, max_work: 20_000, ..Limits::default() };
    let app = spawn_app_with(Options { limits, ..Options::default() }).await;
    let layout = example_json("tiny-wait.json");
    let cases = [
        (json!({"objective": "fastest"}), "/parameters/objective"),
        (json!({"robustness": "luck"}), "/parameters/robustness"),
        (json!({"distribution": "cauchy"}), "/parameters/distribution"),
        (json!({"objective": "robust", "perturbation": 1.5}), "/parameters/perturbation"),
        (json!({"objective": "robust", "mc_samples": 0}), "/parameters/mc_samples"),
        (json!({"objective": "robust", "final_samples": 0}), "/parameters/final_samples"),
        (json!({"objective": "robust", "archive_size": 0}), "/parameters/archive_size"),
        // Within the limit as a makespan job (10 × 100), beyond it with 30 Monte Carlo scenarios each.
        (
            json!({"objective": "robust", "robustness": "monte_carlo", "population": 10, "generations": 100,
                   "final_samples": 10, "archive_size": 10}),
            "/parameters",
        ),
    ];
    for (parameters, path) in cases {
        let r = app.post("/v1/jobs", &json!({"layout": layout, "parameters": parameters})).await;
        let problem = assert_problem(r, StatusCode::UNPROCESSABLE_ENTITY, "/problems/validation-error").await;
        assert_eq!(problem["errors"][0]["path"], path, "{parameters}: {problem}");
    }
    let (status, job) = app
        .post_json("/v1/jobs", &json!({"layout": layout, "parameters": {"population": 10, "generations": 100}}))
        .await;
    assert_eq!(status, StatusCode::ACCEPTED, "{job}");
    app.stop().await;
}

/// A service on the database file `db`.
async fn start(db: &Path) -> (Service, String) {
    let config = Config {
        addr: "127.0.0.1:0".into(),
        db: db.to_path_buf().into(),
        workers: 1,
        recordings: weldpath::domain::optimizer::recordings::BUDGET_BYTES,
        limits: Limits::default(),
        token: None,
        demo: false,
        allow_corrupt: false,
        node: Default::default(),
    };
    let service = Service::start(config).await.expect("the service starts");
    let base = format!("http://{}", service.addr());
    (service, base)
}

/// GET as JSON.
async fn get(client: &reqwest::Client, url: String) -> Value {
    client.get(url).send().await.unwrap().json().await.unwrap()
}

/// The job's status and its checkpoint's generation, read from the database file.
async fn stored_state(db: &Path, job: &str) -> (String, Option<i64>) {
    use sqlx::{ConnectOptions, Connection};
    let mut conn = sqlx::sqlite::SqliteConnectOptions::new().filename(db).connect().await.unwrap();
    let (status,): (String,) =
        sqlx::query_as("SELECT status FROM jobs WHERE id = ?").bind(job).fetch_one(&mut conn).await.unwrap();
    let checkpoint: Option<(i64,)> = sqlx::query_as("SELECT generation FROM checkpoints WHERE job_id = ?")
        .bind(job)
        .fetch_optional(&mut conn)
        .await
        .unwrap();
    conn.close().await.unwrap();
    (status, checkpoint.map(|(g,)| g))
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn a_robust_job_stopped_by_a_shutdown_resumes_to_the_identical_result() {
    let dir = tempfile::tempdir().unwrap();
    let db = dir.path().join("weldpath.db");
    let client = reqwest::Client::new();
    let layout = example_json("trans-panel.json");
    let (population, generations, seed, final_samples) = (8, 150, 13, 20);
    let reference = tokio::task::spawn_blocking({
        let layout = layout.clone();
        move || reference_summary(&layout, population, generations, seed, final_samples)
    });

    let (service, base) = start(&db).await;
    let r = client
        .post(format!("{base}/v1/jobs"))
        .json(&robust_job(&layout, population, generations, seed, final_samples))
        .send()
        .await
        .unwrap();
    assert_eq!(r.status(), StatusCode::ACCEPTED);
    let id = r.json::<Value>().await.unwrap()["id"].as_str().unwrap().to_string();
    let started = Instant::now();
    loop {
        let job = get(&client, format!("{base}/v1/jobs/{id}")).await;
        if job["progress"]["generation"].as_u64().is_some_and(|g| g >= 3) {
            assert_eq!(job["status"], "running", "interrupted mid-run: {job}");
            break;
        }
        assert!(started.elapsed() < Duration::from_secs(60), "no progress: {job}");
        tokio::time::sleep(Duration::from_millis(10)).await;
    }
    service.stop().await;
    let (status, checkpoint) = stored_state(&db, &id).await;
    assert_eq!(status, "queued", "the shutdown put the job back in the queue");
    let generation = checkpoint.expect("the shutdown checkpointed the job");
    assert!((3..generations as i64).contains(&generation), "checkpointed mid-run at {generation}");

    let (service, base) = start(&db).await;
    let started = Instant::now();
    let done = loop {
        let job = get(&client, format!("{base}/v1/jobs/{id}")).await;
        if job["status"] != "queued" && job["status"] != "running" {
            break job;
        }
        assert!(started.elapsed() < Duration::from_secs(120), "the job did not finish: {job}");
        tokio::time::sleep(Duration::from_millis(50)).await;
    };
    assert_eq!(done["status"], "succeeded", "{done}");
    let result = get(&client, format!("{base}/v1/jobs/{id}/result")).await;
    let reference = reference.await.unwrap();
    for key in DETERMINISTIC {
        assert_eq!(result[key], reference[key], "{key}");
    }
    let page = get(&client, format!("{base}/v1/jobs/{id}/generations?limit=1000")).await;
    let gens: Vec<u64> = page["items"].as_array().unwrap().iter().map(|g| g["generation"].as_u64().unwrap()).collect();
    assert_eq!(gens, (0..=generations).collect::<Vec<_>>(), "every generation stored once");
    service.stop().await;
}

/// Cancels a running job and returns how long the job took to show `cancelled`.
async fn cancel_latency(app: &app::TestApp, id: &str) -> Duration {
    let asked = Instant::now();
    let r = app.client.post(app.url(&format!("/v1/jobs/{id}/cancel"))).send().await.unwrap();
    assert_eq!(r.status(), StatusCode::ACCEPTED);
    app.wait_for(id, Duration::from_secs(60), |j| j["status"] != "running").await;
    asked.elapsed()
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn a_robust_job_cancelled_mid_generation_stops_within_a_second() {
    let app = spawn_app().await;
    // Monte Carlo robustness with many scenarios: one generation takes seconds.
    let body = json!({"layout": example_json("trans-panel.json"), "parameters": {
        "objective": "robust", "robustness": "monte_carlo", "mc_samples": 2000, "population": 8,
        "generations": 100, "seed": 1, "final_samples": 10, "threads": 1}});
    let job = app.submit(&body).await;
    let id = job["id"].as_str().unwrap().to_string();
    app.wait_for(&id, Duration::from_secs(120), |j| j["progress"]["generation"].as_u64() == Some(0)).await;
    let latency = cancel_latency(&app, &id).await;
    let done = app.wait_finished(&id).await;
    assert_eq!(done["status"], "cancelled", "{done}");
    assert!(latency < Duration::from_secs(1), "cancel took {latency:?}");
    // The interrupted generation was discarded: only generation 0 exists.
    let (_, result) = app.get_json(&format!("/v1/jobs/{id}/result")).await;
    assert_eq!(result["generations"], json!(0), "{result}");
    assert_eq!(result["stop_reason"], "cancelled");
    app.stop().await;
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn a_robust_job_cancelled_in_its_final_phase_stops_within_a_second_with_its_front() {
    let app = spawn_app().await;
    let body = json!({"layout": example_json("trans-panel.json"), "parameters": {
        "objective": "robust", "robustness": "slack", "population": 16, "generations": 2, "seed": 3,
        "final_samples": 100_000, "threads": 1}});
    let job = app.submit(&body).await;
    let id = job["id"].as_str().unwrap().to_string();
    // The search ends after generation 2; the final phase then takes seconds per point.
    app.wait_for(&id, Duration::from_secs(120), |j| j["progress"]["generation"].as_u64() == Some(2)).await;
    tokio::time::sleep(Duration::from_millis(300)).await;
    let latency = cancel_latency(&app, &id).await;
    let done = app.wait_finished(&id).await;
    assert_eq!(done["status"], "cancelled", "{done}");
    assert!(latency < Duration::from_secs(1), "cancel took {latency:?}");
    let (status, result) = app.get_json(&format!("/v1/jobs/{id}/result")).await;
    assert_eq!(status, StatusCode::OK, "{result}");
    let front = result["front"].as_array().unwrap();
    assert!(front.len() >= 2, "{result}");
    // Points are measured in front order: a prefix has figures, the rest has none.
    let measured = front.iter().take_while(|p| p["monte_carlo"].is_object()).count();
    assert!(measured < front.len(), "the cancel came before the last point was measured");
    assert!(front[measured..].iter().all(|p| p["monte_carlo"].is_null()), "{result}");
    app.stop().await;
}

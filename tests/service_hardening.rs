//! Hardening through the real router: limits refused before anything is
//! stored, absurd numbers, problem+json for every error the application
//! writes, canonical idempotency hashes, security headers and auth, and the
//! storage guard (a corrupt row, a deleted database file).

use reqwest::StatusCode;
use serde_json::{Value, json};
use weldpath::http::Limits;

use app::{Options, assert_problem, example_json, spawn_app, spawn_app_with};

mod app;

/// A layout with `n` copies of the tiny layout's first robot (renamed) and its welds.
fn many_robots(n: usize) -> Value {
    let mut doc = example_json("tiny-wait.json");
    let robot = doc["robots"][0].clone();
    doc["robots"] = Value::Array(
        (0..n)
            .map(|i| {
                let mut r = robot.clone();
                r["id"] = json!(format!("R{i}"));
                r
            })
            .collect(),
    );
    doc
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn a_layout_with_40000_robots_is_refused_before_it_is_stored_or_simulated() {
    let limits = Limits { max_body_bytes: 20 * 1024 * 1024, ..Limits::default() };
    let app = spawn_app_with(Options { workers: 1, limits, token: None, ..Options::default() }).await;
    let layout = many_robots(40_000);
    let plan = json!({"sequences": {}});
    for (path, body) in [
        ("/v1/layouts", layout.clone()),
        ("/v1/jobs", json!({"layout": layout})),
        ("/v1/simulate", json!({"layout": layout, "plan": plan})),
    ] {
        let problem =
            assert_problem(app.post(path, &body).await, StatusCode::UNPROCESSABLE_ENTITY, "/problems/validation-error")
                .await;
        let errors = problem["errors"].as_array().unwrap();
        assert!(
            errors.iter().any(|e| e["message"] == "the layout has 40000 robots; the limit is 64"),
            "{path}: {problem}"
        );
    }
    let (_, jobs) = app.get_json("/v1/jobs").await;
    assert_eq!(jobs["items"], json!([]), "nothing was stored");
    let (_, layouts) = app.get_json("/v1/layouts").await;
    assert_eq!(layouts["items"], json!([]), "nothing was stored");
    app.stop().await;
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn absurd_numbers_are_refused_with_their_paths() {
    let app = spawn_app().await;
    for (pointer, value) in [("/defaults/travel_speed", json!(5e-324)), ("/defaults/descend_time", json!(1e308))] {
        let mut layout = example_json("tiny-wait.json");
        *layout.pointer_mut(pointer).unwrap() = value;
        let body = json!({"layout": layout, "plan": example_json("tiny-wait.plan.json")});
        let problem = assert_problem(
            app.post("/v1/simulate", &body).await,
            StatusCode::UNPROCESSABLE_ENTITY,
            "/problems/validation-error",
        )
        .await;
        assert_eq!(problem["errors"][0]["path"], json!(format!("/layout{pointer}")), "{problem}");
    }
    app.stop().await;
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn every_error_the_application_writes_is_problem_json() {
    let app = spawn_app().await;
    // Invalid UTF-8 in a path parameter, on every route with one.
    let doc: Value = app.get("/openapi.json").await.json().await.unwrap();
    let mut checked = 0;
    for (path, item) in doc["paths"].as_object().unwrap() {
        if !path.contains('{') {
            continue;
        }
        let url = path.replace("{id}", "%FF").replace("{n}", "%FF");
        for method in item.as_object().unwrap().keys() {
            let r = app.client.request(method.to_uppercase().parse().unwrap(), app.url(&url)).send().await.unwrap();
            let problem = assert_problem(r, StatusCode::UNPROCESSABLE_ENTITY, "/problems/validation-error").await;
            assert!(problem["detail"].as_str().unwrap().contains("UTF-8"), "{method} {url}: {problem}");
            checked += 1;
        }
    }
    assert!(checked >= 11, "{checked} routes with path parameters");
    // A URI over 8 KiB.
    let long = format!("/v1/jobs?page_token={}", "a".repeat(9000));
    assert_problem(app.get(&long).await, StatusCode::URI_TOO_LONG, "/problems/uri-too-long").await;
    // A tab in Idempotency-Key (hyper lets tabs through; other control characters it refuses itself).
    let r = app
        .client
        .post(app.url("/v1/jobs"))
        .header("idempotency-key", reqwest::header::HeaderValue::from_bytes(b"a\tb").unwrap())
        .json(&json!({"layout": example_json("tiny-wait.json")}))
        .send()
        .await
        .unwrap();
    let problem = assert_problem(r, StatusCode::UNPROCESSABLE_ENTITY, "/problems/validation-error").await;
    assert_eq!(problem["errors"][0]["path"], "Idempotency-Key");
    // Unknown paths under /docs/.
    assert_problem(app.get("/docs/nothing-here").await, StatusCode::NOT_FOUND, "/problems/not-found").await;
    // A JSON array where the body's object is expected names no Rust type.
    let problem = assert_problem(
        app.post("/v1/jobs", &json!([null, {}, {}, null])).await,
        StatusCode::UNPROCESSABLE_ENTITY,
        "/problems/validation-error",
    )
    .await;
    assert!(!problem.to_string().contains("SubmitJob"), "{problem}");
    // A query parameter of the wrong type names the parameter.
    let problem = assert_problem(
        app.get("/v1/jobs?page_size=abc").await,
        StatusCode::UNPROCESSABLE_ENTITY,
        "/problems/validation-error",
    )
    .await;
    assert_eq!(problem["errors"][0]["path"], "page_size", "{problem}");
    assert!(!problem.to_string().contains("u32"), "{problem}");
    app.stop().await;
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn a_retry_with_reordered_keys_is_the_same_request() {
    let app = spawn_app().await;
    let body =
        json!({"layout": example_json("tiny-wait.json"), "parameters": {"population": 4, "generations": 2, "seed": 3}});
    let reordered: Value = {
        // Reverse the key order of every object, and write a layout integer as 2000.0.
        fn reverse(v: &Value) -> Value {
            match v {
                Value::Object(m) => Value::Object(m.iter().rev().map(|(k, v)| (k.clone(), reverse(v))).collect()),
                Value::Array(a) => Value::Array(a.iter().map(reverse).collect()),
                other => other.clone(),
            }
        }
        let text = serde_json::to_string(&reverse(&body)).unwrap().replace("\"width\":2000", "\"width\":2000.0");
        serde_json::from_str(&text).unwrap()
    };
    assert_ne!(serde_json::to_string(&body).unwrap(), serde_json::to_string(&reordered).unwrap());
    let send = |b: Value| {
        let r = app.client.post(app.url("/v1/jobs")).header("idempotency-key", "order-1").json(&b);
        async move { r.send().await.unwrap() }
    };
    let first = send(body).await;
    assert_eq!(first.status(), StatusCode::ACCEPTED);
    let first: Value = first.json().await.unwrap();
    let retry = send(reordered).await;
    assert_eq!(retry.status(), StatusCode::OK);
    let retry: Value = retry.json().await.unwrap();
    assert_eq!(retry["id"], first["id"]);
    app.stop().await;
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn headers_and_auth() {
    let token = "s3cret".to_string();
    let app = spawn_app_with(Options { token: Some(token.clone()), ..Options::default() }).await;
    for path in ["/healthz", "/viewer/", "/docs/", "/v1/jobs", "/no-such-route"] {
        let r = app.get(path).await;
        assert_eq!(r.headers()["x-content-type-options"], "nosniff", "{path}");
        let csp = r.headers().get("content-security-policy").map(|v| v.to_str().unwrap().to_string());
        if path.starts_with("/viewer") || path.starts_with("/docs") {
            let csp = csp.unwrap_or_default();
            assert!(csp.contains("frame-ancestors 'none'") && csp.contains("default-src 'self'"), "{path}: {csp}");
        } else {
            assert_eq!(csp, None, "{path}");
        }
    }
    // The scheme is case-insensitive.
    for scheme in ["Bearer", "bearer", "BEARER", "bEaReR"] {
        let r = app.client.get(app.url("/v1/jobs")).header("authorization", format!("{scheme} {token}")).send().await;
        assert_eq!(r.unwrap().status(), StatusCode::OK, "{scheme}");
    }
    assert_eq!(app.get("/v1/jobs").await.status(), StatusCode::UNAUTHORIZED);
    // The OpenAPI document is public at both addresses.
    assert_eq!(app.get("/openapi.json").await.status(), StatusCode::OK);
    assert_eq!(app.get("/docs/openapi.json").await.status(), StatusCode::OK);
    app.stop().await;
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn an_undecodable_row_is_skipped_in_lists_and_named_on_its_own_routes() {
    let app = spawn_app().await;
    let layout_id = app.store_layout(&example_json("tiny-wait.json")).await;
    let good = app.submit(&json!({"layout_id": layout_id, "parameters": {"population": 4, "generations": 1}})).await;
    let bad = app.submit(&json!({"layout_id": layout_id, "parameters": {"population": 4, "generations": 1}})).await;
    app.wait_finished(good["id"].as_str().unwrap()).await;
    app.wait_finished(bad["id"].as_str().unwrap()).await;
    let bad_id = bad["id"].as_str().unwrap();
    {
        use sqlx::Connection;
        let path = app.dir.path().join("weldpath.db");
        let mut conn = sqlx::SqliteConnection::connect(&format!("sqlite://{}", path.display())).await.unwrap();
        sqlx::query("UPDATE jobs SET parameters = '{\"broken\": true}' WHERE id = ?")
            .bind(bad_id)
            .execute(&mut conn)
            .await
            .unwrap();
        conn.close().await.unwrap();
    }
    let (status, list) = app.get_json("/v1/jobs").await;
    assert_eq!(status, StatusCode::OK);
    let ids: Vec<&str> = list["items"].as_array().unwrap().iter().filter_map(|j| j["id"].as_str()).collect();
    assert_eq!(ids, [good["id"].as_str().unwrap()]);
    let problem = assert_problem(
        app.get(&format!("/v1/jobs/{bad_id}")).await,
        StatusCode::INTERNAL_SERVER_ERROR,
        "/problems/internal-error",
    )
    .await;
    assert!(problem["detail"].as_str().unwrap().contains(bad_id), "{problem}");
    app.stop().await;
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn deleting_the_database_file_turns_readiness_and_submissions_to_503() {
    let app = spawn_app().await;
    assert_eq!(app.get("/readyz").await.status(), StatusCode::OK);
    let path = app.dir.path().join("weldpath.db");
    std::fs::remove_file(&path).unwrap();
    // The probe's answer is cached for up to 5 s.
    let started = std::time::Instant::now();
    let problem = loop {
        let r = app.get("/readyz").await;
        if r.status() == StatusCode::SERVICE_UNAVAILABLE {
            break assert_problem(r, StatusCode::SERVICE_UNAVAILABLE, "/problems/not-ready").await;
        }
        assert!(started.elapsed().as_secs() < 8, "readiness never noticed the deleted file");
        tokio::time::sleep(std::time::Duration::from_millis(200)).await;
    };
    assert!(problem["detail"].as_str().unwrap().contains("deleted or replaced"), "{problem}");
    let r = app.post("/v1/jobs", &json!({"layout": example_json("tiny-wait.json")})).await;
    assert!(r.headers().contains_key("retry-after"));
    assert_problem(r, StatusCode::SERVICE_UNAVAILABLE, "/problems/not-ready").await;
    app.stop().await;
}

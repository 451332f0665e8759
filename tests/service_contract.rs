//! The API keeps the contract its OpenAPI document states: each trace format
//! is its own operation with its own content type, the old `?trace=` and
//! `?format=` routes stay as aliases, and values the schema forbids are
//! refused.

mod app;

use app::{assert_problem, example_json, spawn_app};
use reqwest::StatusCode;
use serde_json::{Value, json};

/// The content type of a response.
fn content_type(r: &reqwest::Response) -> String {
    r.headers().get("content-type").and_then(|v| v.to_str().ok()).unwrap_or("").to_string()
}

const CSV_HEADER: &str = "robot,weld,kind,start,end,from_x,from_y,to_x,to_y,wait_before,waited_for,deadlock";

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn every_trace_format_is_its_own_operation_and_the_aliases_still_answer() {
    let app = spawn_app().await;
    let layout = example_json("tiny-deadlock.json");
    let job =
        app.submit(&json!({"layout": layout, "parameters": {"population": 6, "generations": 5, "seed": 2}})).await;
    let id = job["id"].as_str().unwrap().to_string();
    app.wait_finished(&id).await;
    let (_, result) = app.get_json(&format!("/v1/jobs/{id}/result")).await;
    let request = json!({"layout": layout, "plan": result["plan"]});

    // /v1/simulate answers the summary, never a trace.
    let (status, summary) = app.post_json("/v1/simulate", &request).await;
    assert_eq!(status, StatusCode::OK);
    assert_eq!(summary["objective"], result["objective"], "{summary}");
    assert!(summary.get("motions").is_none(), "{summary}");

    for base in [format!("/v1/jobs/{id}/trace"), format!("/v1/jobs/{id}/baseline/trace")] {
        let r = app.get(&format!("{base}.json")).await;
        assert_eq!(r.status(), StatusCode::OK, "{base}.json");
        assert!(content_type(&r).starts_with("application/json"));
        let native: Value = r.json().await.unwrap();
        assert_eq!(native["format"], "weldpath-trace");
        let (_, alias) = app.get_json(&base).await;
        assert_eq!(alias, native, "{base} is the alias of {base}.json");

        let r = app.get(&format!("{base}.chrome.json")).await;
        assert!(content_type(&r).starts_with("application/json"));
        let chrome: Value = r.json().await.unwrap();
        assert!(chrome["traceEvents"].as_array().unwrap().iter().any(|e| e["ph"] == "X"));
        let (_, alias) = app.get_json(&format!("{base}?format=chrome")).await;
        assert_eq!(alias, chrome);

        let r = app.get(&format!("{base}.csv")).await;
        assert!(content_type(&r).starts_with("text/csv"), "{}", content_type(&r));
        let csv = r.text().await.unwrap();
        assert_eq!(csv.lines().next(), Some(CSV_HEADER));
        assert_eq!(csv.lines().count() - 1, native["motions"].as_array().unwrap().len());
        assert_eq!(app.get(&format!("{base}?format=csv")).await.text().await.unwrap(), csv);
    }

    let (_, job_trace) = app.get_json(&format!("/v1/jobs/{id}/trace.json")).await;
    let (status, native) = app.post_json("/v1/simulate/trace.json", &request).await;
    assert_eq!(status, StatusCode::OK);
    assert_eq!(native, job_trace, "the best plan simulated gives the job's trace");
    let (_, alias) = app.post_json("/v1/simulate?trace=json", &request).await;
    assert_eq!(alias, native);
    let (_, chrome) = app.post_json("/v1/simulate/trace.chrome.json", &request).await;
    let (_, job_chrome) = app.get_json(&format!("/v1/jobs/{id}/trace.chrome.json")).await;
    assert_eq!(chrome, job_chrome);
    let r = app.post("/v1/simulate/trace.csv", &request).await;
    assert!(content_type(&r).starts_with("text/csv"));
    assert_eq!(r.text().await.unwrap().lines().next(), Some(CSV_HEADER));

    let (status, _) = app.get_json("/v1/jobs/nope/trace.csv").await;
    assert_eq!(status, StatusCode::NOT_FOUND);
    app.stop().await;
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn the_interlocks_csv_is_its_own_operation_and_format_csv_its_alias() {
    let app = spawn_app().await;
    let body = json!({"layout": example_json("tiny-wait.json"), "plan": example_json("tiny-wait.plan.json")});
    let r = app.post("/v1/interlocks.csv", &body).await;
    assert_eq!(r.status(), StatusCode::OK);
    assert!(content_type(&r).starts_with("text/csv"), "{}", content_type(&r));
    let csv = r.text().await.unwrap();
    assert!(csv.starts_with("robot,step,kind,weld,waits_for_robot,waits_for_step,progress,nominal_wait"), "{csv}");
    assert_eq!(app.post("/v1/interlocks?format=csv", &body).await.text().await.unwrap(), csv);
    let (_, program) = app.post_json("/v1/interlocks", &body).await;
    assert_eq!(program["format"], "weldpath-interlocks");
    app.stop().await;
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn arrays_where_objects_belong_are_refused_at_any_depth_without_rust_type_names() {
    let app = spawn_app().await;
    let layout = example_json("tiny-wait.json");
    let parameters = json!({"population": 4, "generations": 2, "seed": 1});
    for (path, body, pointer) in [
        ("/v1/jobs", json!([null, layout, parameters, null]), ""),
        ("/v1/jobs", json!({"layout": layout, "parameters": [4, 2]}), "/parameters"),
        ("/v1/simulate", json!([null, layout, {"sequences": {}}, null]), ""),
    ] {
        let problem =
            assert_problem(app.post(path, &body).await, StatusCode::UNPROCESSABLE_ENTITY, "/problems/validation-error")
                .await;
        assert_eq!(problem["errors"][0]["path"], pointer, "{path}: {problem}");
        let text = problem.to_string();
        for rust in ["struct", "SubmitJob", "ParameterRequest", "SimulateRequest", "usize", "u64"] {
            assert!(!text.contains(rust), "{path}: {problem}");
        }
    }
    let (_, jobs) = app.get_json("/v1/jobs").await;
    assert_eq!(jobs["items"], json!([]), "nothing was stored");
    app.stop().await;
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn integers_may_have_a_zero_fraction_and_seeds_take_every_u64() {
    let app = spawn_app().await;
    let layout = example_json("tiny-wait.json");
    let job = app
        .submit(&json!({"layout": layout, "parameters": {"population": 4.0, "generations": 2e0, "seed": 18446744073709551615u64}}))
        .await;
    assert_eq!(job["parameters"]["population"], 4);
    assert_eq!(job["parameters"]["generations"], 2);
    assert_eq!(job["parameters"]["seed"], json!(18446744073709551615u64));
    let problem = assert_problem(
        app.post("/v1/jobs", &json!({"layout": layout, "parameters": {"population": 4.5}})).await,
        StatusCode::UNPROCESSABLE_ENTITY,
        "/problems/validation-error",
    )
    .await;
    assert_eq!(problem["errors"][0]["path"], "/parameters/population", "{problem}");
    assert!(!problem.to_string().contains("usize"), "{problem}");
    app.stop().await;
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn a_bad_last_event_id_and_a_from_beyond_int64_are_refused() {
    let app = spawn_app().await;
    let job = app
        .submit(&json!({"layout": example_json("tiny-wait.json"), "parameters": {"population": 4, "generations": 3, "seed": 1}}))
        .await;
    let id = job["id"].as_str().unwrap().to_string();
    app.wait_finished(&id).await;
    for bad in ["abc", "-1", "9223372036854775808", "1.5"] {
        let r = app
            .client
            .get(app.url(&format!("/v1/jobs/{id}/events")))
            .header("last-event-id", bad)
            .send()
            .await
            .unwrap();
        let problem = assert_problem(r, StatusCode::UNPROCESSABLE_ENTITY, "/problems/validation-error").await;
        assert_eq!(problem["errors"][0]["path"], "Last-Event-ID", "{bad}: {problem}");
    }
    let r =
        app.client.get(app.url(&format!("/v1/jobs/{id}/events"))).header("last-event-id", "1").send().await.unwrap();
    assert_eq!(r.status(), StatusCode::OK);
    let text = r.text().await.unwrap();
    assert!(text.contains("event: progress\nid: 2\n") || text.contains("id: 2\n"), "{text}");
    assert!(!text.contains("id: 1\n"), "generation 1 is not replayed after Last-Event-ID 1: {text}");

    let problem = assert_problem(
        app.get(&format!("/v1/jobs/{id}/generations?from=9223372036854775808")).await,
        StatusCode::UNPROCESSABLE_ENTITY,
        "/problems/validation-error",
    )
    .await;
    assert_eq!(problem["errors"][0]["path"], "from", "{problem}");
    let (status, page) = app.get_json(&format!("/v1/jobs/{id}/generations?from=9223372036854775807")).await;
    assert_eq!((status, &page["items"]), (StatusCode::OK, &json!([])));
    app.stop().await;
}

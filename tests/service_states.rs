//! Start states through the API: `POST /v1/states`, and `/v1/simulate` from a
//! state, with 422 and the pointer for every bad state.

use reqwest::StatusCode;
use serde_json::{Value, json};

use app::{assert_problem, example_json, spawn_app};

mod app;

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn a_state_from_the_api_simulates_the_rest_of_the_plan_and_bad_states_get_422() {
    let app = spawn_app().await;
    let layout = example_json("trans-panel.json");
    let plan = example_json("trans-panel.best.plan.json");
    let r = app
        .post(
            "/v1/states",
            &json!({"layout": layout, "plan": plan, "at": 1200, "down": [{"robot": "R5", "until": 1800}]}),
        )
        .await;
    assert_eq!(r.status(), StatusCode::OK);
    let state: Value = r.json().await.unwrap();
    assert_eq!(state["t0"], 1200.0);
    let r5 = state["robots"].as_array().unwrap().iter().find(|r| r["id"] == "R5").unwrap().clone();
    assert_eq!(r5["available_from"], 1800.0);
    assert_eq!(r5["when_down"], "in_place");

    let r = app.post("/v1/simulate", &json!({"layout": layout, "plan": plan, "start_state": state})).await;
    assert_eq!(r.status(), StatusCode::OK);
    let summary: Value = r.json().await.unwrap();
    assert!(summary["makespan"].as_f64().unwrap() > 1200.0);

    let mut cases: Vec<(Value, &str)> = Vec::new();
    let mut unknown = state.clone();
    unknown["done"].as_array_mut().unwrap().push(json!("nope"));
    cases.push((unknown, "/start_state/done/"));
    let mut twice = state.clone();
    let first = twice["done"][0].clone();
    twice["done"].as_array_mut().unwrap().push(first);
    cases.push((twice, "/start_state/done/"));
    let mut outside = state.clone();
    outside["robots"][0]["position"] = json!([15000, 7000]);
    cases.push((outside, "/start_state/robots/0/position"));
    let mut never = state.clone();
    never["robots"][4]["available_from"] = json!("never");
    cases.push((never, "/start_state/robots/4/available_from"));
    for (doc, pointer) in cases {
        let problem = assert_problem(
            app.post("/v1/simulate", &json!({"layout": layout, "plan": plan, "start_state": doc})).await,
            StatusCode::UNPROCESSABLE_ENTITY,
            "/problems/validation-error",
        )
        .await;
        let paths: Vec<&str> =
            problem["errors"].as_array().unwrap().iter().map(|e| e["path"].as_str().unwrap()).collect();
        assert!(paths.iter().all(|p| p.starts_with(pointer)), "{pointer}: {paths:?}");
    }
    let problem = assert_problem(
        app.post("/v1/states", &json!({"layout": layout, "plan": plan, "at": 5, "down": [{"robot": "R99"}]})).await,
        StatusCode::UNPROCESSABLE_ENTITY,
        "/problems/validation-error",
    )
    .await;
    assert_eq!(problem["errors"][0]["path"], "/down/0/robot");
    app.stop().await;
}

//! The committed OpenAPI document is the one the code generates, and it is
//! complete enough for OpenAPI 3.1 (every response has a description).

use serde_json::Value;

const COMMITTED: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/openapi/openapi.json");

#[test]
fn the_committed_document_is_up_to_date() {
    let generated = weldpath::http::openapi_json();
    if std::env::var_os("UPDATE_OPENAPI").is_some() {
        std::fs::write(COMMITTED, &generated).expect("openapi/openapi.json is writable");
        return;
    }
    let committed = std::fs::read_to_string(COMMITTED).unwrap_or_default();
    assert!(
        committed == generated,
        "openapi/openapi.json is stale. Regenerate it with\n\n    cargo run -- openapi > openapi/openapi.json\n\n\
         (or UPDATE_OPENAPI=1 cargo test --test openapi_document) and commit it."
    );
}

#[test]
fn every_route_and_response_is_documented() {
    let doc: Value = serde_json::from_str(&weldpath::http::openapi_json()).unwrap();
    assert_eq!(doc["openapi"].as_str().map(|v| &v[..3]), Some("3.1"));
    let paths = doc["paths"].as_object().unwrap();
    for route in [
        "/v1/layouts",
        "/v1/layouts/{id}",
        "/v1/jobs",
        "/v1/jobs/{id}",
        "/v1/jobs/{id}/cancel",
        "/v1/jobs/{id}/generations",
        "/v1/jobs/{id}/events",
        "/v1/jobs/{id}/result",
        "/v1/jobs/{id}/trace",
        "/v1/jobs/{id}/pareto",
        "/v1/jobs/{id}/schedules/{n}",
        "/v1/jobs/{id}/schedules/{n}/trace",
        "/v1/simulate",
        "/v1/simulate/compare",
        "/healthz",
        "/readyz",
        "/metrics",
    ] {
        assert!(paths.contains_key(route), "{route} is documented");
    }
    for (route, ops) in paths {
        for (method, op) in ops.as_object().unwrap() {
            let responses = op["responses"].as_object().unwrap();
            assert!(!responses.is_empty(), "{method} {route} has responses");
            for (status, r) in responses {
                let d = r["description"].as_str().unwrap_or("");
                assert!(!d.is_empty(), "{method} {route} {status} has a description");
            }
        }
    }
    let types = &doc["components"]["schemas"]["ProblemType"];
    assert!(types.to_string().contains("/problems/validation-error"), "problem types are listed: {types}");
}

//! The committed OpenAPI document is the one the code generates, and it is
//! complete enough for OpenAPI 3.1 (every response has a description).

use serde_json::{Value, json};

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
        "/v1/jobs/{id}/trace.json",
        "/v1/jobs/{id}/trace.chrome.json",
        "/v1/jobs/{id}/trace.csv",
        "/v1/jobs/{id}/baseline/trace.json",
        "/v1/jobs/{id}/pareto",
        "/v1/jobs/{id}/schedules/{n}",
        "/v1/jobs/{id}/schedules/{n}/trace.json",
        "/v1/jobs/{id}/schedules/{n}/trace.csv",
        "/v1/simulate",
        "/v1/simulate/trace.json",
        "/v1/simulate/trace.chrome.json",
        "/v1/simulate/trace.csv",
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

/// The document as JSON.
fn document() -> Value {
    serde_json::from_str(&weldpath::http::openapi_json()).unwrap()
}

/// The media types and schemas of an operation's 200 (or 201/202) answer.
fn success(doc: &Value, method: &str, path: &str) -> serde_json::Map<String, Value> {
    let responses = &doc["paths"][path][method]["responses"];
    let ok = ["200", "201", "202"].iter().find_map(|s| responses.get(*s)).unwrap_or(&Value::Null);
    ok["content"].as_object().cloned().unwrap_or_default()
}

#[test]
fn every_answer_declares_one_real_media_type() {
    let doc = document();
    for (route, ops) in doc["paths"].as_object().unwrap() {
        for (method, op) in ops.as_object().unwrap() {
            for (status, r) in op["responses"].as_object().unwrap() {
                let n = r.get("content").and_then(Value::as_object).map_or(0, |c| c.len());
                assert!(n <= 1, "{method} {route} {status} declares {n} media types; generated clients read one");
            }
        }
    }
    let schema = |method: &str, path: &str, media: &str| success(&doc, method, path)[media]["schema"].clone();
    assert_eq!(schema("post", "/v1/simulate", "application/json"), json!({"$ref": "#/components/schemas/Summary"}));
    for base in [
        "/v1/simulate/trace",
        "/v1/jobs/{id}/trace",
        "/v1/jobs/{id}/baseline/trace",
        "/v1/jobs/{id}/schedules/{n}/trace",
    ] {
        let method = if base.starts_with("/v1/simulate") { "post" } else { "get" };
        assert_eq!(
            schema(method, &format!("{base}.json"), "application/json")["$ref"],
            "#/components/schemas/TraceFile"
        );
        assert_eq!(
            schema(method, &format!("{base}.chrome.json"), "application/json")["$ref"],
            "#/components/schemas/ChromeTrace"
        );
        assert_eq!(schema(method, &format!("{base}.csv"), "text/csv"), json!({"type": "string"}));
    }
    let items = &doc["components"]["schemas"]["JobPage"]["properties"]["items"]["items"];
    assert_eq!(items, &json!({"$ref": "#/components/schemas/Job"}));
    let items = &doc["components"]["schemas"]["LayoutPage"]["properties"]["items"]["items"];
    assert_eq!(items, &json!({"$ref": "#/components/schemas/LayoutInfo"}));
}

#[test]
fn the_event_stream_is_a_string_with_both_event_types_in_x_item_schema() {
    let doc = document();
    let content = success(&doc, "get", "/v1/jobs/{id}/events");
    assert_eq!(content.keys().collect::<Vec<_>>(), ["text/event-stream"]);
    let stream = &content["text/event-stream"];
    assert_eq!(stream["schema"], json!({"type": "string"}));
    let item = &stream["x-itemSchema"];
    assert_eq!(item["discriminator"]["propertyName"], "event");
    let kinds: Vec<(&Value, &Value)> = item["oneOf"]
        .as_array()
        .unwrap()
        .iter()
        .map(|v| (&v["properties"]["event"]["const"], &v["properties"]["data"]["$ref"]))
        .collect();
    assert_eq!(
        kinds,
        [
            (&json!("progress"), &json!("#/components/schemas/Generation")),
            (&json!("status"), &json!("#/components/schemas/Job"))
        ]
    );
    for name in ["Generation", "Job"] {
        assert!(doc["components"]["schemas"].get(name).is_some(), "{name} is a component");
    }
}

#[test]
fn problem_types_have_names_for_generated_code() {
    let doc = document();
    let types = &doc["components"]["schemas"]["ProblemType"];
    let values = types["enum"].as_array().unwrap();
    let names = types["x-enum-varnames"].as_array().unwrap();
    assert_eq!(names.len(), values.len());
    let pairs: Vec<(&str, &str)> =
        values.iter().zip(names).map(|(v, n)| (v.as_str().unwrap(), n.as_str().unwrap())).collect();
    assert!(pairs.contains(&("/problems/validation-error", "VALIDATION_ERROR")), "{pairs:?}");
    assert!(pairs.contains(&("/problems/uri-too-long", "URI_TOO_LONG")), "{pairs:?}");
}

#[test]
fn the_server_s_constraints_are_in_the_schema() {
    let doc = document();
    let schemas = &doc["components"]["schemas"];
    let params = &schemas["JobParameters"]["properties"];
    assert_eq!(params["seed"]["maximum"], json!(u64::MAX), "{}", params["seed"]);
    assert_eq!(params["seed"].get("format"), None, "a u64 is not an int64: {}", params["seed"]);
    assert_eq!((&params["population"]["minimum"], &params["population"]["maximum"]), (&json!(2), &json!(10000)));
    assert_eq!(params["perturbation"]["maximum"].as_f64(), Some(1.0));
    assert_eq!(params["time_limit_s"]["exclusiveMinimum"].as_f64(), Some(0.0));
    assert_eq!(params["strategy"]["oneOf"][0]["$ref"], "#/components/schemas/Strategy", "{}", params["strategy"]);
    assert_eq!(schemas["Job"]["properties"]["created_at"]["format"], "date-time");
    assert_eq!(schemas["LayoutInfo"]["properties"]["created_at"]["format"], "date-time");
    for name in ["SubmitJob", "SimulateRequest", "CompareRequest", "InterlocksRequest"] {
        let s = &schemas[name];
        assert_eq!(s["if"]["required"], json!(["layout_id"]), "{name}");
        assert_eq!(s["then"]["properties"]["layout"]["type"], "null", "{name}");
        assert_eq!(s["else"]["required"], json!(["layout"]), "{name}");
    }
    let interference = &schemas["Interference"];
    assert_eq!(interference["if"]["properties"]["enabled"]["const"], json!(false));
    assert_eq!(interference["else"]["required"], json!(["delta_along", "delta_across"]));
    assert_eq!(schemas["SubmitJob"]["properties"]["layout"]["oneOf"][0]["$ref"], "#/components/schemas/Layout");
    assert_eq!(schemas["Layout"]["additionalProperties"], json!(false));
    assert_eq!(schemas["Point"]["maxItems"], json!(2));

    let parameter = |path: &str, name: &str| {
        let ps = doc["paths"][path]["get"]["parameters"].as_array().cloned().unwrap_or_default();
        ps.into_iter().find(|p| p["name"] == name).map(|p| p["schema"].clone()).unwrap_or(Value::Null)
    };
    assert_eq!(parameter("/v1/jobs/{id}/generations", "from")["maximum"], json!(i64::MAX));
    assert_eq!(parameter("/v1/jobs/{id}/events", "Last-Event-ID")["maximum"], json!(i64::MAX));
    let limit = parameter("/v1/jobs/{id}/generations", "limit");
    assert_eq!((&limit["minimum"], &limit["maximum"]), (&json!(1), &json!(1000)), "{limit}");
    let size = parameter("/v1/jobs", "page_size");
    assert_eq!((&size["minimum"], &size["maximum"]), (&json!(1), &json!(100)), "{size}");
    let key = doc["paths"]["/v1/jobs"]["post"]["parameters"][0]["schema"].clone();
    assert_eq!(key["pattern"], "^[!-~]+$", "{key}");
    assert_eq!(key["maxLength"], json!(255), "{key}");
}

#[test]
fn a_created_job_or_layout_links_to_the_operations_on_it() {
    let doc = document();
    let links = &doc["paths"]["/v1/jobs"]["post"]["responses"]["202"]["links"];
    assert_eq!(links["get_job"], json!({"operationId": "get_job", "parameters": {"id": "$response.body#/id"}}));
    assert_eq!(links["job_schedule_trace_csv"]["parameters"], json!({"id": "$response.body#/id", "n": "0"}));
    assert!(links.as_object().unwrap().len() >= 20, "{links}");
    let links = &doc["paths"]["/v1/layouts"]["post"]["responses"]["201"]["links"];
    assert_eq!(links["delete_layout"]["parameters"]["id"], "$response.body#/id");
}

/// One schema per concept: the plan in a result is the request's `Plan`, so
/// a client passes a result's plan back without converting it.
#[test]
fn results_carry_the_one_plan_schema() {
    let doc = document();
    let schemas = doc["components"]["schemas"].as_object().expect("schemas");
    assert!(schemas.contains_key("Plan"));
    assert!(!schemas.contains_key("PlanDocument"), "the twin plan schema is gone");
    for name in ["SolveResult", "RobustResult", "FrontSchedule"] {
        let text = serde_json::to_string(&schemas[name]).expect("a schema");
        assert!(text.contains("\"#/components/schemas/Plan\""), "{name} refers to Plan: {text}");
    }
}

/// An unsigned integer the server reads as a u64 has its exact range, also
/// where the field names its own minimum: a client may send 2^63 and the
/// server takes it (schemathesis found `stagnation_generations` left at int64).
#[test]
fn unsigned_integers_with_a_minimum_keep_the_u64_range() {
    let doc = document();
    let field = &doc["components"]["schemas"]["JobParameters"]["properties"]["stagnation_generations"];
    assert_eq!(field["minimum"], 1, "{field}");
    assert_eq!(field["maximum"].as_u64(), Some(u64::MAX), "{field}");
    assert!(field.get("format").is_none(), "int64 would cap it at 2^63 - 1: {field}");
}

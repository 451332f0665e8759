//! The OpenAPI document: metadata, shared schemas and the bearer scheme; the
//! paths come from the handlers' `#[utoipa::path]` attributes.

use utoipa::openapi::security::{HttpAuthScheme, HttpBuilder, SecurityScheme};
use utoipa::{Modify, OpenApi};

use super::error::{FieldError, Problem, ProblemType};
use crate::domain::optimizer::progress::Generation;

/// The document's fixed part.
#[derive(OpenApi)]
#[openapi(
    info(
        title = "weldpath",
        description = "Plans the welding paths of a multi-robot welding cell: stores layouts, runs optimization \
jobs on a worker pool, streams their progress and simulates plans.\n\n\
Every error is an RFC 9457 `application/problem+json` document whose `type` is one of the `ProblemType` values.\n\n\
When the service runs with `WELDPATH_API_TOKEN`, every route except `/healthz`, `/readyz` and the docs UI needs \
`Authorization: Bearer <token>`.",
        license(name = "MIT OR Apache-2.0", identifier = "MIT OR Apache-2.0")
    ),
    modifiers(&BearerAuth),
    security((), ("bearer" = [])),
    components(schemas(Problem, ProblemType, FieldError, Generation)),
    tags(
        (name = "layouts", description = "Stored welding-cell layouts."),
        (name = "jobs", description = "Optimization jobs."),
        (name = "progress", description = "Per-generation records, live events and results of jobs."),
        (name = "robust", description = "Robust jobs (`objective: robust`): the Pareto front of fast against robust schedules, each schedule and its trace."),
        (name = "simulate", description = "Synchronous evaluation of plans."),
        (name = "interlocks", description = "Controller programs: the interlocks (an action dependency graph) that keep a plan's passing order under any drift, so it cannot deadlock and its regions never interfere."),
        (name = "operations", description = "Health, readiness and metrics."),
    )
)]
pub struct ApiDoc;

/// Adds the optional bearer-token scheme.
struct BearerAuth;

impl Modify for BearerAuth {
    fn modify(&self, openapi: &mut utoipa::openapi::OpenApi) {
        let components = openapi.components.get_or_insert_with(Default::default);
        components.add_security_scheme(
            "bearer",
            SecurityScheme::Http(
                HttpBuilder::new()
                    .scheme(HttpAuthScheme::Bearer)
                    .description(Some("Required when the service runs with WELDPATH_API_TOKEN."))
                    .build(),
            ),
        );
    }
}

/// Names the `ProblemType` values for generated code (`x-enum-varnames`):
/// they are URIs, which generators would otherwise call `VALUE_0` …. Applied
/// to the finished document, since the routes' schemas replace the fixed part's.
pub struct ProblemTypeNames;

impl Modify for ProblemTypeNames {
    fn modify(&self, openapi: &mut utoipa::openapi::OpenApi) {
        use utoipa::openapi::extensions::ExtensionsBuilder;
        use utoipa::openapi::{RefOr, Schema};
        let Some(RefOr::T(Schema::Object(schema))) =
            openapi.components.as_mut().and_then(|c| c.schemas.get_mut("ProblemType"))
        else {
            return;
        };
        let names: Vec<String> = schema
            .enum_values
            .iter()
            .flatten()
            .filter_map(|v| v.as_str())
            .map(|uri| uri.trim_start_matches("/problems/").replace('-', "_").to_uppercase())
            .collect();
        let extensions = ExtensionsBuilder::new().add("x-enum-varnames", names).build();
        schema.extensions.get_or_insert_with(Default::default).merge(extensions);
    }
}

/// The path of the server-sent event stream.
pub const EVENTS_PATH: &str = "/v1/jobs/{id}/events";

/// Declares the event stream as OpenAPI 3.1 can: `text/event-stream` with a
/// string schema (3.1 has no `itemSchema`; openapi-python-client refuses 3.2),
/// and both event types in an `x-itemSchema` extension, a `oneOf` with a
/// discriminator on `event`.
pub fn describe_event_stream(doc: &mut utoipa::openapi::OpenApi) {
    use utoipa::openapi::extensions::ExtensionsBuilder;
    use utoipa::openapi::schema::{ObjectBuilder, Type};
    use utoipa::openapi::{ContentBuilder, RefOr};
    let item = |event: &str, id: &str, data: &str| {
        serde_json::json!({
            "type": "object",
            "required": ["event", "data"],
            "properties": {
                "event": {"type": "string", "const": event},
                "id": {"type": "string", "description": id},
                "data": {"$ref": format!("#/components/schemas/{data}")},
            },
        })
    };
    let item_schema = serde_json::json!({
        "oneOf": [
            item("progress", "The generation number.", "Generation"),
            item("status", "Absent.", "Job"),
        ],
        "discriminator": {"propertyName": "event"},
    });
    let content = ContentBuilder::new()
        .schema(Some(ObjectBuilder::new().schema_type(Type::String)))
        .extensions(Some(ExtensionsBuilder::new().add("x-itemSchema", item_schema).build()))
        .build();
    let Some(op) = doc.paths.paths.get_mut(EVENTS_PATH).and_then(|item| item.get.as_mut()) else { return };
    if let Some(RefOr::T(response)) = op.responses.responses.get_mut("200") {
        response.content.insert("text/event-stream".to_string(), content.into());
    }
}

/// Documents the 401 answer on every operation that needs the bearer token
/// when auth is on (all but the health checks).
pub fn add_unauthorized(doc: &mut utoipa::openapi::OpenApi) {
    use utoipa::openapi::{ContentBuilder, Ref, ResponseBuilder};
    let response = ResponseBuilder::new()
        .description("Auth is on and the bearer token is missing or wrong.")
        .content(
            super::error::PROBLEM_JSON,
            ContentBuilder::new().schema(Some(Ref::from_schema_name("Problem"))).build(),
        )
        .build();
    for (path, item) in doc.paths.paths.iter_mut() {
        if super::auth::is_public(path) {
            continue;
        }
        for op in [&mut item.get, &mut item.post, &mut item.put, &mut item.delete].into_iter().flatten() {
            op.responses.responses.entry("401".to_string()).or_insert_with(|| response.clone().into());
        }
    }
}

/// The request bodies that take a layout either stored (`layout_id`) or inline (`layout`).
const LAYOUT_REQUESTS: [&str; 4] = ["SubmitJob", "SimulateRequest", "CompareRequest", "InterlocksRequest"];

/// The integer parameters the server takes up to `i64::MAX` only (generation numbers).
const SIGNED_PARAMETERS: [(&str, &str); 2] = [("/v1/jobs/{id}/generations", "from"), (EVENTS_PATH, "Last-Event-ID")];

/// Adds to the finished document what utoipa's schema types cannot hold:
/// - the exact range of unsigned integers: utoipa writes a `u64` as
///   `format: int64, minimum: 0`, which promises a signed range, and its
///   bounds are floats (`1.8446744073709552e19`); the ranges here are exact;
/// - "exactly one of `layout_id` and `layout`" on each request that takes a
///   layout, as `if`/`then`/`else` (a null counts as absent, as the server
///   reads it): with a `layout_id`, no `layout`; without one, a `layout`;
/// - the interference margins, required (as numbers) unless `enabled` is false.
pub fn add_constraints(doc: &mut serde_json::Value) {
    unsigned_ranges(doc);
    one_plan_schema(doc);
    add_links(doc, "/v1/jobs", "post", &["200", "202"], "/v1/jobs/{id}");
    add_links(doc, "/v1/layouts", "post", &["201"], "/v1/layouts/{id}");
    for (path, name) in SIGNED_PARAMETERS {
        let Some(parameters) = doc.pointer_mut(&format!("/paths/{}/get/parameters", path.replace('/', "~1"))) else {
            continue;
        };
        for p in parameters.as_array_mut().into_iter().flatten().filter(|p| p["name"] == name) {
            p["schema"] = serde_json::json!({"type": "integer", "minimum": 0, "maximum": i64::MAX});
        }
    }
    let Some(schemas) = doc.pointer_mut("/components/schemas").and_then(serde_json::Value::as_object_mut) else {
        return;
    };
    if let Some(schema) = schemas.get_mut("Interference").and_then(serde_json::Value::as_object_mut) {
        schema.insert(
            "if".into(),
            serde_json::json!({"properties": {"enabled": {"const": false}}, "required": ["enabled"]}),
        );
        schema.insert("then".into(), serde_json::json!({}));
        schema.insert(
            "else".into(),
            serde_json::json!({
                "properties": {"delta_along": {"type": "number"}, "delta_across": {"type": "number"}},
                "required": ["delta_along", "delta_across"],
            }),
        );
    }
    for name in LAYOUT_REQUESTS {
        if let Some(schema) = schemas.get_mut(name).and_then(serde_json::Value::as_object_mut) {
            // Not a `oneOf` of two `required` lists: openapi-python-client then
            // drops the body's model (the call takes `Any`).
            schema.insert(
                "if".into(),
                serde_json::json!({"properties": {"layout_id": {"type": "string"}}, "required": ["layout_id"]}),
            );
            schema.insert("then".into(), serde_json::json!({"properties": {"layout": {"type": "null"}}}));
            schema.insert(
                "else".into(),
                serde_json::json!({"properties": {"layout": {"type": "object"}}, "required": ["layout"]}),
            );
        }
    }
}

/// One schema per concept: the plans in results are the domain's
/// `PlanDocument`, the same document as a request's `Plan`, so every
/// reference to it names `Plan` (with its constraints) and the twin schema
/// is dropped; a generated client then has one plan type to pass back.
fn one_plan_schema(doc: &mut serde_json::Value) {
    const TWIN: &str = "#/components/schemas/PlanDocument";
    fn rename(v: &mut serde_json::Value) {
        match v {
            serde_json::Value::Object(map) => {
                if map.get("$ref").and_then(serde_json::Value::as_str) == Some(TWIN) {
                    map.insert("$ref".into(), "#/components/schemas/Plan".into());
                }
                map.values_mut().for_each(rename);
            }
            serde_json::Value::Array(items) => items.iter_mut().for_each(rename),
            _ => {}
        }
    }
    let has_plan = doc.pointer("/components/schemas/Plan").is_some();
    if !has_plan {
        return;
    }
    rename(doc);
    if let Some(schemas) = doc.pointer_mut("/components/schemas").and_then(serde_json::Value::as_object_mut) {
        schemas.remove("PlanDocument");
    }
}

/// Gives every unsigned integer schema its exact range (see [`add_constraints`]).
fn unsigned_ranges(v: &mut serde_json::Value) {
    match v {
        serde_json::Value::Object(map) => {
            let integer = match map.get("type") {
                Some(serde_json::Value::String(t)) => t == "integer",
                Some(serde_json::Value::Array(ts)) => ts.iter().any(|t| t == "integer"),
                _ => false,
            };
            // A Rust unsigned integer: utoipa writes `minimum: 0`, or the
            // field's own `minimum` (>= 0) where it names one.
            let minimum = map.get("minimum").and_then(serde_json::Value::as_f64).filter(|m| *m >= 0.0);
            if let (true, Some(minimum)) = (integer, minimum) {
                let max = match map.get("format").and_then(serde_json::Value::as_str) {
                    Some("int64") => Some(serde_json::Value::from(u64::MAX)),
                    Some("int32") => Some(serde_json::Value::from(u32::MAX)),
                    _ => None,
                };
                if let Some(max) = max {
                    map.remove("format");
                    map.insert("minimum".into(), (minimum as u64).into());
                    let fits = map.get("maximum").and_then(serde_json::Value::as_f64).is_some_and(|m| m < 9.0e15);
                    if fits {
                        let m = map.get("maximum").and_then(serde_json::Value::as_f64).unwrap_or(0.0);
                        map.insert("maximum".into(), (m as u64).into());
                    } else {
                        map.insert("maximum".into(), max);
                    }
                }
            }
            map.values_mut().for_each(unsigned_ranges);
        }
        serde_json::Value::Array(items) => items.iter_mut().for_each(unsigned_ranges),
        _ => {}
    }
}

/// Links every operation under `prefix` (whose `{id}` is the new resource's
/// `id`, and `{n}` the first schedule) from the answers `statuses` of
/// `method path`, so clients and testers can follow a created id.
fn add_links(doc: &mut serde_json::Value, path: &str, method: &str, statuses: &[&str], prefix: &str) {
    let mut links = serde_json::Map::new();
    for (p, item) in doc["paths"].as_object().into_iter().flatten() {
        if !p.starts_with(prefix) {
            continue;
        }
        for op in item.as_object().into_iter().flat_map(|ops| ops.values()) {
            let Some(id) = op["operationId"].as_str() else { continue };
            let mut parameters = serde_json::json!({"id": "$response.body#/id"});
            if p.contains("{n}") {
                parameters["n"] = "0".into();
            }
            links.insert(id.to_string(), serde_json::json!({"operationId": id, "parameters": parameters}));
        }
    }
    let pointer = format!("/paths/{}/{method}/responses", path.replace('/', "~1"));
    let Some(responses) = doc.pointer_mut(&pointer) else { return };
    for status in statuses {
        if let Some(r) = responses.get_mut(*status).and_then(serde_json::Value::as_object_mut) {
            r.insert("links".into(), serde_json::Value::Object(links.clone()));
        }
    }
}

//! The OpenAPI document: metadata, shared schemas and the bearer scheme; the
//! paths come from the handlers' `#[utoipa::path]` attributes.

use utoipa::openapi::security::{HttpAuthScheme, HttpBuilder, SecurityScheme};
use utoipa::{Modify, OpenApi};

use super::error::{FieldError, Problem, ProblemType};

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
    components(schemas(Problem, ProblemType, FieldError)),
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

//! The request and response envelopes of the API, with their OpenAPI schemas.
//!
//! Domain types are served as they are, with schemas derived in the domain
//! (`Summary`, the trace, the optimizer parameters and their enums, the
//! store's `JobStatus`). What is here is a shape of its own: request bodies
//! (a layout given by id or inline, with a plan or parameters), a stored
//! record as the API shows it (without internal columns, with unsigned
//! counts), pages, and results as stored.

use serde::{Deserialize, Serialize};
use serde_json::Value;
use utoipa::ToSchema;

use crate::db::jobs::{JobRecord, JobStatus};
use crate::db::layouts::LayoutRecord;
use crate::domain::optimizer::params::{Distribution, Objective, ParameterRequest, Parameters, Robustness, Strategy};
use crate::domain::optimizer::progress::{Generation, Progress};
use crate::domain::optimizer::report::SolveResult;
use crate::domain::robust::report::{FrontPoint, FrontSchedule, RobustResult};

/// A stored layout, without its document.
///
/// The wire shape of a [`LayoutRecord`]: without its `seq` (the store's
/// pagination cursor, which page tokens hide) and with unsigned counts.
#[derive(Debug, Clone, Serialize, Deserialize, ToSchema)]
#[schema(description = "A stored layout, without its document.")]
pub struct LayoutInfo {
    /// Opaque id.
    #[schema(example = "5f0c8e0a4e7a4f7c9a1d2b3c4d5e6f70")]
    pub id: String,
    /// The layout's name, if it has one.
    pub name: Option<String>,
    /// When it was stored (RFC 3339).
    #[schema(example = "2025-01-31T12:00:00Z", format = DateTime)]
    pub created_at: String,
    /// Number of welds.
    pub welds: u64,
    /// Number of robots.
    pub robots: u64,
}

impl From<LayoutRecord> for LayoutInfo {
    fn from(r: LayoutRecord) -> LayoutInfo {
        LayoutInfo {
            id: r.id,
            name: r.name,
            created_at: r.created_at,
            welds: r.welds.max(0) as u64,
            robots: r.robots.max(0) as u64,
        }
    }
}

/// A page of stored layouts, newest first.
#[derive(Debug, Clone, Serialize, Deserialize, ToSchema)]
pub struct LayoutPage {
    /// The layouts.
    pub items: Vec<LayoutInfo>,
    /// Pass as `page_token` for the next page; null on the last page.
    pub next_page_token: Option<String>,
}

/// A stored layout with its document.
#[derive(Debug, Clone, Serialize, Deserialize, ToSchema)]
pub struct LayoutDetail {
    /// The stored layout's figures.
    #[serde(flatten)]
    pub info: LayoutInfo,
    /// The layout document as submitted (see `weldpath` layout format).
    #[schema(value_type = super::documents::LayoutDocument)]
    pub layout: Value,
}

/// The effective parameters of a job, defaults and the chosen seed filled in.
///
/// A real wire difference: the stored [`Parameters`] nest the robust settings
/// (`robust: {…}`), which the API has always shown flat beside the others.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, ToSchema)]
#[schema(description = "The effective parameters of a job, defaults and the chosen seed filled in.")]
pub struct EffectiveParameters {
    /// Individuals per generation.
    pub population: usize,
    /// Generation limit.
    pub generations: u64,
    /// Wall-time limit in seconds.
    pub time_limit_s: Option<f64>,
    /// Stagnation limit in generations.
    pub stagnation_generations: u64,
    /// Target objective.
    pub target_objective: Option<f64>,
    /// Deadlock penalty λ.
    pub lambda: f64,
    /// The seed.
    pub seed: u64,
    /// Search strategy.
    pub strategy: Strategy,
    /// Whether memetic local search runs.
    pub local_search: bool,
    /// Worker slots and evaluation threads.
    pub threads: usize,
    /// What the job optimizes.
    pub objective: Objective,
    /// The robustness measure (used by robust jobs).
    pub robustness: Robustness,
    /// Monte Carlo scenarios per individual during the search (robust jobs with `monte_carlo`).
    pub mc_samples: usize,
    /// Monte Carlo scenarios for each point of the final front (robust jobs).
    pub final_samples: usize,
    /// Perturbation fraction, p or σ (robust jobs).
    pub perturbation: f64,
    /// Perturbation distribution (robust jobs).
    pub distribution: Distribution,
    /// Pareto archive capacity (robust jobs).
    pub archive_size: usize,
}

impl From<&Parameters> for EffectiveParameters {
    fn from(p: &Parameters) -> EffectiveParameters {
        EffectiveParameters {
            population: p.population,
            generations: p.generations,
            time_limit_s: p.time_limit_s,
            stagnation_generations: p.stagnation_generations,
            target_objective: p.target_objective,
            lambda: p.lambda,
            seed: p.seed,
            strategy: p.strategy,
            local_search: p.local_search,
            threads: p.threads,
            objective: p.objective,
            robustness: p.robust.robustness,
            mc_samples: p.robust.mc_samples,
            final_samples: p.robust.final_samples,
            perturbation: p.robust.perturbation,
            distribution: p.robust.distribution,
            archive_size: p.robust.archive_size,
        }
    }
}

/// `POST /v1/jobs`: a layout (stored or inline), parameters and an optional warm start.
#[derive(Debug, Clone, Serialize, Deserialize, ToSchema)]
#[serde(deny_unknown_fields)]
#[schema(example = json!({"layout": {"name": "cell A", "table": {"width": 2000, "height": 1000},
    "defaults": {"travel_speed": 100, "weld_speed": 10, "descend_time": 0, "sense_time": 0, "ascend_time": 0, "service_time": 0},
    "interference": {"delta_along": 100, "delta_across": 100},
    "robots": [{"id": "R1", "home": [0, 0], "reach": {"min": [0, 0], "max": [2000, 1000]}}],
    "workpieces": [{"id": "P", "origin": [0, 0], "welds": [{"id": "W1", "start": [1000, 0], "end": [1000, 300]}]}]},
    "parameters": {"population": 4, "generations": 5, "seed": 7}}))]
pub struct SubmitJob {
    /// A stored layout's id; give this or `layout`.
    pub layout_id: Option<String>,
    /// An inline layout document; give this or `layout_id`.
    #[schema(value_type = Option<super::documents::LayoutDocument>)]
    pub layout: Option<Value>,
    /// Optimizer parameters.
    #[serde(default)]
    pub parameters: ParameterRequest,
    /// A plan `{"sequences": {"R1": ["W1", ...]}}` to start from; results are compared with it.
    /// With `start_state`, the current plan (full, or of the remaining welds) whose greedy
    /// continuation is the warm start.
    #[schema(value_type = Option<super::documents::PlanDocument>)]
    pub warm_start_plan: Option<Value>,
    /// Re-plan the remaining work from this start state (`POST /v1/states`): the job
    /// optimises the remaining welds and its result's `replan` compares the continuation
    /// of `warm_start_plan` (the naive plan without one) with the re-planned plan from
    /// `t0`. Makespan objective only.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    #[schema(value_type = Option<super::states::StartStateDocument>)]
    pub start_state: Option<Value>,
}

/// A job.
///
/// The wire shape of a [`JobRecord`]: without its `seq` (the pagination
/// cursor) and `threads` (in `parameters`), and with the parameters shown flat
/// ([`EffectiveParameters`]).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, ToSchema)]
#[schema(description = "A job.")]
pub struct Job {
    /// Opaque id.
    #[schema(example = "0b7d5c1e9f2a4b3c8d6e7f8091a2b3c4")]
    pub id: String,
    /// Lifecycle state.
    pub status: JobStatus,
    /// The stored layout it was submitted with; null for an inline layout.
    pub layout_id: Option<String>,
    /// The effective parameters, seed included.
    pub parameters: EffectiveParameters,
    /// Submission time (RFC 3339).
    #[schema(format = DateTime)]
    pub created_at: String,
    /// When a worker first started it (RFC 3339).
    #[schema(format = DateTime)]
    pub started_at: Option<String>,
    /// When it finished (RFC 3339).
    #[schema(format = DateTime)]
    pub finished_at: Option<String>,
    /// The id of the node (`--node-id`) that claimed it last: the one running it while it runs;
    /// null before its first claim.
    #[serde(default)]
    pub node: Option<String>,
    /// The latest generation's figures; null before the first generation.
    pub progress: Option<Progress>,
    /// Why its run stopped: generations, time_limit, stagnation, target or
    /// cancelled (as the result's `stop_reason`); null until it ends, and for
    /// a failed job or one cancelled before it started.
    #[schema(example = "time_limit")]
    pub stop_reason: Option<String>,
    /// Why it failed.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub error: Option<String>,
}

impl From<JobRecord> for Job {
    fn from(r: JobRecord) -> Job {
        Job {
            id: r.id,
            status: r.status,
            layout_id: r.layout_id,
            parameters: EffectiveParameters::from(&r.parameters.0),
            created_at: r.created_at,
            started_at: r.started_at,
            finished_at: r.finished_at,
            node: r.node,
            progress: r.progress.map(|p| p.0),
            stop_reason: r.stop_reason,
            error: r.error,
        }
    }
}

/// A page of jobs, newest first.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, ToSchema)]
pub struct JobPage {
    /// The jobs.
    pub items: Vec<Job>,
    /// Pass as `page_token` for the next page; null on the last page.
    pub next_page_token: Option<String>,
}

/// A page of generation records.
#[derive(Debug, Clone, Serialize, Deserialize, ToSchema)]
pub struct GenerationPage {
    /// The records, in generation order.
    pub items: Vec<Generation>,
    /// Pass as `from` for the next records; null when no more are stored yet.
    pub next_from: Option<u64>,
}

/// `POST /v1/simulate`: a layout (stored or inline) and a plan.
#[derive(Debug, Clone, Serialize, Deserialize, ToSchema)]
#[serde(deny_unknown_fields)]
#[schema(example = json!({"layout_id": "5f0c8e0a4e7a4f7c9a1d2b3c4d5e6f70", "plan": {"sequences": {"R1": ["W1"], "R2": ["W2"]}}}))]
pub struct SimulateRequest {
    /// A stored layout's id; give this or `layout`.
    pub layout_id: Option<String>,
    /// An inline layout document; give this or `layout_id`.
    #[schema(value_type = Option<super::documents::LayoutDocument>)]
    pub layout: Option<Value>,
    /// The plan, `{"sequences": {"R1": ["W1", ...]}}`.
    #[schema(value_type = super::documents::PlanDocument)]
    pub plan: Value,
    /// Deadlock penalty λ in seconds, >= 0 (default 1000).
    #[schema(minimum = 0)]
    pub lambda: Option<f64>,
    /// Simulate from this start state (`POST /v1/states`): the plan sequences the
    /// remaining welds, or is a full plan whose done welds are skipped.
    #[schema(value_type = Option<super::states::StartStateDocument>)]
    pub start_state: Option<Value>,
}

/// `POST /v1/interlocks`: a layout (stored or inline) and a plan.
#[derive(Debug, Clone, Serialize, Deserialize, ToSchema)]
pub struct InterlocksRequest {
    /// A stored layout's id; give this or `layout`.
    pub layout_id: Option<String>,
    /// An inline layout document; give this or `layout_id`.
    #[schema(value_type = Option<super::documents::LayoutDocument>)]
    pub layout: Option<Value>,
    /// The plan, `{"sequences": {"R1": ["W1", ...]}}`; its nominal simulation must be deadlock-free.
    #[schema(value_type = super::documents::PlanDocument)]
    pub plan: Value,
}

/// `POST /v1/simulate/compare`: a layout (stored or inline) and two plans.
#[derive(Debug, Clone, Serialize, Deserialize, ToSchema)]
#[serde(deny_unknown_fields)]
pub struct CompareRequest {
    /// A stored layout's id; give this or `layout`.
    pub layout_id: Option<String>,
    /// An inline layout document; give this or `layout_id`.
    #[schema(value_type = Option<super::documents::LayoutDocument>)]
    pub layout: Option<Value>,
    /// Exactly two plans, a and b.
    #[schema(value_type = Vec<super::documents::PlanDocument>, min_items = 2, max_items = 2)]
    pub plans: Vec<Value>,
    /// Deadlock penalty λ in seconds, >= 0 (default 1000).
    #[schema(minimum = 0)]
    pub lambda: Option<f64>,
}

/// The answer of `/healthz` and `/readyz`.
#[derive(Debug, Clone, Serialize, Deserialize, ToSchema)]
pub struct Health {
    /// `ok` or `ready`.
    pub status: String,
}

/// One point of a robust job's final Pareto front: the domain's point,
/// with `index`, the same number as `schedule_id`, which older clients read.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, ToSchema)]
pub struct ParetoPoint {
    /// The point's figures.
    #[serde(flatten)]
    pub point: FrontPoint,
    /// The same number as `schedule_id`.
    pub index: u64,
}

impl From<FrontPoint> for ParetoPoint {
    fn from(point: FrontPoint) -> ParetoPoint {
        ParetoPoint { index: point.schedule_id as u64, point }
    }
}

/// `GET /v1/jobs/{id}/pareto`: the final front.
///
/// A view of a [`RobustResult`]: its points without plans, and its three
/// chosen schedules as their numbers in the front.
#[derive(Debug, Clone, Serialize, Deserialize, ToSchema)]
#[schema(description = "`GET /v1/jobs/{id}/pareto`: the final front.")]
pub struct ParetoFront {
    /// The points, sorted by makespan, numbered from 0.
    pub items: Vec<ParetoPoint>,
    /// The front's hypervolume against `reference`.
    pub hypervolume: f64,
    /// The hypervolume's reference point as (J, robustness loss): the worst
    /// value of each objective in the initial population; the loss is
    /// −slack for `slack`, the robustness itself for `monte_carlo`.
    pub reference: [f64; 2],
    /// The robustness measure: `slack` or `monte_carlo`.
    pub robustness: Robustness,
    /// Index of the fastest deadlock-free schedule (the fastest, if none is).
    pub fastest: Option<u64>,
    /// Index of the knee point.
    pub knee: Option<u64>,
    /// Index of the most robust schedule.
    pub most_robust: Option<u64>,
}

/// `GET /v1/jobs/{id}/schedules/{n}`: one point of the final front with its
/// plan (`POST /v1/simulate` accepts it), and `index` as on [`ParetoPoint`].
#[derive(Debug, Clone, Serialize, Deserialize, ToSchema)]
pub struct Schedule {
    /// The point's figures and plan.
    #[serde(flatten)]
    pub schedule: FrontSchedule,
    /// The same number as `schedule_id`.
    pub index: u64,
}

impl From<FrontSchedule> for Schedule {
    fn from(schedule: FrontSchedule) -> Schedule {
        Schedule { index: schedule.point.schedule_id as u64, schedule }
    }
}

/// `GET /v1/jobs/{id}/result`: a makespan job's result or a robust job's,
/// both the domain's typed results as they are stored.
#[derive(Debug, Clone, Serialize, Deserialize, ToSchema)]
#[serde(untagged)]
pub enum AnyJobResult {
    /// `objective: makespan` (the default).
    Makespan(Box<SolveResult>),
    /// `objective: robust`: has `mode: "robust"`.
    Robust(Box<RobustResult>),
}

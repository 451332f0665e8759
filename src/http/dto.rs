//! The request and response bodies of the API, with their OpenAPI schemas.
//! Domain types stay free of HTTP concerns; these mirror them.

use serde::{Deserialize, Serialize};
use serde_json::Value;
use utoipa::ToSchema;

use crate::db::generations::GenerationRow;
use crate::db::jobs::{JobRecord, JobStatus, Progress};
use crate::db::layouts::LayoutRecord;
use crate::domain::optimizer::params::{Distribution, Objective, ParameterRequest, Parameters, Robustness, Strategy};
use crate::domain::trace::Summary;

/// A stored layout, without its document.
#[derive(Debug, Clone, Serialize, Deserialize, ToSchema)]
pub struct LayoutInfo {
    /// Opaque id.
    #[schema(example = "5f0c8e0a4e7a4f7c9a1d2b3c4d5e6f70")]
    pub id: String,
    /// The layout's name, if it has one.
    pub name: Option<String>,
    /// When it was stored (RFC 3339).
    #[schema(example = "2025-01-31T12:00:00Z")]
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

/// A stored layout with its document.
#[derive(Debug, Clone, Serialize, Deserialize, ToSchema)]
pub struct LayoutDetail {
    /// The stored layout's figures.
    #[serde(flatten)]
    pub info: LayoutInfo,
    /// The layout document as submitted (see `weldpath` layout format).
    #[schema(value_type = Object)]
    pub layout: Value,
}

/// Search strategy.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, ToSchema)]
#[serde(rename_all = "snake_case")]
pub enum StrategyName {
    /// The paper's GA plus heuristic seeding and memetic local search.
    Memetic,
    /// The plain GA of the paper.
    Paper,
}

impl From<StrategyName> for Strategy {
    fn from(s: StrategyName) -> Strategy {
        match s {
            StrategyName::Memetic => Strategy::Memetic,
            StrategyName::Paper => Strategy::Paper,
        }
    }
}

impl From<Strategy> for StrategyName {
    fn from(s: Strategy) -> StrategyName {
        match s {
            Strategy::Memetic => StrategyName::Memetic,
            Strategy::Paper => StrategyName::Paper,
        }
    }
}

/// What a job optimizes.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, ToSchema)]
#[serde(rename_all = "snake_case")]
pub enum ObjectiveName {
    /// J = makespan + λ·deadlocks, one objective: the best plan.
    Makespan,
    /// The Pareto front of J against robustness (NSGA-II with an archive).
    Robust,
}

/// The robustness measure of a robust job.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, ToSchema)]
#[serde(rename_all = "snake_case")]
pub enum RobustnessName {
    /// The smallest time gap, s, between different robots on a boundary region (maximised).
    Slack,
    /// p95 makespan + λ × deadlock probability under perturbed durations (minimised).
    MonteCarlo,
    /// p95 makespan of interlocked execution under perturbed durations (minimised); never deadlocks.
    Interlocked,
}

/// How motion durations are perturbed.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, ToSchema)]
#[serde(rename_all = "snake_case")]
pub enum DistributionName {
    /// Factor uniform in [1 − p, 1 + p].
    Uniform,
    /// Factor 1 + σ·z, z standard normal truncated to [−3, 3], at least 0.05.
    Normal,
}

/// Converts between an API enum and its domain twin, both ways.
macro_rules! mirror {
    ($api:ident, $domain:ident, $($variant:ident),+) => {
        impl From<$api> for $domain {
            fn from(v: $api) -> $domain {
                match v { $($api::$variant => $domain::$variant),+ }
            }
        }
        impl From<$domain> for $api {
            fn from(v: $domain) -> $api {
                match v { $($domain::$variant => $api::$variant),+ }
            }
        }
    };
}

mirror!(ObjectiveName, Objective, Makespan, Robust);
mirror!(RobustnessName, Robustness, Slack, MonteCarlo, Interlocked);
mirror!(DistributionName, Distribution, Uniform, Normal);

/// Optimizer parameters as submitted; every one is optional.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize, ToSchema)]
#[serde(deny_unknown_fields)]
#[schema(example = json!({"population": 40, "generations": 300, "seed": 7}))]
pub struct JobParameters {
    /// Individuals per generation, in [2, 10000] (default 100).
    pub population: Option<usize>,
    /// Generation limit, in [1, 10^7] (default 1000).
    pub generations: Option<u64>,
    /// Wall-time limit in seconds, > 0 (default none).
    pub time_limit_s: Option<f64>,
    /// Stop after this many generations without improvement, >= 1 (default 200).
    pub stagnation_generations: Option<u64>,
    /// Stop once the best objective reaches this value (default none).
    pub target_objective: Option<f64>,
    /// Deadlock penalty λ in seconds, >= 0 (default 1000).
    pub lambda: Option<f64>,
    /// Seed of every random choice (random when omitted; the job shows the chosen one).
    pub seed: Option<u64>,
    /// Search strategy (default memetic).
    pub strategy: Option<StrategyName>,
    /// Memetic local search on or off (default on).
    pub local_search: Option<bool>,
    /// Worker slots the job takes and threads it evaluates with (default 1).
    pub threads: Option<usize>,
    /// `makespan` (default): the best plan; `robust`: the Pareto front of J against robustness.
    pub objective: Option<ObjectiveName>,
    /// Robust jobs: the second objective, `slack` (default), `monte_carlo` or `interlocked`.
    pub robustness: Option<RobustnessName>,
    /// Robust jobs: Monte Carlo scenarios per individual during the search, in [1, 100000] (default 30).
    pub mc_samples: Option<usize>,
    /// Robust jobs: Monte Carlo scenarios for each point of the final front, in [1, 1000000] (default 500).
    pub final_samples: Option<usize>,
    /// Robust jobs: perturbation of motion durations as a fraction in [0, 1]: p for uniform, σ for normal (default 0.1).
    pub perturbation: Option<f64>,
    /// Robust jobs: `uniform` (default) or `normal` perturbation factors.
    pub distribution: Option<DistributionName>,
    /// Robust jobs: most schedules the Pareto archive keeps, in [1, 10000] (default 100).
    pub archive_size: Option<usize>,
}

impl From<&JobParameters> for ParameterRequest {
    fn from(p: &JobParameters) -> ParameterRequest {
        ParameterRequest {
            population: p.population,
            generations: p.generations,
            time_limit_s: p.time_limit_s,
            stagnation_generations: p.stagnation_generations,
            target_objective: p.target_objective,
            lambda: p.lambda,
            seed: p.seed,
            strategy: p.strategy.map(Strategy::from),
            local_search: p.local_search,
            threads: p.threads,
            objective: p.objective.map(Objective::from),
            robustness: p.robustness.map(Robustness::from),
            mc_samples: p.mc_samples,
            final_samples: p.final_samples,
            perturbation: p.perturbation,
            distribution: p.distribution.map(Distribution::from),
            archive_size: p.archive_size,
        }
    }
}

/// The effective parameters of a job, defaults and the chosen seed filled in.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, ToSchema)]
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
    pub strategy: StrategyName,
    /// Whether memetic local search runs.
    pub local_search: bool,
    /// Worker slots and evaluation threads.
    pub threads: usize,
    /// What the job optimizes.
    pub objective: ObjectiveName,
    /// The robustness measure (used by robust jobs).
    pub robustness: RobustnessName,
    /// Monte Carlo scenarios per individual during the search (robust jobs with `monte_carlo`).
    pub mc_samples: usize,
    /// Monte Carlo scenarios for each point of the final front (robust jobs).
    pub final_samples: usize,
    /// Perturbation fraction, p or σ (robust jobs).
    pub perturbation: f64,
    /// Perturbation distribution (robust jobs).
    pub distribution: DistributionName,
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
            strategy: p.strategy.into(),
            local_search: p.local_search,
            threads: p.threads,
            objective: p.objective.into(),
            robustness: p.robust.robustness.into(),
            mc_samples: p.robust.mc_samples,
            final_samples: p.robust.final_samples,
            perturbation: p.robust.perturbation,
            distribution: p.robust.distribution.into(),
            archive_size: p.robust.archive_size,
        }
    }
}

/// `POST /v1/jobs`: a layout (stored or inline), parameters and an optional warm start.
#[derive(Debug, Clone, Serialize, Deserialize, ToSchema)]
#[serde(deny_unknown_fields)]
#[schema(example = json!({"layout_id": "5f0c8e0a4e7a4f7c9a1d2b3c4d5e6f70", "parameters": {"population": 40, "generations": 300, "seed": 7}}))]
pub struct SubmitJob {
    /// A stored layout's id; give this or `layout`.
    pub layout_id: Option<String>,
    /// An inline layout document; give this or `layout_id`.
    #[schema(value_type = Option<Object>)]
    pub layout: Option<Value>,
    /// Optimizer parameters.
    #[serde(default)]
    pub parameters: JobParameters,
    /// A plan `{"sequences": {"R1": ["W1", ...]}}` to start from; results are compared with it.
    #[schema(value_type = Option<Object>)]
    pub warm_start_plan: Option<Value>,
}

/// A job's status name.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, ToSchema)]
#[serde(rename_all = "lowercase")]
pub enum JobState {
    /// Waiting for worker slots.
    Queued,
    /// Running.
    Running,
    /// Finished; a result exists.
    Succeeded,
    /// Could not run; see `error`.
    Failed,
    /// Cancelled; a result (the best so far) exists if it had started.
    Cancelled,
}

impl From<JobStatus> for JobState {
    fn from(s: JobStatus) -> JobState {
        match s {
            JobStatus::Queued => JobState::Queued,
            JobStatus::Running => JobState::Running,
            JobStatus::Succeeded => JobState::Succeeded,
            JobStatus::Failed => JobState::Failed,
            JobStatus::Cancelled => JobState::Cancelled,
        }
    }
}

impl From<JobState> for JobStatus {
    fn from(s: JobState) -> JobStatus {
        match s {
            JobState::Queued => JobStatus::Queued,
            JobState::Running => JobStatus::Running,
            JobState::Succeeded => JobStatus::Succeeded,
            JobState::Failed => JobStatus::Failed,
            JobState::Cancelled => JobStatus::Cancelled,
        }
    }
}

/// The latest generation's figures. For robust jobs, `best_objective` is
/// the best J in the Pareto archive and `best_makespan`/`best_deadlocks`
/// describe its fastest deadlock-free schedule (the lowest-J one when none is
/// deadlock-free); `front_size` and `hypervolume` are present.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, ToSchema)]
pub struct JobProgress {
    /// Generations completed.
    pub generation: u64,
    /// J of the best plan so far.
    #[serde(serialize_with = "crate::domain::finite::number")]
    pub best_objective: f64,
    /// Its makespan, s.
    #[serde(serialize_with = "crate::domain::finite::number")]
    pub best_makespan: f64,
    /// Its deadlocks.
    pub best_deadlocks: u32,
    /// Simulator evaluations so far.
    pub evaluations: u64,
    /// Wall time spent so far, s.
    #[serde(serialize_with = "crate::domain::finite::number")]
    pub elapsed_s: f64,
    /// Robust jobs only: points in the archive's Pareto front.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub front_size: Option<u32>,
    /// Robust jobs only: the front's hypervolume against the reference point fixed at generation 0.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    #[serde(serialize_with = "crate::domain::finite::option")]
    pub hypervolume: Option<f64>,
}

impl From<Progress> for JobProgress {
    fn from(p: Progress) -> JobProgress {
        JobProgress {
            generation: p.generation,
            best_objective: p.best_objective,
            best_makespan: p.best_makespan,
            best_deadlocks: p.best_deadlocks,
            evaluations: p.evaluations,
            elapsed_s: p.elapsed_s,
            front_size: p.front_size,
            hypervolume: p.hypervolume,
        }
    }
}

/// A job.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, ToSchema)]
pub struct Job {
    /// Opaque id.
    #[schema(example = "0b7d5c1e9f2a4b3c8d6e7f8091a2b3c4")]
    pub id: String,
    /// Lifecycle state.
    pub status: JobState,
    /// The stored layout it was submitted with; null for an inline layout.
    pub layout_id: Option<String>,
    /// The effective parameters, seed included.
    pub parameters: EffectiveParameters,
    /// Submission time (RFC 3339).
    pub created_at: String,
    /// When a worker first started it.
    pub started_at: Option<String>,
    /// When it finished.
    pub finished_at: Option<String>,
    /// The id of the node (`--node-id`) that claimed it last: the one running it while it runs;
    /// null before its first claim.
    #[serde(default)]
    pub node: Option<String>,
    /// The latest generation's figures; null before the first generation.
    pub progress: Option<JobProgress>,
    /// Why it failed.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub error: Option<String>,
}

impl From<JobRecord> for Job {
    fn from(r: JobRecord) -> Job {
        Job {
            id: r.id,
            status: r.status.into(),
            layout_id: r.layout_id,
            parameters: EffectiveParameters::from(&r.parameters.0),
            created_at: r.created_at,
            started_at: r.started_at,
            finished_at: r.finished_at,
            node: r.node,
            progress: r.progress.map(|p| p.0.into()),
            error: r.error,
        }
    }
}

/// One generation's record.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, ToSchema)]
pub struct Generation {
    /// The generation number (0 is the initial population).
    pub generation: u64,
    /// Wall time since the start, s.
    #[serde(serialize_with = "crate::domain::finite::number")]
    pub elapsed_s: f64,
    /// Simulator evaluations so far.
    pub evaluations: u64,
    /// J of the best plan so far.
    #[serde(serialize_with = "crate::domain::finite::number")]
    pub best_objective: f64,
    /// Its makespan, s.
    #[serde(serialize_with = "crate::domain::finite::number")]
    pub best_makespan: f64,
    /// Its deadlocks.
    pub best_deadlocks: u32,
    /// Mean J of the population.
    #[serde(serialize_with = "crate::domain::finite::number")]
    pub mean_objective: f64,
    /// Worst J of the population.
    #[serde(serialize_with = "crate::domain::finite::number")]
    pub worst_objective: f64,
    /// Every individual's J in rank order (f32 precision); null when not kept
    /// (runs over 1000 generations keep it for 1000 evenly spaced ones).
    pub ranked: Option<Vec<f32>>,
    /// Robust jobs only: the archive's Pareto front as `[J, robustness]`
    /// pairs sorted by J; absent when not kept for this generation (runs over
    /// 1000 generations keep it for 1000 evenly spaced ones, like `ranked`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub front: Option<Vec<[f64; 2]>>,
    /// Robust jobs only: the number of points in the front.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub front_size: Option<u32>,
    /// Robust jobs only: the front's hypervolume against the reference point fixed at generation 0.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    #[serde(serialize_with = "crate::domain::finite::option")]
    pub hypervolume: Option<f64>,
}

impl From<GenerationRow> for Generation {
    fn from(r: GenerationRow) -> Generation {
        Generation {
            generation: r.generation,
            elapsed_s: r.elapsed_s,
            evaluations: r.evaluations,
            best_objective: r.best_objective,
            best_makespan: r.best_makespan,
            best_deadlocks: r.best_deadlocks,
            mean_objective: r.mean_objective,
            worst_objective: r.worst_objective,
            ranked: r.ranked,
            front: r.front,
            front_size: r.front_size,
            hypervolume: r.hypervolume,
        }
    }
}

/// A page of generation records.
#[derive(Debug, Clone, Serialize, Deserialize, ToSchema)]
pub struct GenerationPage {
    /// The records, in generation order.
    pub items: Vec<Generation>,
    /// Pass as `from` for the next records; null when no more are stored yet.
    pub next_from: Option<u64>,
}

/// The data of a `progress` server-sent event.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, ToSchema)]
pub struct ProgressEvent {
    /// The generation number (also the event id).
    pub generation: u64,
    /// J of the best plan so far.
    #[serde(serialize_with = "crate::domain::finite::number")]
    pub best_objective: f64,
    /// Its makespan, s.
    #[serde(serialize_with = "crate::domain::finite::number")]
    pub best_makespan: f64,
    /// Its deadlocks.
    pub best_deadlocks: u32,
    /// Mean J of the population.
    #[serde(serialize_with = "crate::domain::finite::number")]
    pub mean_objective: f64,
    /// Worst J of the population.
    #[serde(serialize_with = "crate::domain::finite::number")]
    pub worst_objective: f64,
    /// Simulator evaluations so far.
    pub evaluations: u64,
    /// Wall time spent so far, s.
    #[serde(serialize_with = "crate::domain::finite::number")]
    pub elapsed_s: f64,
    /// Robust jobs only: the archive's Pareto front as `[J, robustness]`
    /// pairs sorted by J; absent when not kept for this generation (runs over
    /// 1000 generations keep it for 1000 evenly spaced ones, like `ranked`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub front: Option<Vec<[f64; 2]>>,
    /// Robust jobs only: the number of points in the front.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub front_size: Option<u32>,
    /// Robust jobs only: the front's hypervolume against the reference point fixed at generation 0.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    #[serde(serialize_with = "crate::domain::finite::option")]
    pub hypervolume: Option<f64>,
}

impl From<GenerationRow> for ProgressEvent {
    fn from(r: GenerationRow) -> ProgressEvent {
        ProgressEvent {
            generation: r.generation,
            best_objective: r.best_objective,
            best_makespan: r.best_makespan,
            best_deadlocks: r.best_deadlocks,
            mean_objective: r.mean_objective,
            worst_objective: r.worst_objective,
            evaluations: r.evaluations,
            elapsed_s: r.elapsed_s,
            front: r.front,
            front_size: r.front_size,
            hypervolume: r.hypervolume,
        }
    }
}

/// Figures of the baseline plan a result is compared with.
#[derive(Debug, Clone, Serialize, Deserialize, ToSchema)]
pub struct BaselineFigures {
    /// `naive` or `warm_start`.
    pub source: String,
    /// Its J.
    pub objective: f64,
    /// Its makespan, s.
    pub makespan: f64,
    /// Its deadlocks.
    pub deadlocks: u32,
}

/// A robot's figures in a result.
#[derive(Debug, Clone, Serialize, Deserialize, ToSchema)]
pub struct RobotFigures {
    /// Robot id.
    pub id: String,
    /// Completion time, s.
    pub completion_time: f64,
    /// Wait time, s.
    pub wait_time: f64,
    /// Number of welds.
    pub welds: usize,
    /// Travel distance apart from welding, mm.
    pub travel_distance: f64,
}

/// A job's result: the same summary as `weldpath solve` prints, plus per-robot figures.
#[derive(Debug, Clone, Serialize, Deserialize, ToSchema)]
pub struct JobResult {
    /// J of the best plan.
    pub objective: f64,
    /// Its makespan, s.
    pub makespan: f64,
    /// Its deadlocks.
    pub deadlocks: u32,
    /// The makespan lower bound, s.
    pub lower_bound: f64,
    /// (makespan − bound) / bound; null when the bound is 0.
    pub gap: Option<f64>,
    /// The baseline's figures.
    pub baseline: BaselineFigures,
    /// 1 − makespan / baseline makespan; null when the baseline's is 0.
    pub improvement: Option<f64>,
    /// Generations completed.
    pub generations: u64,
    /// Simulator evaluations.
    pub evaluations: u64,
    /// Wall time, s.
    pub elapsed_s: f64,
    /// The seed.
    pub seed: u64,
    /// Why the run stopped: generations, time_limit, stagnation, target or cancelled.
    pub stop_reason: String,
    /// The best plan, `{"sequences": {"R1": ["W1", ...]}}`.
    #[schema(value_type = Object)]
    pub plan: Value,
    /// Per-robot figures of the best plan.
    pub robots: Vec<RobotFigures>,
}

/// `POST /v1/simulate`: a layout (stored or inline) and a plan.
#[derive(Debug, Clone, Serialize, Deserialize, ToSchema)]
#[serde(deny_unknown_fields)]
#[schema(example = json!({"layout_id": "5f0c8e0a4e7a4f7c9a1d2b3c4d5e6f70", "plan": {"sequences": {"R1": ["W1"], "R2": ["W2"]}}}))]
pub struct SimulateRequest {
    /// A stored layout's id; give this or `layout`.
    pub layout_id: Option<String>,
    /// An inline layout document; give this or `layout_id`.
    #[schema(value_type = Option<Object>)]
    pub layout: Option<Value>,
    /// The plan, `{"sequences": {"R1": ["W1", ...]}}`.
    #[schema(value_type = Object)]
    pub plan: Value,
    /// Deadlock penalty λ in seconds, >= 0 (default 1000).
    pub lambda: Option<f64>,
}

/// `POST /v1/interlocks`: a layout (stored or inline) and a plan.
#[derive(Debug, Clone, Serialize, Deserialize, ToSchema)]
pub struct InterlocksRequest {
    /// A stored layout's id; give this or `layout`.
    pub layout_id: Option<String>,
    /// An inline layout document; give this or `layout_id`.
    #[schema(value_type = Option<Object>)]
    pub layout: Option<Value>,
    /// The plan, `{"sequences": {"R1": ["W1", ...]}}`; its nominal simulation must be deadlock-free.
    #[schema(value_type = Object)]
    pub plan: Value,
}

/// `POST /v1/simulate/compare`: a layout (stored or inline) and two plans.
#[derive(Debug, Clone, Serialize, Deserialize, ToSchema)]
#[serde(deny_unknown_fields)]
pub struct CompareRequest {
    /// A stored layout's id; give this or `layout`.
    pub layout_id: Option<String>,
    /// An inline layout document; give this or `layout_id`.
    #[schema(value_type = Option<Object>)]
    pub layout: Option<Value>,
    /// Exactly two plans, a and b.
    #[schema(value_type = Vec<Object>, min_items = 2, max_items = 2)]
    pub plans: Vec<Value>,
    /// Deadlock penalty λ in seconds, >= 0 (default 1000).
    pub lambda: Option<f64>,
}

/// A robot's figures in a simulation summary.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, ToSchema)]
pub struct RobotSummary {
    /// Robot id.
    pub id: String,
    /// When its last motion ends, s.
    pub completion_time: f64,
    /// Time spent waiting for others, s.
    pub wait_time: f64,
    /// Number of welds.
    pub welds: usize,
}

/// The summary of one simulated plan, as `weldpath simulate` prints it.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, ToSchema)]
pub struct SimulationSummary {
    /// Max completion time over robots, s.
    #[serde(serialize_with = "crate::domain::finite::number")]
    pub makespan: f64,
    /// Number of deadlocks.
    pub deadlocks: u32,
    /// J = makespan + λ · deadlocks.
    #[serde(serialize_with = "crate::domain::finite::number")]
    pub objective: f64,
    /// Sum of wait times, s.
    #[serde(serialize_with = "crate::domain::finite::number")]
    pub total_wait: f64,
    /// Every robot, in layout order.
    pub robots: Vec<RobotSummary>,
}

impl From<Summary> for SimulationSummary {
    fn from(s: Summary) -> SimulationSummary {
        SimulationSummary {
            makespan: s.makespan,
            deadlocks: s.deadlocks,
            objective: s.objective,
            total_wait: s.total_wait,
            robots: s
                .robots
                .into_iter()
                .map(|r| RobotSummary {
                    id: r.id,
                    completion_time: r.completion_time,
                    wait_time: r.wait_time,
                    welds: r.welds,
                })
                .collect(),
        }
    }
}

/// A robot's differences, b − a.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, ToSchema)]
pub struct RobotDifference {
    /// Robot id.
    pub id: String,
    /// Completion time difference, s.
    pub completion_time: f64,
    /// Wait time difference, s.
    pub wait_time: f64,
    /// Weld count difference.
    pub welds: i64,
}

/// The differences b − a of two summaries.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, ToSchema)]
pub struct SummaryDifference {
    /// Makespan difference, s (negative: b is faster).
    pub makespan: f64,
    /// Deadlock count difference.
    pub deadlocks: i64,
    /// Objective difference.
    pub objective: f64,
    /// Total wait difference, s.
    pub total_wait: f64,
    /// Per robot, in layout order.
    pub robots: Vec<RobotDifference>,
    /// Which plan has the lower objective: `a`, `b` or `tie`.
    pub better: String,
}

/// Two summaries and their differences.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, ToSchema)]
pub struct Comparison {
    /// The summaries of plans a and b.
    pub summaries: Vec<SimulationSummary>,
    /// b − a.
    pub differences: SummaryDifference,
}

impl Comparison {
    /// Compares two summaries of the same layout.
    pub fn new(a: SimulationSummary, b: SimulationSummary) -> Comparison {
        let robots = a
            .robots
            .iter()
            .zip(&b.robots)
            .map(|(ra, rb)| RobotDifference {
                id: ra.id.clone(),
                completion_time: rb.completion_time - ra.completion_time,
                wait_time: rb.wait_time - ra.wait_time,
                welds: rb.welds as i64 - ra.welds as i64,
            })
            .collect();
        let better = match a.objective.total_cmp(&b.objective) {
            std::cmp::Ordering::Less => "a",
            std::cmp::Ordering::Greater => "b",
            std::cmp::Ordering::Equal => "tie",
        };
        let differences = SummaryDifference {
            makespan: b.makespan - a.makespan,
            deadlocks: i64::from(b.deadlocks) - i64::from(a.deadlocks),
            objective: b.objective - a.objective,
            total_wait: b.total_wait - a.total_wait,
            robots,
            better: better.to_string(),
        };
        Comparison { summaries: vec![a, b], differences }
    }
}

/// The answer of `/healthz` and `/readyz`.
#[derive(Debug, Clone, Serialize, Deserialize, ToSchema)]
pub struct Health {
    /// `ok` or `ready`.
    pub status: String,
}

/// Monte Carlo figures of one schedule: the plan re-simulated under
/// `samples` scenarios of perturbed motion durations.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, ToSchema)]
pub struct MonteCarlo {
    /// Scenarios simulated (the job's `final_samples`).
    pub samples: usize,
    /// Makespan without perturbation, s.
    pub nominal_makespan: f64,
    /// Mean makespan over the scenarios, s.
    pub mean_makespan: f64,
    /// 95th-percentile makespan (nearest rank), s.
    pub p95_makespan: f64,
    /// Mean over scenarios of the total wait minus the nominal total wait, s.
    pub mean_added_wait: f64,
    /// Share of scenarios with at least one deadlock.
    pub deadlock_probability: f64,
}

/// One point of a robust job's final Pareto front.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, ToSchema)]
pub struct ParetoPoint {
    /// The schedule's number: its position in the front sorted by makespan, from 0
    /// (`/v1/jobs/{id}/schedules/{schedule_id}`).
    pub schedule_id: u64,
    /// The same number.
    pub index: u64,
    /// Makespan, s.
    pub makespan: f64,
    /// Deadlocks.
    pub deadlocks: u32,
    /// J = makespan + λ · deadlocks.
    pub objective: f64,
    /// The robustness in the job's measure: `slack` in s (larger is more
    /// robust), or `monte_carlo`: p95 makespan + λ × deadlock probability
    /// over the search's scenarios (smaller is more robust).
    pub robustness: f64,
    /// Monte Carlo figures with `final_samples` scenarios. `null` only on a
    /// job cancelled during its final Monte Carlo phase, for the points it
    /// had not yet evaluated (points are evaluated in front order).
    pub monte_carlo: Option<MonteCarlo>,
}

/// `GET /v1/jobs/{id}/pareto`: the final front.
#[derive(Debug, Clone, Serialize, Deserialize, ToSchema)]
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
    pub robustness: RobustnessName,
    /// Index of the fastest deadlock-free schedule (the fastest, if none is).
    pub fastest: Option<u64>,
    /// Index of the knee point.
    pub knee: Option<u64>,
    /// Index of the most robust schedule.
    pub most_robust: Option<u64>,
}

/// `GET /v1/jobs/{id}/schedules/{n}`: one point of the final front with its plan.
#[derive(Debug, Clone, Serialize, Deserialize, ToSchema)]
pub struct Schedule {
    /// The point's figures.
    #[serde(flatten)]
    pub point: ParetoPoint,
    /// Its plan, `{"sequences": {"R1": ["W1", ...]}}`; `POST /v1/simulate` accepts it.
    #[schema(value_type = Object)]
    pub plan: Value,
}

/// A front point in a robust result, with its plan.
#[derive(Debug, Clone, Serialize, Deserialize, ToSchema)]
pub struct RobustPick {
    /// Its number in the front (`/v1/jobs/{id}/schedules/{schedule_id}`).
    pub schedule_id: u64,
    /// Makespan, s.
    pub makespan: f64,
    /// Deadlocks.
    pub deadlocks: u32,
    /// J.
    pub objective: f64,
    /// Robustness in the job's measure.
    pub robustness: f64,
    /// Monte Carlo figures with `final_samples` scenarios. `null` only on a
    /// job cancelled during its final Monte Carlo phase, for the points it
    /// had not yet evaluated (points are evaluated in front order).
    pub monte_carlo: Option<MonteCarlo>,
    /// Its plan.
    #[schema(value_type = Object)]
    pub plan: Value,
}

/// A front point in a robust result, without its plan.
#[derive(Debug, Clone, Serialize, Deserialize, ToSchema)]
pub struct RobustFrontPoint {
    /// Its number in the front.
    pub schedule_id: u64,
    /// Makespan, s.
    pub makespan: f64,
    /// Deadlocks.
    pub deadlocks: u32,
    /// J.
    pub objective: f64,
    /// Robustness in the job's measure.
    pub robustness: f64,
    /// Monte Carlo figures with `final_samples` scenarios. `null` only on a
    /// job cancelled during its final Monte Carlo phase, for the points it
    /// had not yet evaluated (points are evaluated in front order).
    pub monte_carlo: Option<MonteCarlo>,
}

/// A robust job's result: the same summary as `weldpath solve --objective robust` prints.
#[derive(Debug, Clone, Serialize, Deserialize, ToSchema)]
pub struct RobustJobResult {
    /// Always `robust`.
    pub mode: String,
    /// The robustness measure: `slack` or `monte_carlo`.
    pub robustness: RobustnessName,
    /// Points in the final front.
    pub front_size: u64,
    /// The front's hypervolume.
    pub hypervolume: f64,
    /// The hypervolume's reference point, (J, robustness loss).
    pub reference: [f64; 2],
    /// The fastest deadlock-free schedule (the fastest, if none is).
    pub fastest: Option<RobustPick>,
    /// The knee point of the front.
    pub knee: Option<RobustPick>,
    /// The most robust schedule.
    pub most_robust: Option<RobustPick>,
    /// The whole front, sorted by makespan, without plans (`/pareto` serves the same).
    pub front: Vec<RobustFrontPoint>,
    /// The baseline's figures.
    pub baseline: BaselineFigures,
    /// The makespan lower bound, s.
    pub lower_bound: f64,
    /// Generations completed.
    pub generations: u64,
    /// Simulations (a Monte Carlo scenario counts as one).
    pub evaluations: u64,
    /// Wall time, s.
    pub elapsed_s: f64,
    /// The seed.
    pub seed: u64,
    /// Why the run stopped: generations, time_limit, stagnation, target or cancelled.
    pub stop_reason: String,
    /// The fastest schedule's plan, so the result works as a plan file.
    #[schema(value_type = Object)]
    pub plan: Value,
}

/// `GET /v1/jobs/{id}/result`: a makespan job's result or a robust job's.
#[derive(Debug, Clone, Serialize, Deserialize, ToSchema)]
#[serde(untagged)]
pub enum AnyJobResult {
    /// `objective: makespan` (the default).
    Makespan(Box<JobResult>),
    /// `objective: robust`: has `mode: "robust"`.
    Robust(Box<RobustJobResult>),
}

//! The resumable generational engine both optimizers run on. It owns what
//! they share: the state between generations, heuristic seeding, breeding,
//! memetic local search, evaluation on a thread pool, de-duplication of
//! survivors, the stop rules and the observer. A [`Policy`] supplies the rest:
//! how an individual is evaluated and which individuals survive (ranked
//! elitism for makespan, NSGA-II with an archive for robust runs).
//!
//! Every random choice of generation `g` for offspring `i` draws from a stream
//! derived from (seed, g, i), and survivor selection draws from one master
//! generator that is part of the state. Offspring are computed independently
//! and collected in order, so a generation-bounded run gives the same result
//! whatever the number of threads, and a run resumed from its serialised
//! [`EngineState`] continues exactly as if it had never stopped.

use foldhash::fast::FixedState;
use rand::{RngExt, SeedableRng};
use serde::de::DeserializeOwned;
use serde::{Deserialize, Serialize};
use std::collections::HashSet;
use std::fmt::Debug;
use std::sync::atomic::{AtomicBool, Ordering};
use std::time::Instant;

use super::adaptive::{Operator, OperatorWeights, Success};
use super::bound::lower_bound;
use super::breeding::{LS_PASSES, breed, elites, initial_plans, rank_pick, restart_plans, stream};
use super::focus::{Focus, Moves};
use super::local_search::LocalSearch;
use super::operators::{GaRng, shared_welds};
use super::params::Parameters;
use super::proxy::Proxy;
use super::recordings::{self, Recordings};
use super::ruin::Ruin;
use crate::domain::checkpoint::{Checkpoint, CheckpointRef};
use crate::domain::layout::{Layout, WeldIndex};
use crate::domain::naive::naive_plan;
use crate::domain::plan::{Plan, PlanDocument};
use crate::domain::robust::report::FrontSchedule;
use crate::domain::simulator::{Outcome as Simulated, SimulationError, Simulator};

/// A stop flag that is never set, for work that cannot be interrupted.
pub(crate) static NEVER: AtomicBool = AtomicBool::new(false);

/// Where the baseline came from.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[cfg_attr(feature = "openapi", derive(utoipa::ToSchema))]
#[serde(rename_all = "snake_case")]
pub enum BaselineSource {
    /// The naive plan.
    Naive,
    /// The warm-start plan given by the user.
    WarmStart,
}

/// The plan every result is compared with.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[cfg_attr(feature = "openapi", derive(utoipa::ToSchema))]
pub struct Baseline {
    /// Where it came from.
    pub source: BaselineSource,
    /// Its J.
    #[serde(serialize_with = "crate::domain::finite::number")]
    pub objective: f64,
    /// Its makespan, s.
    #[serde(serialize_with = "crate::domain::finite::number")]
    pub makespan: f64,
    /// Its deadlocks.
    pub deadlocks: u32,
}

/// Why a run stopped.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[cfg_attr(feature = "openapi", derive(utoipa::ToSchema))]
#[serde(rename_all = "snake_case")]
pub enum StopReason {
    /// The generation limit was reached.
    Generations,
    /// The wall-time limit was reached.
    TimeLimit,
    /// The best had not improved for `stagnation_generations`.
    Stagnation,
    /// The target objective was reached.
    Target,
    /// The run was cancelled.
    Cancelled,
}

impl StopReason {
    /// The name used in JSON.
    pub fn as_str(self) -> &'static str {
        match self {
            StopReason::Generations => "generations",
            StopReason::TimeLimit => "time_limit",
            StopReason::Stagnation => "stagnation",
            StopReason::Target => "target",
            StopReason::Cancelled => "cancelled",
        }
    }
}

/// Why a run could not start or resume.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum SolverError {
    /// The warm-start plan or a checkpointed plan does not fit the layout.
    #[error("plan does not fit the layout: {0}")]
    InvalidPlan(String),
    /// The checkpoint was written by another state version or is inconsistent.
    #[error("cannot resume: {0}")]
    BadState(String),
    /// The simulator failed.
    #[error(transparent)]
    Simulation(#[from] SimulationError),
    /// The thread pool could not be built.
    #[error("cannot start {0} threads")]
    Threads(usize),
    /// The stop flag was set during a generation or the final phase; the
    /// unfinished work was discarded and the state is as before it.
    #[error("interrupted by a cancel or a shutdown")]
    Interrupted,
    /// A result figure is not a finite number.
    #[error("the result cannot be reported: {0}")]
    NonFinite(#[from] crate::domain::finite::NonFinite),
}

impl From<crate::domain::robust::monte_carlo::MonteCarloError> for SolverError {
    fn from(e: crate::domain::robust::monte_carlo::MonteCarloError) -> SolverError {
        use crate::domain::robust::monte_carlo::MonteCarloError;
        match e {
            MonteCarloError::Simulation(e) => SolverError::Simulation(e),
            MonteCarloError::Interrupted => SolverError::Interrupted,
        }
    }
}

/// Anything that carries one weld sequence per robot.
pub trait Genome {
    /// The sequences.
    fn sequences(&self) -> &[Vec<WeldIndex>];
}

/// What an engine's policy reads while evaluating, shared read-only by every thread.
pub struct Context<'a> {
    /// The layout.
    pub layout: &'a Layout,
    /// The interference-free proxy.
    pub proxy: &'a Proxy,
    /// The run's parameters.
    pub params: &'a Parameters,
    /// Set to interrupt the work.
    pub stop: &'a AtomicBool,
}

/// The population policy of an engine: how an individual is evaluated, what
/// state besides the population it keeps, and which individuals survive.
pub trait Policy: Sized {
    /// [`EngineState::version`] of this policy's state; bumped when its shape changes.
    const VERSION: u32;
    /// The name of the evaluation threads.
    const THREAD_NAME: &'static str;
    /// One evaluated individual.
    type Member: Genome + Clone + PartialEq + Debug + Send + Sync + Serialize + DeserializeOwned;
    /// The policy's own part of the state.
    type State: Clone + PartialEq + Debug + Send + Sync + Serialize + DeserializeOwned;
    /// The record of one generation.
    type Record;
    /// Per-thread working memory of evaluation.
    type Workspace<'a>;

    /// The working memory of one thread.
    fn workspace<'a>(ctx: &Context<'a>) -> Self::Workspace<'a>;
    /// Evaluates a plan; returns the individual and the simulations used.
    fn evaluate(
        ctx: &Context<'_>,
        ws: &mut Self::Workspace<'_>,
        plan: Plan,
    ) -> Result<(Self::Member, u64), SolverError>;
    /// Whether the population is ranked best first by J (ties in any order),
    /// so that a search stuck on a plateau may restart it, keeping its
    /// [`elites`] (see [`RESTART_AFTER`]).
    const RESTARTS: bool = false;
    /// Whether an individual is one plain simulation of its plan (see
    /// [`Policy::simulated`]): then the memetic strategy also breeds by the
    /// bottleneck search of [`Focus`], with adaptive operator selection.
    const FOCUSED: bool = false;
    /// The individual of `plan` simulated once with `outcome`, when
    /// [`Policy::FOCUSED`]; `None` otherwise.
    fn simulated(_plan: Plan, _outcome: &Simulated) -> Option<Self::Member> {
        None
    }
    /// The individual's J, the smaller the better, for operator scores.
    fn objective(member: &Self::Member) -> f64;
    /// Probability of local search on an offspring.
    fn local_search_rate(layout: &Layout) -> f64;
    /// What an offspring and its local-search improvement add to the pool.
    fn keep(original: Self::Member, improved: Self::Member, out: &mut Vec<Self::Member>);
    /// The policy state and the ordered population from the evaluated initial individuals.
    fn start(params: &Parameters, members: Vec<Self::Member>) -> (Self::State, Vec<Self::Member>);
    /// Takes in a generation's pool, parents first, offspring from `offspring`,
    /// before de-duplication (which keeps each plan's first occurrence).
    fn absorb(state: &mut Self::State, params: &Parameters, pool: &mut Vec<Self::Member>, offspring: usize);
    /// Chooses at most `n` survivors from the de-duplicated pool, in parent-selection order.
    fn select(
        state: &mut Self::State,
        params: &Parameters,
        unique: Vec<Self::Member>,
        n: usize,
        rng: &mut GaRng,
    ) -> Vec<Self::Member>;
    /// Takes in the new population; whether the search improved (else it stagnates).
    fn settle(state: &mut Self::State, population: &mut [Self::Member]) -> bool;
    /// The best objective so far, for the target rule.
    fn best_objective(state: &EngineState<Self>) -> f64;
    /// The record of the current generation.
    fn record(state: &EngineState<Self>) -> Self::Record;
    /// Individuals kept in the policy state, beyond the population (checked on resume).
    fn kept(state: &Self::State) -> Vec<&Self::Member>;
    /// The search's stop reason if it has already ended (the robust final phase).
    fn ended(_state: &Self::State) -> Option<StopReason> {
        None
    }
    /// The work after the search stopped for `reason`, if any (the robust
    /// final phase); [`SolverError::Interrupted`] when `stop` cut it short.
    fn finish(
        _engine: &mut Engine<'_, Self>,
        _reason: StopReason,
        _observer: &mut dyn Observer<Self>,
        _stop: &AtomicBool,
    ) -> Result<(), SolverError> {
        Ok(())
    }
    /// The typed result of a run stopped for `reason`, and what is stored with it.
    fn outcome(engine: &Engine<'_, Self>, reason: StopReason) -> Result<Outcome<Self::Result>, SolverError>;
    /// The result type.
    type Result: Serialize;
    /// The state as a tagged checkpoint.
    fn checkpoint(state: &EngineState<Self>) -> CheckpointRef<'_>;
    /// The state in a checkpoint, if it holds this policy's.
    fn from_checkpoint(checkpoint: Checkpoint) -> Option<EngineState<Self>>;
}

/// What a finished run hands over: its typed result, the best plan, and
/// (robust runs) every schedule of the final front.
#[derive(Debug, Clone, PartialEq)]
pub struct Outcome<R> {
    /// The result.
    pub result: R,
    /// The best plan, if there is one.
    pub best: Option<PlanDocument>,
    /// The final front's schedules, in front order.
    pub schedules: Vec<FrontSchedule>,
}

/// The complete, serialisable state of a run between generations.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(bound = "")]
pub struct EngineState<P: Policy> {
    /// [`Policy::VERSION`] of the writer.
    pub version: u32,
    /// The run's parameters, seed included.
    pub parameters: Parameters,
    /// Generations completed (0 after initialisation).
    pub generation: u64,
    /// The population, in parent-selection order (best first).
    pub population: Vec<P::Member>,
    /// The generator of survivor selection.
    pub rng: GaRng,
    /// Generations since the search last improved.
    pub stagnation: u64,
    /// Simulations so far (a Monte Carlo scenario counts as one).
    pub evaluations: u64,
    /// Wall time spent so far, s.
    pub elapsed_s: f64,
    /// The baseline plan's figures.
    pub baseline: Baseline,
    /// The makespan lower bound.
    pub lower_bound: f64,
    /// When the best first beat the baseline's J: (wall time, s; generation,
    /// 0 for the initial population). Kept in the state so a resumed run
    /// reports it as an uninterrupted one; absent until it happens.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub beat_baseline: Option<(f64, u64)>,
    /// The adaptive operator weights (unchanged unless the bottleneck search runs).
    #[serde(default)]
    pub operators: OperatorWeights,
    /// Of `evaluations`, the simulations resumed from a recorded run.
    #[serde(default)]
    pub incremental_evaluations: u64,
    /// Of `evaluations`, the runs given up once J was certain to exceed the
    /// current plan's (the bottleneck search's losing candidates).
    #[serde(default)]
    pub abandoned_evaluations: u64,
    /// Rounds of the bottleneck search whose candidate the proxy kept from
    /// the simulator (not in `evaluations`).
    #[serde(default)]
    pub screened_candidates: u64,
    /// Restarts of the population so far ([`RESTART_AFTER`]).
    #[serde(default)]
    pub restarts: u64,
    /// The policy's own state.
    #[serde(flatten)]
    pub policy: P::State,
}

/// Receives each generation's record and may look at the state, for
/// progress display and checkpoints.
pub trait Observer<P: Policy> {
    /// Called after every generation (and once for the initial population).
    fn on_generation(&mut self, record: &P::Record, state: &EngineState<P>);
    /// Called after each batch of the robust final phase.
    fn on_final_point(&mut self, _state: &EngineState<P>) {}
}

/// An observer that ignores everything.
pub struct NoObserver;

impl<P: Policy> Observer<P> for NoObserver {
    fn on_generation(&mut self, _: &P::Record, _: &EngineState<P>) {}
}

/// Where a run stands, for deciding whether it should stop.
struct Progress {
    generation: u64,
    elapsed_s: f64,
    stagnation: u64,
    best_objective: f64,
}

/// The first limit of `p` that `progress` has reached, or the cancellation,
/// in the order: cancelled, target, generations, time, stagnation.
fn limit_reached(p: &Parameters, progress: &Progress, cancel: &AtomicBool) -> Option<StopReason> {
    if cancel.load(Ordering::Relaxed) {
        Some(StopReason::Cancelled)
    } else if p.target_objective.is_some_and(|t| progress.best_objective <= t) {
        Some(StopReason::Target)
    } else if progress.generation >= p.generations {
        Some(StopReason::Generations)
    } else if p.time_limit_s.is_some_and(|t| progress.elapsed_s >= t) {
        Some(StopReason::TimeLimit)
    } else if progress.stagnation >= p.stagnation_generations {
        Some(StopReason::Stagnation)
    } else {
        None
    }
}

/// The shelf for a run's recorded runs: up to two per member of the
/// population. On trans-panel (seed 1, 100 generations, one thread) a start
/// plan had been an end plan among the last 100 ends for 80 % of the
/// searches, among the last 200 for 88 %, and never before for 12 %.
fn shelf_for(params: &Parameters, budget: usize) -> Recordings {
    Recordings::new(2 * params.population, budget)
}

/// A pool of `threads` named threads for fitness evaluation, or none for one thread.
fn thread_pool(threads: usize, name: &'static str) -> Result<Option<rayon::ThreadPool>, SolverError> {
    if threads <= 1 {
        return Ok(None);
    }
    rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .thread_name(move |i| format!("{name}-{i}"))
        .build()
        .map(Some)
        .map_err(|_| SolverError::Threads(threads))
}

/// Evaluates plans in order (in parallel when a pool exists); returns the
/// individuals and the simulations used.
fn evaluate_all<P: Policy>(
    ctx: &Context<'_>,
    pool: Option<&rayon::ThreadPool>,
    plans: Vec<Plan>,
) -> Result<(Vec<P::Member>, u64), SolverError> {
    use rayon::prelude::*;
    let out: Vec<(P::Member, u64)> = match pool {
        Some(pool) => pool.install(|| {
            plans
                .into_par_iter()
                .map_init(|| P::workspace(ctx), |ws, p| P::evaluate(ctx, ws, p))
                .collect::<Result<Vec<_>, _>>()
        })?,
        None => {
            let mut ws = P::workspace(ctx);
            plans.into_iter().map(|p| P::evaluate(ctx, &mut ws, p)).collect::<Result<_, _>>()?
        }
    };
    let used = out.iter().map(|(_, u)| u).sum();
    Ok((out.into_iter().map(|(m, _)| m).collect(), used))
}

/// Per-thread working memory: the policy's, a local search, and the
/// bottleneck search when it runs.
struct Workspace<'a, P: Policy> {
    policy: P::Workspace<'a>,
    ls: LocalSearch<'a>,
    focus: Option<Focus<'a>>,
}

/// What one offspring adds: individuals for the pool, the simulations
/// used (all, resumed ones and abandoned ones), the candidates the proxy
/// screened out, and its operator and success when the operator was chosen
/// adaptively.
struct Offspring<M> {
    members: Vec<M>,
    simulations: u64,
    incremental: u64,
    abandoned: u64,
    screened: u64,
    operator: Option<(Operator, Success)>,
}

/// Welds removed per round, and rounds, of the two ruin operators. On
/// C15R4 (60 robots, seed 1, one thread, 40 generations) a large operator of
/// (15, 4) ended at 3 710.3 s and (25, 3) at 3 674.1 s; 60 generations of
/// (40, 2) gave 3 702.8 s, a small one of (8, 6) 3 697.0 s.
const RUIN_SMALL: (usize, usize) = (5, 8);
const RUIN_LARGE: (usize, usize) = (25, 3);
/// Rounds of the tail-move operator, one swap or transfer each. Measured
/// with swaps only: on trans-panel (seeds 1
/// to 6, one thread, 10 s) 24 reached 3 300 s in every run, in 0.70–2.64 s,
/// 48 missed it in two and 128 in two; more rounds make more evaluations
/// (84 000–103 000/s with 48, 123 000–160 000/s with 128, against
/// 61 000–81 000/s) but fewer ruins.
const TAIL_ROUNDS: usize = 24;

/// Generations without improvement after which, and after every further
/// as many, the population restarts where the bottleneck search runs and
/// robots interfere: all but its [`elites`] are replaced by fresh
/// initial plans ([`restart_plans`]), and breeding goes on from them. A plateau
/// there is a plan whose welds sit on the wrong robots, which the bottleneck
/// search cannot move off. The default trans-panel `solve` (30 s, stagnation
/// limit 200, seeds 1–48) ends at the best plan in 46 of 48 seeds with these
/// restarts and in 32 without; a prototype that restarted after 100, 60, 40
/// or 25 stagnant generations did in 36, 41, 44 and 41.
pub const RESTART_AFTER: u64 = 40;

/// A run of a policy on one layout.
pub struct Engine<'l, P: Policy> {
    pub(crate) layout: &'l Layout,
    pub(crate) proxy: Proxy,
    shared: Vec<WeldIndex>,
    pub(crate) state: EngineState<P>,
    pub(crate) pool: Option<rayon::ThreadPool>,
    /// The nearest-weld lists, when the bottleneck search runs.
    ruin: Option<Ruin>,
    /// The bottleneck searches' recorded runs of the plans they ended at.
    recordings: Recordings,
    started: Instant,
    elapsed_before: f64,
    ls_rate: f64,
}

impl<'l, P: Policy> Engine<'l, P> {
    /// Starts a run: evaluates the baseline and builds the initial population.
    pub fn new(layout: &'l Layout, params: Parameters, warm_start: Option<Plan>) -> Result<Self, SolverError> {
        Self::seeded(layout, params, warm_start, Vec::new())
    }

    /// Starts a run whose initial population holds `extra` plans right after
    /// the warm start (which alone is the baseline), as far as the population
    /// size allows.
    pub fn seeded(
        layout: &'l Layout,
        params: Parameters,
        warm_start: Option<Plan>,
        extra: Vec<Plan>,
    ) -> Result<Self, SolverError> {
        let started = Instant::now();
        for p in warm_start.iter().chain(&extra) {
            p.validate(layout).map_err(|e| SolverError::InvalidPlan(e.to_string()))?;
        }
        let proxy = Proxy::new(layout);
        let mut master = GaRng::seed_from_u64(params.seed);
        let (source, base_plan) = match &warm_start {
            Some(p) => (BaselineSource::WarmStart, p.clone()),
            None => (BaselineSource::Naive, naive_plan(layout)),
        };
        let given: Vec<Plan> = warm_start.into_iter().chain(extra).collect();
        let plans = initial_plans(layout, &proxy, &params, given, &mut master);
        let base = Simulator::new(layout, params.lambda).evaluate(&base_plan)?;
        let lower_bound = lower_bound(layout, &proxy);
        let pool = thread_pool(params.threads, P::THREAD_NAME)?;
        let ctx = Context { layout, proxy: &proxy, params: &params, stop: &NEVER };
        let (members, used) = evaluate_all::<P>(&ctx, pool.as_ref(), plans)?;
        let (policy, population) = P::start(&params, members);
        let mut engine = Engine {
            layout,
            ruin: Self::focused(&params).then(|| Ruin::new(layout)),
            recordings: shelf_for(&params, recordings::BUDGET_BYTES),
            shared: shared_welds(layout),
            ls_rate: P::local_search_rate(layout),
            proxy,
            pool,
            started,
            elapsed_before: 0.0,
            state: EngineState {
                version: P::VERSION,
                parameters: params,
                generation: 0,
                population,
                rng: master,
                stagnation: 0,
                evaluations: 1 + used,
                elapsed_s: 0.0,
                baseline: Baseline {
                    source,
                    objective: base.objective,
                    makespan: base.makespan,
                    deadlocks: base.deadlocks,
                },
                lower_bound,
                beat_baseline: None,
                operators: OperatorWeights::default(),
                incremental_evaluations: 0,
                abandoned_evaluations: 0,
                screened_candidates: 0,
                restarts: 0,
                policy,
            },
        };
        engine.state.elapsed_s = engine.elapsed();
        engine.note_beat();
        Ok(engine)
    }

    /// Resumes a run from its serialised state.
    pub fn resume(layout: &'l Layout, mut state: EngineState<P>) -> Result<Self, SolverError> {
        // A policy that never runs the operators keeps their start weights,
        // so its states from before the tail swaps resume exactly with the
        // tail moves' start weight added.
        if !P::FOCUSED {
            state.operators.upgrade();
        }
        if state.version != P::VERSION {
            return Err(SolverError::BadState(format!("state version {} is not {}", state.version, P::VERSION)));
        }
        if state.population.len() != state.parameters.population {
            return Err(SolverError::BadState("population size does not match the parameters".into()));
        }
        if !state.operators.is_valid() {
            return Err(SolverError::BadState("the operator weights do not fit this version".into()));
        }
        for m in state.population.iter().chain(P::kept(&state.policy)) {
            Plan { sequences: m.sequences().to_vec() }
                .validate(layout)
                .map_err(|e| SolverError::InvalidPlan(e.to_string()))?;
        }
        Ok(Engine {
            layout,
            ruin: Self::focused(&state.parameters).then(|| Ruin::new(layout)),
            recordings: shelf_for(&state.parameters, recordings::BUDGET_BYTES),
            proxy: Proxy::new(layout),
            shared: shared_welds(layout),
            pool: thread_pool(state.parameters.threads, P::THREAD_NAME)?,
            started: Instant::now(),
            elapsed_before: state.elapsed_s,
            ls_rate: P::local_search_rate(layout),
            state,
        })
    }

    /// Bounds the shelf of recorded runs that the bottleneck searches keep
    /// ([`recordings`]) to `bytes` ([`recordings::BUDGET_BYTES`] unless set);
    /// 0 keeps none. The shelf changes neither the search nor its counts,
    /// only its speed and its memory; call this before the run goes on, as
    /// it empties the shelf.
    pub fn limit_recordings(&mut self, bytes: usize) {
        self.recordings = shelf_for(&self.state.parameters, bytes);
    }

    /// How many bottleneck searches found their start plan's recording on the shelf.
    pub fn recording_hits(&self) -> u64 {
        self.recordings.hits()
    }

    /// Whether a run with `params` breeds by the bottleneck search too.
    fn focused(params: &Parameters) -> bool {
        P::FOCUSED && params.memetic()
    }

    /// Whether the roulette may pick `operator` on this layout. Tail moves
    /// are left out where robots do not interfere: there a swap changes only
    /// an order that the proxy times exactly and the proxy local search
    /// already improves, and on `rand200` (no interference, 30 s, one thread)
    /// the swaps, before the transfers, gave 2 605.6 and 2 568.3 (seeds 1
    /// and 2) against 2 584.3 and 2 592.1 without. So the search on such a
    /// layout is the one before them.
    fn allowed(&self, operator: Operator) -> bool {
        operator != Operator::TailMoves || self.layout.interference.enabled
    }

    /// Whether the next generation starts with a restart of the population:
    /// the last [`RESTART_AFTER`] generations, or a multiple, did not improve.
    fn restart_due(&self) -> bool {
        P::RESTARTS
            && self.ruin.is_some()
            && self.layout.interference.enabled
            && self.state.stagnation > 0
            && self.state.stagnation.is_multiple_of(RESTART_AFTER)
    }

    /// The population restarted for generation `g`: its [`elites`],
    /// then fresh plans up to its size, evaluated; and the simulations used.
    /// The state does not change.
    fn restarted(&self, ctx: &Context<'_>, g: u64) -> Result<(Vec<P::Member>, u64), SolverError> {
        let n = self.state.population.len();
        let keep = elites(n);
        let plans = restart_plans(self.layout, &self.proxy, &self.state.parameters, g, n - keep);
        let (fresh, used) = evaluate_all::<P>(ctx, self.pool.as_ref(), plans)?;
        let mut population: Vec<P::Member> = self.state.population[..keep].to_vec();
        population.extend(fresh);
        // Best first for parent selection; stable, so ties keep their order.
        population.sort_by(|a, b| P::objective(a).total_cmp(&P::objective(b)));
        Ok((population, used))
    }

    /// The current state, for checkpoints.
    pub fn state(&self) -> &EngineState<P> {
        &self.state
    }

    /// Wall time since the run first started, s.
    pub fn elapsed(&self) -> f64 {
        self.elapsed_before + self.started.elapsed().as_secs_f64()
    }

    fn context<'s>(&'s self, stop: &'s AtomicBool) -> Context<'s> {
        Context { layout: self.layout, proxy: &self.proxy, params: &self.state.parameters, stop }
    }

    /// Offspring `i` of generation `g` from `population` (ranked best
    /// first): bred, and improved by local search when it gets one, or (the
    /// bottleneck search running) made by the operator the weights pick.
    fn offspring(
        &self,
        ctx: &Context<'_>,
        ws: &mut Workspace<'_, P>,
        population: &[P::Member],
        g: u64,
        i: u64,
    ) -> Result<Offspring<P::Member>, SolverError> {
        if ctx.stop.load(Ordering::Relaxed) {
            return Err(SolverError::Interrupted);
        }
        let mut rng = stream(self.state.parameters.seed, g, i);
        let best = P::objective(&population[0]);
        let success = |parent: f64, child: f64| {
            if child < best - 1e-9 * best.abs().max(1.0) {
                Success::BeatBest
            } else if child < parent - 1e-9 * parent.abs().max(1.0) {
                Success::BeatParent
            } else {
                Success::None
            }
        };
        let operator = match (&self.ruin, &mut ws.focus) {
            (Some(_), Some(_)) => Some(self.state.operators.pick(|o| self.allowed(o), &mut rng)),
            _ => None,
        };
        let search = match operator {
            Some(Operator::RuinSmall) => Some((Moves::Ruin(RUIN_SMALL.0), RUIN_SMALL.1)),
            Some(Operator::RuinLarge) => Some((Moves::Ruin(RUIN_LARGE.0), RUIN_LARGE.1)),
            Some(Operator::TailMoves) => Some((Moves::TailMoves, TAIL_ROUNDS)),
            _ => None,
        };
        if let (Some((moves, rounds)), Some(focus)) = (search, ws.focus.as_mut()) {
            let parent = &population[rank_pick(population.len(), &mut rng)];
            let plan = Plan { sequences: parent.sequences().to_vec() };
            let found = focus.improve(plan, moves, rounds, &mut rng)?;
            let s = found.simulations;
            let objective = found.outcome.objective;
            let (member, extra) = match P::simulated(found.plan.clone(), &found.outcome) {
                Some(m) => (m, 0),
                None => P::evaluate(ctx, &mut ws.policy, found.plan)?,
            };
            return Ok(Offspring {
                members: vec![member],
                simulations: s.full + s.incremental + extra,
                incremental: s.incremental,
                abandoned: s.abandoned,
                screened: s.screened,
                operator: operator.map(|o| (o, success(found.start_objective, objective))),
            });
        }
        let (child, first) = breed(self.layout, &self.proxy, &self.shared, population, &mut rng);
        let improve = self.state.parameters.memetic() && rng.random_bool(self.ls_rate);
        let mut improved = improve.then(|| child.clone());
        let (member, mut used) = P::evaluate(ctx, &mut ws.policy, child)?;
        let mut members = Vec::with_capacity(2);
        if let Some(mut p) = improved.take()
            && ws.ls.improve(&mut p, LS_PASSES)
        {
            let (second, more) = P::evaluate(ctx, &mut ws.policy, p)?;
            used += more;
            P::keep(member, second, &mut members);
        } else {
            members.push(member);
        }
        let outcome = members.iter().map(P::objective).fold(f64::INFINITY, f64::min);
        Ok(Offspring {
            members,
            simulations: used,
            incremental: 0,
            abandoned: 0,
            screened: 0,
            operator: operator.map(|o| (o, success(P::objective(&population[first]), outcome))),
        })
    }

    /// The record of the current generation.
    pub fn record(&self) -> P::Record {
        P::record(&self.state)
    }

    /// Runs one generation and returns its record.
    pub fn step(&mut self) -> Result<P::Record, SolverError> {
        self.step_until(&NEVER)
    }

    /// Runs one generation, unless `stop` is set before it ends: then the
    /// generation is discarded, the state stays as it was, and the answer is
    /// [`SolverError::Interrupted`].
    pub fn step_until(&mut self, stop: &AtomicBool) -> Result<P::Record, SolverError> {
        use rayon::prelude::*;
        let g = self.state.generation + 1;
        let n = self.state.parameters.population;
        let (restart, children) = {
            let ctx = self.context(stop);
            let restart = if self.restart_due() { Some(self.restarted(&ctx, g)?) } else { None };
            let parents = restart.as_ref().map_or(self.state.population.as_slice(), |(p, _)| p.as_slice());
            let lambda = self.state.parameters.lambda;
            let workspace = || Workspace {
                policy: P::workspace(&ctx),
                ls: LocalSearch::new(self.layout, &self.proxy),
                focus: self
                    .ruin
                    .as_ref()
                    .map(|ruin| Focus::new(self.layout, &self.proxy, ruin, &self.recordings, lambda)),
            };
            let children: Vec<Offspring<P::Member>> = match &self.pool {
                Some(pool) => pool.install(|| {
                    (0..n as u64)
                        .into_par_iter()
                        .map_init(workspace, |ws, i| self.offspring(&ctx, ws, parents, g, i))
                        .collect::<Result<_, _>>()
                })?,
                None => {
                    let mut ws = workspace();
                    (0..n as u64).map(|i| self.offspring(&ctx, &mut ws, parents, g, i)).collect::<Result<_, _>>()?
                }
            };
            (restart, children)
        };
        if let Some((population, used)) = restart {
            self.state.population = population;
            self.state.evaluations += used;
            self.state.restarts += 1;
        }
        let params = self.state.parameters.clone();
        let mut pool: Vec<P::Member> = std::mem::take(&mut self.state.population);
        let offspring = pool.len();
        let mut outcomes = Vec::new();
        for child in children {
            self.state.evaluations += child.simulations;
            self.state.incremental_evaluations += child.incremental;
            self.state.abandoned_evaluations += child.abandoned;
            self.state.screened_candidates += child.screened;
            outcomes.extend(child.operator);
            pool.extend(child.members);
        }
        self.state.operators.update(outcomes);
        P::absorb(&mut self.state.policy, &params, &mut pool, offspring);
        // The first of each plan is unique, the others duplicates.
        let first: Vec<bool> = {
            let mut seen: HashSet<&[Vec<WeldIndex>], FixedState> =
                HashSet::with_capacity_and_hasher(pool.len(), FixedState::default());
            pool.iter().map(|m| seen.insert(m.sequences())).collect()
        };
        let (mut unique, mut duplicates): (Vec<P::Member>, Vec<P::Member>) = (Vec::new(), Vec::new());
        for (m, first) in pool.into_iter().zip(first) {
            if first { unique.push(m) } else { duplicates.push(m) }
        }
        let mut next = P::select(&mut self.state.policy, &params, unique, n, &mut self.state.rng);
        let mut fill = duplicates.into_iter();
        while next.len() < n {
            match fill.next() {
                Some(m) => next.push(m),
                None => next.push(next[0].clone()),
            }
        }
        if P::settle(&mut self.state.policy, &mut next) {
            self.state.stagnation = 0;
        } else {
            self.state.stagnation += 1;
        }
        self.state.population = next;
        self.state.generation = g;
        self.state.elapsed_s = self.elapsed();
        self.note_beat();
        Ok(self.record())
    }

    /// Notes the first generation whose best beats the baseline's J.
    fn note_beat(&mut self) {
        let s = &self.state;
        if s.beat_baseline.is_none() && P::best_objective(s) < s.baseline.objective - 1e-9 {
            self.state.beat_baseline = Some((s.elapsed_s, s.generation));
        }
    }

    /// Why the run should stop now, if it should.
    pub fn stop_reason(&self, cancel: &AtomicBool) -> Option<StopReason> {
        let progress = Progress {
            generation: self.state.generation,
            elapsed_s: self.elapsed(),
            stagnation: self.state.stagnation,
            best_objective: P::best_objective(&self.state),
        };
        limit_reached(&self.state.parameters, &progress, cancel)
    }

    /// Runs the search until a limit is reached or `cancel` is set, reporting
    /// every generation to `observer` (the initial population too on a fresh
    /// run); a generation under way when `cancel` is set is discarded. A run
    /// whose search had already ended answers at once with its stop reason.
    pub fn run(&mut self, observer: &mut dyn Observer<P>, cancel: &AtomicBool) -> Result<StopReason, SolverError> {
        if let Some(reason) = P::ended(&self.state.policy) {
            return Ok(reason);
        }
        if self.state.generation == 0 {
            observer.on_generation(&self.record(), &self.state);
        }
        loop {
            if let Some(reason) = self.stop_reason(cancel) {
                return Ok(reason);
            }
            match self.step_until(cancel) {
                Ok(record) => observer.on_generation(&record, &self.state),
                Err(SolverError::Interrupted) => return Ok(StopReason::Cancelled),
                Err(e) => return Err(e),
            }
        }
    }

    /// Runs the search, then the work after it (the robust final phase),
    /// until both end or `cancel` is set; returns why the run stopped.
    pub fn run_to_end(
        &mut self,
        observer: &mut dyn Observer<P>,
        cancel: &AtomicBool,
    ) -> Result<StopReason, SolverError> {
        let reason = self.run(observer, cancel)?;
        if reason == StopReason::Cancelled {
            return Ok(reason);
        }
        match P::finish(self, reason, observer, cancel) {
            Ok(()) => Ok(reason),
            Err(SolverError::Interrupted) => Ok(StopReason::Cancelled),
            Err(e) => Err(e),
        }
    }

    /// The typed result of the run stopped for `reason`, with what is stored beside it.
    pub fn outcome(&self, reason: StopReason) -> Result<Outcome<P::Result>, SolverError> {
        P::outcome(self, reason)
    }

    /// The current state as a tagged checkpoint.
    pub fn checkpoint(&self) -> CheckpointRef<'_> {
        P::checkpoint(&self.state)
    }

    /// Resumes from a checkpoint: `None` when it holds another policy's state.
    pub fn from_checkpoint(layout: &'l Layout, checkpoint: Checkpoint) -> Option<Result<Self, SolverError>> {
        P::from_checkpoint(checkpoint).map(|state| Self::resume(layout, state))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::domain::examples::example;
    use crate::domain::optimizer::operators::random_plan;
    use crate::domain::optimizer::params::ParameterRequest;
    use crate::domain::optimizer::solver::{Solver, SolverState};
    use crate::domain::robust::solver::RobustSolver;

    fn params(population: usize, generations: u64) -> Parameters {
        let request = ParameterRequest {
            population: Some(population),
            generations: Some(generations),
            seed: Some(3),
            threads: Some(1),
            ..Default::default()
        };
        request.resolve(0, 1).unwrap()
    }

    #[test]
    fn extra_plans_join_the_initial_population_after_the_warm_start() {
        let (layout, warm) = example("trans-panel.json", "trans-panel.plan.json");
        let extra = random_plan(&layout, &mut GaRng::seed_from_u64(9));
        assert_ne!(extra, warm);
        let s = Solver::seeded(&layout, params(8, 1), Some(warm.clone()), vec![extra.clone()]).unwrap();
        // The warm start alone is the baseline; both plans are individuals.
        assert_eq!(s.state().baseline.source, BaselineSource::WarmStart);
        let plans: Vec<&Vec<Vec<WeldIndex>>> = s.state().population.iter().map(|m| &m.sequences).collect();
        assert!(plans.contains(&&warm.sequences));
        assert!(plans.contains(&&extra.sequences));
        // A plan that does not fit the layout is refused, like a bad warm start.
        let bad = Plan::empty(layout.robots.len());
        let err = RobustSolver::seeded(&layout, params(8, 1), None, vec![bad]).err().unwrap();
        assert!(matches!(err, SolverError::InvalidPlan(_)), "{err}");
    }

    #[test]
    fn a_run_without_room_for_recordings_finds_none_and_searches_the_same() {
        let (layout, _) = example("trans-panel.json", "trans-panel.plan.json");
        let run = |budget: Option<usize>| {
            let mut s = Solver::new(&layout, params(8, 12), None).unwrap();
            if let Some(bytes) = budget {
                s.limit_recordings(bytes);
            }
            for _ in 0..12 {
                s.step().unwrap();
            }
            // All but the wall clock.
            let mut state = s.state().clone();
            state.elapsed_s = 0.0;
            state.beat_baseline = state.beat_baseline.map(|(_, g)| (0.0, g));
            (s.recording_hits(), state)
        };
        let (hits, state) = run(None);
        assert!(hits > 0, "no search found its start plan's recording on the default shelf");
        // One recording is a quarter of a megabyte here: 1 kB holds none.
        let (none, bounded) = run(Some(1024));
        assert_eq!(none, 0, "a shelf of 1 kB handed out a recording");
        assert_eq!(bounded, state);
        assert_eq!(run(Some(0)).0, 0);
    }

    #[test]
    fn the_state_keeps_its_checkpointed_shape() {
        // The policy's fields sit beside the shared ones, as before the engine
        // was shared. Version 2 added the tail-swap operator's weight, 3 its
        // transfers, 4 the restarts of the population.
        let (layout, _) = example("tiny-wait.json", "tiny-wait.plan.json");
        let s = Solver::new(&layout, params(6, 2), None).unwrap();
        let v = serde_json::to_value(s.state()).unwrap();
        for key in ["version", "parameters", "generation", "population", "rng", "best", "stagnation", "lower_bound"] {
            assert!(v.get(key).is_some(), "{key} missing from {v}");
        }
        assert_eq!(v["version"], 4);
        assert_eq!(v["operators"]["weights"].as_array().map(Vec::len), Some(4));
        let back: SolverState = serde_json::from_value(v).unwrap();
        assert_eq!(&back, s.state());
        // A state whose population does not match its parameters is refused.
        let mut short = back.clone();
        short.population.pop();
        assert!(matches!(Solver::resume(&layout, short), Err(SolverError::BadState(_))));
    }

    #[test]
    fn the_first_beat_of_the_baseline_is_kept_across_a_resume() {
        let (layout, warm) = example("trans-panel.json", "trans-panel.plan.json");
        let mut s = Solver::new(&layout, params(8, 40), Some(warm)).unwrap();
        while s.state().beat_baseline.is_none() && s.state().generation < 40 {
            s.step().unwrap();
        }
        let (at, g) = s.state().beat_baseline.expect("the search beats the warm start");
        assert!(s.state().policy.best.objective < s.state().baseline.objective);
        assert!(g <= s.state().generation && at <= s.state().elapsed_s);
        let back: SolverState = serde_json::from_str(&serde_json::to_string(s.state()).unwrap()).unwrap();
        let mut resumed = Solver::resume(&layout, back).unwrap();
        resumed.step().unwrap();
        assert_eq!(resumed.state().beat_baseline, Some((at, g)));
        // A state written before the field existed resumes without a beat.
        let mut v = serde_json::to_value(s.state()).unwrap();
        v.as_object_mut().unwrap().remove("beat_baseline");
        let old: SolverState = serde_json::from_value(v).unwrap();
        assert_eq!(old.beat_baseline, None);
    }

    #[test]
    fn the_operator_weights_adapt_and_resume_exactly() {
        let (layout, _) = example("trans-panel.json", "trans-panel.plan.json");
        let mut s = Solver::new(&layout, params(12, 8), None).unwrap();
        assert!(s.ruin.is_some());
        for _ in 0..4 {
            s.step().unwrap();
        }
        assert_ne!(s.state().operators, OperatorWeights::default(), "four generations left every weight at its start");
        assert!(s.state().incremental_evaluations > 0 && s.state().incremental_evaluations < s.state().evaluations);
        assert!(s.state().abandoned_evaluations > 0 && s.state().abandoned_evaluations < s.state().evaluations);
        assert!(s.state().screened_candidates > 0);
        let back: SolverState = serde_json::from_str(&serde_json::to_string(s.state()).unwrap()).unwrap();
        assert_eq!(&back, s.state());
        let mut resumed = Solver::resume(&layout, back).unwrap();
        for _ in 0..3 {
            s.step().unwrap();
            resumed.step().unwrap();
        }
        assert_eq!(resumed.state().operators, s.state().operators);
        assert_eq!(resumed.state().population, s.state().population);
        assert_eq!(resumed.state().evaluations, s.state().evaluations);
        assert_eq!(resumed.state().abandoned_evaluations, s.state().abandoned_evaluations);
        assert_eq!(resumed.state().screened_candidates, s.state().screened_candidates);
        // The result reports both kinds of simulation, the abandoned runs and
        // the screened candidates, as the state counts them.
        let result = resumed.result(StopReason::Generations).unwrap();
        assert_eq!(result.evaluations, s.state().evaluations);
        assert_eq!(result.incremental_evaluations, s.state().incremental_evaluations);
        assert_eq!(result.abandoned_evaluations, s.state().abandoned_evaluations);
        assert_eq!(result.screened_candidates, s.state().screened_candidates);
        assert!(result.incremental_evaluations > 0 && result.incremental_evaluations < result.evaluations);
        // Weights that do not fit this version are refused on resume.
        let mut bad = s.state().clone();
        bad.operators.weights.pop();
        assert!(matches!(Solver::resume(&layout, bad), Err(SolverError::BadState(_))));
        // The paper's GA and the robust policy never run the bottleneck search.
        let mut paper = params(12, 8);
        paper.strategy = crate::domain::optimizer::params::Strategy::Paper;
        let mut p = Solver::new(&layout, paper, None).unwrap();
        assert!(p.ruin.is_none());
        p.step().unwrap();
        assert_eq!(p.state().operators, OperatorWeights::default());
        assert_eq!(p.state().incremental_evaluations, 0);
        assert_eq!((p.state().abandoned_evaluations, p.state().screened_candidates), (0, 0));
        assert!(RobustSolver::new(&layout, params(8, 1), None).unwrap().ruin.is_none());
    }

    /// Without interference the roulette never picks tail moves, so their
    /// weight keeps its start; with it, four generations move it.
    #[test]
    fn tail_moves_run_only_where_robots_interfere() {
        let (layout, _) = example("trans-panel.json", "trans-panel.plan.json");
        let mut doc = layout.document().clone();
        doc["interference"]["enabled"] = false.into();
        let free = Layout::from_value(&doc).unwrap();
        let tail = Operator::ALL.iter().position(|&o| o == Operator::TailMoves).unwrap();
        let weight = |l: &Layout| {
            let mut s = Solver::new(l, params(12, 8), None).unwrap();
            for _ in 0..4 {
                s.step().unwrap();
            }
            s.state().operators.weights[tail]
        };
        let start = OperatorWeights::default().weights[tail];
        assert_ne!(weight(&layout), start);
        assert_eq!(weight(&free), start);
    }

    /// A restart keeps the population's best, replaces the rest by fresh
    /// plans, counts their simulations, and runs only when due and where
    /// robots interfere.
    #[test]
    fn a_restart_keeps_the_best_and_replaces_the_rest() {
        let (layout, _) = example("trans-panel.json", "trans-panel.plan.json");
        let n = 24;
        let mut s = Solver::new(&layout, params(n, 10), None).unwrap();
        for _ in 0..3 {
            s.step().unwrap();
        }
        let before = s.state().clone();
        assert!(!s.restart_due(), "a restart was due after three generations");
        s.state.stagnation = RESTART_AFTER;
        assert!(s.restart_due());
        let (restarted, used) = s.restarted(&s.context(&NEVER), 4).unwrap();
        assert_eq!(s.state(), &{
            let mut b = before.clone();
            b.stagnation = RESTART_AFTER;
            b
        });
        assert_eq!(restarted.len(), n);
        let keep = elites(n);
        assert_eq!(keep, 2);
        assert_eq!(used, (n - keep) as u64);
        for m in &before.population[..keep] {
            assert!(restarted.contains(m), "a restart lost one of the best: {}", m.objective);
        }
        let fresh = restarted.iter().filter(|m| !before.population.contains(m)).count();
        // The unjittered seeds may come back; the jittered and random plans are new.
        assert!(fresh >= (n - keep) / 2, "only {fresh} of {} restarted members are new", n - keep);
        assert!(restarted.windows(2).all(|w| w[0].objective <= w[1].objective), "not ranked best first");
        // The fresh plans depend on the generation.
        let (other, _) = s.restarted(&s.context(&NEVER), 5).unwrap();
        assert_ne!(other, restarted);
        // A due restart happens once in the next generation, which breeds
        // from the restarted population: it ends as a run whose population
        // had been the restarted one and was not due, with the restart's
        // simulations counted on top.
        let mut twin = before.clone();
        twin.population = restarted.clone();
        twin.stagnation = RESTART_AFTER - 1;
        let mut twin = Solver::resume(&layout, twin).unwrap();
        assert!(!twin.restart_due());
        twin.step().unwrap();
        s.step().unwrap();
        assert_eq!((s.state().restarts, twin.state().restarts), (1, 0));
        assert_eq!(s.state().population, twin.state().population);
        assert_eq!(s.state().evaluations, twin.state().evaluations + used);
        assert!(s.state().population.contains(&before.population[0]) || s.state().stagnation == 0);
        // Not one generation early, nor where robots never interfere, nor in
        // the robust policy.
        s.state.stagnation = RESTART_AFTER - 1;
        assert!(!s.restart_due());
        let mut doc = layout.document().clone();
        doc["interference"]["enabled"] = false.into();
        let free = Layout::from_value(&doc).unwrap();
        let mut f = Solver::new(&free, params(n, 10), None).unwrap();
        f.state.stagnation = RESTART_AFTER;
        assert!(!f.restart_due());
        let mut r = RobustSolver::new(&layout, params(8, 1), None).unwrap();
        r.state.stagnation = RESTART_AFTER;
        assert!(!r.restart_due());
    }

    /// A stop flag set while a restart is due leaves the state as it was.
    #[test]
    fn a_stopped_generation_discards_its_restart() {
        let (layout, _) = example("trans-panel.json", "trans-panel.plan.json");
        let mut s = Solver::new(&layout, params(16, 5), None).unwrap();
        s.state.stagnation = RESTART_AFTER;
        let before = s.state().clone();
        assert_eq!(s.step_until(&AtomicBool::new(true)).unwrap_err(), SolverError::Interrupted);
        assert_eq!(s.state(), &before);
        s.step().unwrap();
        assert_eq!(s.state().restarts, 1);
    }

    #[test]
    fn a_set_stop_flag_discards_the_generation_of_either_policy() {
        let (layout, _) = example("tiny-wait.json", "tiny-wait.plan.json");
        let mut s = Solver::new(&layout, params(6, 5), None).unwrap();
        let before = s.state().clone();
        assert_eq!(s.step_until(&AtomicBool::new(true)).unwrap_err(), SolverError::Interrupted);
        assert_eq!(s.state(), &before);
        assert_eq!(s.run(&mut NoObserver, &AtomicBool::new(true)).unwrap(), StopReason::Cancelled);
        assert_eq!(s.step().unwrap().generation, 1);
    }
}

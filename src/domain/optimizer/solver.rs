//! The genetic algorithm: ranking, rank-based selection, order crossover,
//! mutation and elitism, as in the paper; plus heuristic seeding, memetic
//! local search and parallel evaluation.
//!
//! Every random choice of generation `g` for offspring `i` draws from a stream
//! derived from (seed, g, i), and survivor selection draws from one master
//! generator that is part of the state. Offspring are computed independently
//! and collected in order, so a generation-bounded run gives the same result
//! whatever the number of threads, and a run resumed from its serialised
//! [`SolverState`] continues exactly as if it had never stopped.

use rand::{RngExt, SeedableRng};
use serde::{Deserialize, Serialize};
use std::collections::HashSet;
use std::sync::atomic::{AtomicBool, Ordering};
use std::time::Instant;

use super::bound::{gap, lower_bound};
use super::local_search::LocalSearch;
use super::operators::{GaRng, mutate, order_crossover, random_plan, shared_welds};
use super::params::{Parameters, Strategy};
use super::proxy::Proxy;
pub use super::report::{RobotResult, SolveResult};
use super::seeding::{greedy_balance, regret_insertion};
use crate::domain::geometry::distance;
use crate::domain::layout::{Layout, WeldIndex};
use crate::domain::motion::{MotionKind, build_motions};
use crate::domain::naive::naive_plan;
use crate::domain::plan::Plan;
use crate::domain::simulator::{Outcome, SimulationError, Simulator};

/// Version of the serialised state; bumped when its meaning changes.
pub const STATE_VERSION: u32 = 1;
/// Probability that an offspring comes from crossover rather than a copy.
const CROSSOVER_RATE: f64 = 0.9;
/// Probability of a mutation after crossover (a copy is always mutated).
const MUTATION_RATE: f64 = 0.4;
/// Selection pressure of linear ranking, in (1, 2].
const RANK_PRESSURE: f64 = 1.8;
/// Local-search passes per offspring.
pub(crate) const LS_PASSES: usize = 25;
/// Share of the initial population made of jittered heuristic seeds.
const SEED_SHARE: f64 = 0.25;

/// One evaluated individual.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Member {
    /// Each robot's weld sequence, by weld index.
    pub sequences: Vec<Vec<WeldIndex>>,
    /// J from the simulator.
    pub objective: f64,
    /// Makespan from the simulator.
    pub makespan: f64,
    /// Deadlocks from the simulator.
    pub deadlocks: u32,
}

impl Member {
    /// The individual as a plan.
    pub fn plan(&self) -> Plan {
        Plan { sequences: self.sequences.clone() }
    }
}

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

/// The complete, serialisable state of a run between generations.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct SolverState {
    /// [`STATE_VERSION`] of the writer.
    pub version: u32,
    /// The run's parameters, seed included.
    pub parameters: Parameters,
    /// Generations completed (0 after initialisation).
    pub generation: u64,
    /// The population, best first.
    pub population: Vec<Member>,
    /// The generator of survivor selection.
    pub rng: GaRng,
    /// The best individual found so far.
    pub best: Member,
    /// Generations since the best last improved.
    pub stagnation: u64,
    /// Simulator evaluations so far.
    pub evaluations: u64,
    /// Wall time spent so far, s.
    pub elapsed_s: f64,
    /// The baseline plan's figures.
    pub baseline: Baseline,
    /// The makespan lower bound.
    pub lower_bound: f64,
}

/// The record of one generation: the paper's two views of the search.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct GenerationRecord {
    /// The generation number (0 is the initial population).
    pub generation: u64,
    /// Wall time since the start, s.
    pub elapsed_s: f64,
    /// Simulator evaluations so far.
    pub evaluations: u64,
    /// J of the best individual ever found.
    pub best_objective: f64,
    /// Its makespan.
    pub best_makespan: f64,
    /// Its deadlocks.
    pub best_deadlocks: u32,
    /// Mean J of the population.
    pub mean_objective: f64,
    /// Worst J of the population.
    pub worst_objective: f64,
    /// Every individual's J, in rank order.
    pub ranked: Vec<f64>,
}

/// Receives each generation's record and may look at the state, for
/// progress display and checkpoints.
pub trait Observer {
    /// Called after every generation (and once for the initial population).
    fn on_generation(&mut self, record: &GenerationRecord, state: &SolverState);
}

/// An observer that ignores everything.
pub struct NoObserver;

impl Observer for NoObserver {
    fn on_generation(&mut self, _: &GenerationRecord, _: &SolverState) {}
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

/// Where a run stands, for deciding whether it should stop.
pub(crate) struct Progress {
    /// Generations completed.
    pub generation: u64,
    /// Wall time so far, s.
    pub elapsed_s: f64,
    /// Generations without improvement.
    pub stagnation: u64,
    /// The best objective so far.
    pub best_objective: f64,
}

/// The first limit of `p` that `progress` has reached, or the cancellation,
/// in the order: cancelled, target, generations, time, stagnation.
pub(crate) fn limit_reached(p: &Parameters, progress: &Progress, cancel: &AtomicBool) -> Option<StopReason> {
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

/// A pool of `threads` named threads for fitness evaluation, or none for one thread.
pub(crate) fn thread_pool(threads: usize, name: &'static str) -> Result<Option<rayon::ThreadPool>, SolverError> {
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

/// The per-offspring generator for generation `g`, offspring `i`.
pub(crate) fn stream(seed: u64, g: u64, i: u64) -> GaRng {
    let mut x = seed ^ 0x6a09_e667_f3bc_c908;
    for v in [g, i] {
        x = splitmix(x ^ splitmix(v.wrapping_add(0x9e37_79b9_7f4a_7c15)));
    }
    GaRng::seed_from_u64(x)
}

/// One SplitMix64 step.
fn splitmix(mut z: u64) -> u64 {
    z = z.wrapping_add(0x9e37_79b9_7f4a_7c15);
    z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
    z ^ (z >> 31)
}

/// Linear-ranking index in `0..n` (0 is best).
pub(crate) fn rank_pick(n: usize, rng: &mut GaRng) -> usize {
    if n <= 1 {
        return 0;
    }
    // Inverse of the linear-ranking CDF with pressure s: weight(i) ∝ s − 2(s−1)·i/(n−1).
    let s = RANK_PRESSURE;
    let u: f64 = rng.random();
    let a = s - 1.0;
    let x = if a.abs() < 1e-12 { u } else { (s - (s * s - 4.0 * a * u).max(0.0).sqrt()) / (2.0 * a) };
    ((x * n as f64) as usize).min(n - 1)
}

/// Per-thread working memory: a simulator and a local search.
struct Workspace<'a> {
    sim: Simulator<'a>,
    ls: LocalSearch<'a>,
}

/// What the generation step needs, shared read-only by every thread.
struct Context<'a> {
    layout: &'a Layout,
    proxy: &'a Proxy,
    shared: &'a [WeldIndex],
    params: &'a Parameters,
    ls_rate: f64,
}

impl Context<'_> {
    fn workspace(&self) -> Workspace<'_> {
        Workspace {
            sim: Simulator::new(self.layout, self.params.lambda),
            ls: LocalSearch::new(self.layout, self.proxy),
        }
    }

    /// Evaluates a plan on the simulator; returns the member and the evaluations used.
    fn member(&self, ws: &mut Workspace<'_>, plan: Plan) -> Result<Member, SimulationError> {
        let o: Outcome = ws.sim.evaluate(&plan)?;
        Ok(Member { sequences: plan.sequences, objective: o.objective, makespan: o.makespan, deadlocks: o.deadlocks })
    }

    /// Evaluates `plan` and, in memetic mode, its local-search improvement;
    /// the simulator decides which one is kept.
    fn judged(&self, ws: &mut Workspace<'_>, plan: Plan, rng: &mut GaRng) -> Result<(Member, u64), SimulationError> {
        let improve = self.params.memetic() && rng.random_bool(self.ls_rate);
        let mut improved = improve.then(|| plan.clone());
        let original = self.member(ws, plan)?;
        if let Some(mut p) = improved.take()
            && ws.ls.improve(&mut p, LS_PASSES)
        {
            let candidate = self.member(ws, p)?;
            let better = candidate.objective < original.objective;
            return Ok((if better { candidate } else { original }, 2));
        }
        Ok((original, 1))
    }

    /// Offspring `i` of generation `g` from the ranked `parents`.
    fn offspring(
        &self,
        ws: &mut Workspace<'_>,
        parents: &[Member],
        g: u64,
        i: u64,
    ) -> Result<(Member, u64), SimulationError> {
        let mut rng = stream(self.params.seed, g, i);
        let child = breed(self.layout, self.proxy, self.shared, parents, &mut rng);
        self.judged(ws, child, &mut rng)
    }
}

/// Anything that carries one weld sequence per robot.
pub(crate) trait Genome {
    /// The sequences.
    fn sequences(&self) -> &[Vec<WeldIndex>];
}

impl Genome for Member {
    fn sequences(&self) -> &[Vec<WeldIndex>] {
        &self.sequences
    }
}

/// A child of `parents` (ranked best first): rank-based selection of one or
/// two parents, order crossover, then mutations.
pub(crate) fn breed<T: Genome>(
    layout: &Layout,
    proxy: &Proxy,
    shared: &[WeldIndex],
    parents: &[T],
    rng: &mut GaRng,
) -> Plan {
    let plan_of = |m: &T| Plan { sequences: m.sequences().to_vec() };
    let a = &parents[rank_pick(parents.len(), rng)];
    let crossed = rng.random_bool(CROSSOVER_RATE);
    let mut child = if crossed {
        let b = &parents[rank_pick(parents.len(), rng)];
        order_crossover(layout, shared, &plan_of(a), &plan_of(b), rng)
    } else {
        plan_of(a)
    };
    if !crossed || rng.random_bool(MUTATION_RATE) {
        mutate(layout, proxy, shared, &mut child, rng);
        while rng.random_bool(0.3) {
            mutate(layout, proxy, shared, &mut child, rng);
        }
    }
    child
}

/// The initial plans, in a fixed order: the warm start, then (memetic) the
/// naive plan, the regret and greedy seeds, jittered variants and their
/// local-search improvements, then random plans up to the population size.
pub(crate) fn initial_plans(
    layout: &Layout,
    proxy: &Proxy,
    params: &Parameters,
    warm_start: Option<&Plan>,
    master: &mut GaRng,
) -> Vec<Plan> {
    let mut plans: Vec<Plan> = Vec::with_capacity(params.population);
    if let Some(p) = warm_start {
        plans.push(p.clone());
    }
    if params.strategy == Strategy::Memetic {
        plans.push(naive_plan(layout));
        plans.push(regret_insertion(layout, proxy, None, 0.0));
        plans.push(greedy_balance(layout, proxy, None, 0.0));
        let jittered = ((params.population as f64 * SEED_SHARE) as usize).max(1);
        for k in 0..jittered {
            let mut rng = stream(params.seed, u64::MAX, k as u64);
            plans.push(if k % 2 == 0 {
                regret_insertion(layout, proxy, Some(&mut rng), 0.15)
            } else {
                greedy_balance(layout, proxy, Some(&mut rng), 0.15)
            });
        }
        if params.local_search {
            let mut ls = LocalSearch::new(layout, proxy);
            let improved: Vec<Plan> = plans
                .iter()
                .map(|p| {
                    let mut q = p.clone();
                    ls.improve(&mut q, LS_PASSES);
                    q
                })
                .collect();
            plans.extend(improved);
        }
    }
    plans.truncate(params.population);
    while plans.len() < params.population {
        plans.push(random_plan(layout, master));
    }
    plans
}

/// A run of the optimizer on one layout.
pub struct Solver<'l> {
    layout: &'l Layout,
    proxy: Proxy,
    shared: Vec<WeldIndex>,
    state: SolverState,
    pool: Option<rayon::ThreadPool>,
    started: Instant,
    elapsed_before: f64,
    ls_rate: f64,
}

/// The mean and worst J and the ranked values of a sorted population.
fn population_stats(population: &[Member]) -> (f64, f64, Vec<f64>) {
    let ranked: Vec<f64> = population.iter().map(|m| m.objective).collect();
    let mean = ranked.iter().sum::<f64>() / ranked.len().max(1) as f64;
    let worst = ranked.last().copied().unwrap_or(f64::NAN);
    (mean, worst, ranked)
}

/// Sorts best first: by J, then makespan; stable, so ties keep their order.
fn rank(population: &mut [Member]) {
    population.sort_by(|a, b| a.objective.total_cmp(&b.objective).then(a.makespan.total_cmp(&b.makespan)));
}

impl<'l> Solver<'l> {
    /// Starts a run: evaluates the baseline and builds the initial population.
    pub fn new(layout: &'l Layout, params: Parameters, warm_start: Option<Plan>) -> Result<Solver<'l>, SolverError> {
        let started = Instant::now();
        if let Some(p) = &warm_start {
            p.validate(layout).map_err(|e| SolverError::InvalidPlan(e.to_string()))?;
        }
        let proxy = Proxy::new(layout);
        let shared = shared_welds(layout);
        let pool = thread_pool(params.threads, "weldpath-ga")?;
        let ls_rate = if layout.interference.enabled { 0.3 } else { 1.0 };
        let mut master = GaRng::seed_from_u64(params.seed);
        let (source, base_plan) = match &warm_start {
            Some(p) => (BaselineSource::WarmStart, p.clone()),
            None => (BaselineSource::Naive, naive_plan(layout)),
        };

        let plans = initial_plans(layout, &proxy, &params, warm_start.as_ref(), &mut master);

        let mut solver = Solver {
            layout,
            proxy,
            shared,
            state: SolverState {
                version: STATE_VERSION,
                parameters: params,
                generation: 0,
                population: Vec::new(),
                rng: master,
                best: Member { sequences: Vec::new(), objective: f64::INFINITY, makespan: f64::INFINITY, deadlocks: 0 },
                stagnation: 0,
                evaluations: 0,
                elapsed_s: 0.0,
                baseline: Baseline { source, objective: 0.0, makespan: 0.0, deadlocks: 0 },
                lower_bound: 0.0,
            },
            pool,
            started,
            elapsed_before: 0.0,
            ls_rate,
        };
        let mut sim = Simulator::new(layout, solver.state.parameters.lambda);
        let base = sim.evaluate(&base_plan)?;
        solver.state.baseline.objective = base.objective;
        solver.state.baseline.makespan = base.makespan;
        solver.state.baseline.deadlocks = base.deadlocks;
        solver.state.lower_bound = lower_bound(layout, &solver.proxy);
        let mut population = solver.evaluate_all(plans)?;
        solver.state.evaluations += population.len() as u64 + 1;
        rank(&mut population);
        solver.state.best = population[0].clone();
        solver.state.population = population;
        solver.state.elapsed_s = solver.elapsed();
        Ok(solver)
    }

    /// Resumes a run from its serialised state.
    pub fn resume(layout: &'l Layout, state: SolverState) -> Result<Solver<'l>, SolverError> {
        if state.version != STATE_VERSION {
            return Err(SolverError::BadState(format!("state version {} is not {STATE_VERSION}", state.version)));
        }
        if state.population.len() != state.parameters.population {
            return Err(SolverError::BadState("population size does not match the parameters".into()));
        }
        for m in state.population.iter().chain([&state.best]) {
            Plan { sequences: m.sequences.clone() }
                .validate(layout)
                .map_err(|e| SolverError::InvalidPlan(e.to_string()))?;
        }
        let ls_rate = if layout.interference.enabled { 0.3 } else { 1.0 };
        Ok(Solver {
            layout,
            proxy: Proxy::new(layout),
            shared: shared_welds(layout),
            pool: thread_pool(state.parameters.threads, "weldpath-ga")?,
            started: Instant::now(),
            elapsed_before: state.elapsed_s,
            state,
            ls_rate,
        })
    }

    /// The current state, for checkpoints.
    pub fn state(&self) -> &SolverState {
        &self.state
    }

    /// Wall time since the run first started, s.
    pub fn elapsed(&self) -> f64 {
        self.elapsed_before + self.started.elapsed().as_secs_f64()
    }

    fn context(&self) -> Context<'_> {
        Context {
            layout: self.layout,
            proxy: &self.proxy,
            shared: &self.shared,
            params: &self.state.parameters,
            ls_rate: self.ls_rate,
        }
    }

    /// Evaluates plans in order (in parallel when a pool exists).
    fn evaluate_all(&self, plans: Vec<Plan>) -> Result<Vec<Member>, SolverError> {
        let ctx = self.context();
        let run = |plans: Vec<Plan>| -> Result<Vec<Member>, SimulationError> {
            use rayon::prelude::*;
            plans.into_par_iter().map_init(|| ctx.workspace(), |ws, p| ctx.member(ws, p)).collect()
        };
        let out = match &self.pool {
            Some(pool) => pool.install(|| run(plans)),
            None => {
                let mut ws = ctx.workspace();
                plans.into_iter().map(|p| ctx.member(&mut ws, p)).collect()
            }
        };
        Ok(out?)
    }

    /// The record of the current generation.
    pub fn record(&self) -> GenerationRecord {
        let (mean, worst, ranked) = population_stats(&self.state.population);
        GenerationRecord {
            generation: self.state.generation,
            elapsed_s: self.state.elapsed_s,
            evaluations: self.state.evaluations,
            best_objective: self.state.best.objective,
            best_makespan: self.state.best.makespan,
            best_deadlocks: self.state.best.deadlocks,
            mean_objective: mean,
            worst_objective: worst,
            ranked,
        }
    }

    /// Runs one generation and returns its record.
    pub fn step(&mut self) -> Result<GenerationRecord, SolverError> {
        let g = self.state.generation + 1;
        let n = self.state.parameters.population;
        let offspring: Vec<(Member, u64)> = {
            let ctx = self.context();
            let parents = &self.state.population;
            let make = |range: std::ops::Range<u64>| -> Result<Vec<(Member, u64)>, SimulationError> {
                use rayon::prelude::*;
                range.into_par_iter().map_init(|| ctx.workspace(), |ws, i| ctx.offspring(ws, parents, g, i)).collect()
            };
            match &self.pool {
                Some(pool) => pool.install(|| make(0..n as u64))?,
                None => {
                    let mut ws = ctx.workspace();
                    (0..n as u64).map(|i| ctx.offspring(&mut ws, parents, g, i)).collect::<Result<_, _>>()?
                }
            }
        };
        self.state.evaluations += offspring.iter().map(|(_, e)| e).sum::<u64>();

        // Survivors: elites, then rank-based selection without replacement
        // from the ranked, de-duplicated union of parents and offspring.
        let mut pool: Vec<Member> = std::mem::take(&mut self.state.population);
        pool.extend(offspring.into_iter().map(|(m, _)| m));
        rank(&mut pool);
        let mut seen: HashSet<Vec<Vec<WeldIndex>>> = HashSet::with_capacity(pool.len());
        let (mut unique, mut duplicates): (Vec<Member>, Vec<Member>) = (Vec::new(), Vec::new());
        for m in pool {
            if seen.insert(m.sequences.clone()) { unique.push(m) } else { duplicates.push(m) }
        }
        let elites = (n / 10).max(1).min(unique.len());
        let mut next: Vec<Member> = unique.drain(..elites).collect();
        while next.len() < n && !unique.is_empty() {
            let i = rank_pick(unique.len(), &mut self.state.rng);
            next.push(unique.remove(i));
        }
        let mut fill = duplicates.into_iter();
        while next.len() < n {
            match fill.next() {
                Some(m) => next.push(m),
                None => next.push(next[0].clone()),
            }
        }
        rank(&mut next);
        if next[0].objective < self.state.best.objective - 1e-9 * self.state.best.objective.abs().max(1.0) {
            self.state.best = next[0].clone();
            self.state.stagnation = 0;
        } else {
            self.state.stagnation += 1;
        }
        self.state.population = next;
        self.state.generation = g;
        self.state.elapsed_s = self.elapsed();
        Ok(self.record())
    }

    /// Why the run should stop now, if it should.
    pub fn stop_reason(&self, cancel: &AtomicBool) -> Option<StopReason> {
        let progress = Progress {
            generation: self.state.generation,
            elapsed_s: self.elapsed(),
            stagnation: self.state.stagnation,
            best_objective: self.state.best.objective,
        };
        limit_reached(&self.state.parameters, &progress, cancel)
    }

    /// Runs until a limit is reached or `cancel` is set, reporting every
    /// generation to `observer` (the initial population too on a fresh run).
    pub fn run(&mut self, observer: &mut dyn Observer, cancel: &AtomicBool) -> Result<StopReason, SolverError> {
        if self.state.generation == 0 {
            observer.on_generation(&self.record(), &self.state);
        }
        loop {
            if let Some(reason) = self.stop_reason(cancel) {
                return Ok(reason);
            }
            let record = self.step()?;
            observer.on_generation(&record, &self.state);
        }
    }

    /// The result for the best plan so far.
    pub fn result(&self, stop_reason: StopReason) -> Result<SolveResult, SolverError> {
        let plan = self.state.best.plan();
        let mut sim = Simulator::new(self.layout, self.state.parameters.lambda);
        let summary = sim.summarize(&plan)?;
        let layout = self.layout;
        let mut motions = Vec::new();
        let robots = summary
            .robots
            .iter()
            .enumerate()
            .map(|(r, s)| {
                build_motions(self.layout, r, &plan.sequences[r], &mut motions);
                let travel_distance = motions
                    .iter()
                    .filter(|m| matches!(m.kind, MotionKind::Approach | MotionKind::Retreat | MotionKind::Return))
                    .map(|m| distance(m.from, m.to))
                    .sum();
                RobotResult {
                    id: s.id.clone(),
                    completion_time: s.completion_time,
                    wait_time: s.wait_time,
                    welds: s.welds,
                    travel_distance,
                }
            })
            .collect();
        let base = &self.state.baseline;
        let result = SolveResult {
            objective: summary.objective,
            makespan: summary.makespan,
            deadlocks: summary.deadlocks,
            lower_bound: self.state.lower_bound,
            gap: gap(summary.makespan, self.state.lower_bound),
            baseline: base.clone(),
            improvement: (base.makespan > 0.0).then(|| 1.0 - summary.makespan / base.makespan),
            generations: self.state.generation,
            evaluations: self.state.evaluations,
            elapsed_s: self.elapsed(),
            seed: self.state.parameters.seed,
            stop_reason,
            plan: plan.document(layout),
            robots,
        };
        result.check_finite()?;
        Ok(result)
    }
}

//! The two-objective GA: minimum J against maximum robustness, NSGA-II
//! selection (non-dominated sorting, crowding distance) with an external
//! archive that keeps every non-dominated schedule found: the paper's Pareto
//! preservation strategy. It shares operators, seeding and local search with
//! the single-objective solver, and is deterministic and resumable the same way.

use rand::SeedableRng;
use serde::{Deserialize, Serialize};
use std::collections::HashSet;
use std::sync::atomic::AtomicBool;
use std::time::Instant;

use super::monte_carlo::{MonteCarloFigures, Perturbation, monte_carlo};
use super::pareto::{Archive, Point, crowding_distances, hypervolume, non_dominated_fronts};
pub use super::report::{FrontPoint, FrontSchedule, RobustResult};
use super::report::{ResultMode, best_index};
use super::slack::SlackMeter;
use crate::domain::interlock::monte_carlo::interlocked_figures;
use crate::domain::interlock::{DependencyGraph, Executor, InterlockError};
use crate::domain::layout::{Layout, WeldIndex};
use crate::domain::naive::naive_plan;
use crate::domain::optimizer::bound::lower_bound;
use crate::domain::optimizer::local_search::LocalSearch;
use crate::domain::optimizer::operators::{GaRng, shared_welds};
use crate::domain::optimizer::params::{Parameters, Robustness};
use crate::domain::optimizer::proxy::Proxy;
use crate::domain::optimizer::solver::{
    Baseline, BaselineSource, Genome, LS_PASSES, Progress, SolverError, StopReason, breed, initial_plans,
    limit_reached, stream, thread_pool,
};
use crate::domain::plan::Plan;
use crate::domain::simulator::Simulator;
use std::sync::atomic::Ordering;

/// Version of the serialised state: 2 added the final phase.
pub const ROBUST_STATE_VERSION: u32 = 2;
/// A stop flag that is never set, for work that cannot be interrupted.
static NEVER: AtomicBool = AtomicBool::new(false);
/// First scenario number of the final front's Monte Carlo evaluation, apart
/// from the search's scenarios so the final figures are not fitted to them.
const FINAL_SCENARIOS: u64 = 1 << 40;
/// Probability of local search on an offspring.
const LS_RATE: f64 = 0.2;

/// One evaluated schedule.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct RobustMember {
    /// Each robot's weld sequence.
    pub sequences: Vec<Vec<WeldIndex>>,
    /// J.
    pub objective: f64,
    /// Makespan.
    pub makespan: f64,
    /// Deadlocks.
    pub deadlocks: u32,
    /// The robustness in its natural sense: slack in s (larger is better), or
    /// p95 makespan + λ × deadlock probability (smaller is better).
    pub robustness: f64,
}

impl Genome for RobustMember {
    fn sequences(&self) -> &[Vec<WeldIndex>] {
        &self.sequences
    }
}

impl RobustMember {
    /// The two minimised objectives: J, and the robustness loss.
    pub fn point(&self, measure: Robustness) -> Point {
        match measure {
            Robustness::Slack => [self.objective, -self.robustness],
            Robustness::MonteCarlo | Robustness::Interlocked => [self.objective, self.robustness],
        }
    }

    /// The schedule as a plan.
    pub fn plan(&self) -> Plan {
        Plan { sequences: self.sequences.clone() }
    }
}

/// The complete, serialisable state of a robust run.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct RobustState {
    /// [`ROBUST_STATE_VERSION`] of the writer.
    pub version: u32,
    /// The run's parameters.
    pub parameters: Parameters,
    /// Generations completed.
    pub generation: u64,
    /// The population, by front then crowding distance.
    pub population: Vec<RobustMember>,
    /// The generator of tie-breaking choices.
    pub rng: GaRng,
    /// Every non-dominated schedule found.
    pub archive: Archive<RobustMember>,
    /// The hypervolume reference point, fixed at generation 0.
    pub reference: Point,
    /// The archive's hypervolume.
    pub hypervolume: f64,
    /// Generations since the hypervolume last grew.
    pub stagnation: u64,
    /// Simulations so far (a Monte Carlo scenario counts as one).
    pub evaluations: u64,
    /// Wall time so far, s.
    pub elapsed_s: f64,
    /// The baseline's figures.
    pub baseline: Baseline,
    /// The makespan lower bound.
    pub lower_bound: f64,
    /// Once the search has ended: the final front's Monte Carlo phase so far.
    #[serde(default)]
    pub finals: Option<FinalPhase>,
}

impl RobustState {
    /// The archive's best schedule (see [`best_index`]): the fastest
    /// deadlock-free one, or the lowest-J one when none is deadlock-free.
    pub fn best(&self) -> Option<&RobustMember> {
        let items = || self.archive.entries.iter().map(|e| &e.item);
        best_index(items().map(|m| (m.makespan, m.deadlocks, m.objective))).and_then(|i| items().nth(i))
    }
}

/// The final phase of a robust run: the archive is frozen, and each point,
/// by makespan, gets Monte Carlo figures with `final_samples` scenarios.
/// It is checkpointed per point, so a shutdown resumes it where it was.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct FinalPhase {
    /// Why the search ended.
    pub stop_reason: StopReason,
    /// The figures of the first points of the front, in front order.
    pub figures: Vec<MonteCarloFigures>,
}

/// One generation of a robust run.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct RobustRecord {
    /// Generation number (0 is the initial population).
    pub generation: u64,
    /// Wall time, s.
    pub elapsed_s: f64,
    /// Simulations so far.
    pub evaluations: u64,
    /// The archive's front as (J, robustness) pairs, by J.
    pub front: Vec<[f64; 2]>,
    /// Its hypervolume against the fixed reference point.
    pub hypervolume: f64,
    /// The smallest makespan of a deadlock-free schedule in the archive, if any.
    pub best_makespan: Option<f64>,
    /// Best J in the archive.
    pub best_objective: f64,
    /// Mean J of the population.
    pub mean_objective: f64,
    /// Worst J of the population.
    pub worst_objective: f64,
}

/// Receives each generation's record.
pub trait RobustObserver {
    /// Called after every generation, and once for the initial population.
    fn on_generation(&mut self, record: &RobustRecord, state: &RobustState);
    /// Called after each point of the final phase got its figures.
    fn on_final_point(&mut self, _state: &RobustState) {}
}

/// Ignores everything.
pub struct NoRobustObserver;

impl RobustObserver for NoRobustObserver {
    fn on_generation(&mut self, _: &RobustRecord, _: &RobustState) {}
}

/// Per-thread working memory.
struct Workspace<'a> {
    sim: Simulator<'a>,
    slack: SlackMeter<'a>,
    ls: LocalSearch<'a>,
    executor: Executor,
}

/// A dependency graph that cannot be built for a deadlock-free plan is an internal inconsistency.
fn interlock_error(e: InterlockError) -> SolverError {
    match e {
        InterlockError::Simulation(e) => SolverError::Simulation(e),
        other => SolverError::BadState(format!("cannot build the interlocks: {other}")),
    }
}

/// Shared read-only inputs of a generation.
struct Context<'a> {
    layout: &'a Layout,
    proxy: &'a Proxy,
    shared: &'a [WeldIndex],
    params: &'a Parameters,
    /// Set to interrupt the work.
    stop: &'a AtomicBool,
}

impl Context<'_> {
    fn workspace(&self) -> Workspace<'_> {
        Workspace {
            sim: Simulator::new(self.layout, self.params.lambda),
            slack: SlackMeter::new(self.layout),
            ls: LocalSearch::new(self.layout, self.proxy),
            executor: Executor::new(),
        }
    }

    fn perturbation(&self) -> Perturbation {
        Perturbation { distribution: self.params.robust.distribution, amount: self.params.robust.perturbation }
    }

    /// Evaluates both objectives; returns the member and the simulations used.
    fn member(&self, ws: &mut Workspace<'_>, plan: Plan) -> Result<(RobustMember, u64), SolverError> {
        let lambda = self.params.lambda;
        let (out, robustness, used) = match self.params.robust.robustness {
            Robustness::Slack => {
                let (out, slack) = ws.slack.measure(&mut ws.sim, &plan)?;
                (out, slack, 1)
            }
            Robustness::MonteCarlo => {
                let samples = self.params.robust.mc_samples;
                let (out, f) =
                    monte_carlo(&mut ws.sim, &plan, self.perturbation(), self.params.seed, 0, samples, self.stop)?;
                (out, f.objective(lambda), samples as u64 + 1)
            }
            Robustness::Interlocked => {
                let out = ws.sim.evaluate(&plan)?;
                if out.deadlocks > 0 {
                    // No interlocks exist for a plan that deadlocks nominally.
                    (out, out.objective + lambda, 1)
                } else {
                    let graph = DependencyGraph::build(&mut ws.sim, &plan).map_err(interlock_error)?;
                    let samples = self.params.robust.mc_samples;
                    let f = interlocked_figures(
                        &mut ws.executor,
                        &graph,
                        self.perturbation(),
                        self.params.seed,
                        0,
                        samples,
                        &mut |_, _| {},
                    )?;
                    (out, f.figures.p95_makespan, samples as u64 + 2)
                }
            }
        };
        let m = RobustMember {
            sequences: plan.sequences,
            objective: out.objective,
            makespan: out.makespan,
            deadlocks: out.deadlocks,
            robustness,
        };
        Ok((m, used))
    }

    fn offspring(
        &self,
        ws: &mut Workspace<'_>,
        parents: &[RobustMember],
        g: u64,
        i: u64,
    ) -> Result<(Vec<RobustMember>, u64), SolverError> {
        use rand::RngExt;
        if self.stop.load(Ordering::Relaxed) {
            return Err(SolverError::Interrupted);
        }
        let mut rng = stream(self.params.seed, g, i);
        let child = breed(self.layout, self.proxy, self.shared, parents, &mut rng);
        let improve = self.params.memetic() && rng.random_bool(LS_RATE);
        let mut improved = improve.then(|| child.clone());
        let (first, mut used) = self.member(ws, child)?;
        let mut out = vec![first];
        if let Some(mut p) = improved.take()
            && ws.ls.improve(&mut p, LS_PASSES)
        {
            let (second, more) = self.member(ws, p)?;
            used += more;
            out.push(second);
        }
        Ok((out, used))
    }
}

/// A robust run on one layout.
pub struct RobustSolver<'l> {
    layout: &'l Layout,
    proxy: Proxy,
    shared: Vec<WeldIndex>,
    state: RobustState,
    pool: Option<rayon::ThreadPool>,
    started: Instant,
    elapsed_before: f64,
}

/// NSGA-II survivor selection: fills `n` from fronts, the last by crowding
/// distance; returns them ordered by front then crowding distance, which is
/// the rank order parent selection uses.
fn nsga_select(pool: Vec<RobustMember>, n: usize, measure: Robustness) -> Vec<RobustMember> {
    let points: Vec<Point> = pool.iter().map(|m| m.point(measure)).collect();
    let mut chosen: Vec<usize> = Vec::with_capacity(n);
    for front in non_dominated_fronts(&points) {
        let d = crowding_distances(&points, &front);
        let mut order: Vec<usize> = (0..front.len()).collect();
        order.sort_by(|&a, &b| d[b].total_cmp(&d[a]).then(front[a].cmp(&front[b])));
        for k in order {
            if chosen.len() == n {
                break;
            }
            chosen.push(front[k]);
        }
        if chosen.len() == n {
            break;
        }
    }
    let mut slots: Vec<Option<RobustMember>> = pool.into_iter().map(Some).collect();
    chosen.into_iter().filter_map(|i| slots[i].take()).collect()
}

impl<'l> RobustSolver<'l> {
    /// Starts a robust run.
    pub fn new(
        layout: &'l Layout,
        params: Parameters,
        warm_start: Option<Plan>,
    ) -> Result<RobustSolver<'l>, SolverError> {
        let started = Instant::now();
        if let Some(p) = &warm_start {
            p.validate(layout).map_err(|e| SolverError::InvalidPlan(e.to_string()))?;
        }
        let proxy = Proxy::new(layout);
        let shared = shared_welds(layout);
        let mut master = GaRng::seed_from_u64(params.seed);
        let plans = initial_plans(layout, &proxy, &params, warm_start.as_ref(), &mut master);
        let (source, base_plan) = match &warm_start {
            Some(p) => (BaselineSource::WarmStart, p.clone()),
            None => (BaselineSource::Naive, naive_plan(layout)),
        };
        let base = Simulator::new(layout, params.lambda).evaluate(&base_plan)?;
        let lb = lower_bound(layout, &proxy);
        let capacity = params.robust.archive_size;
        let mut solver = RobustSolver {
            layout,
            proxy,
            shared,
            pool: thread_pool(params.threads, "weldpath-robust")?,
            state: RobustState {
                version: ROBUST_STATE_VERSION,
                parameters: params,
                generation: 0,
                population: Vec::new(),
                rng: master,
                archive: Archive::new(capacity),
                reference: [0.0, 0.0],
                hypervolume: 0.0,
                stagnation: 0,
                evaluations: 1,
                elapsed_s: 0.0,
                baseline: Baseline {
                    source,
                    objective: base.objective,
                    makespan: base.makespan,
                    deadlocks: base.deadlocks,
                },
                lower_bound: lb,
                finals: None,
            },
            started,
            elapsed_before: 0.0,
        };
        let (members, used) = solver.evaluate_all(plans)?;
        solver.state.evaluations += used;
        let measure = solver.state.parameters.robust.robustness;
        let points: Vec<Point> = members.iter().map(|m| m.point(measure)).collect();
        solver.state.reference = [
            points.iter().map(|p| p[0]).fold(f64::NEG_INFINITY, f64::max),
            points.iter().map(|p| p[1]).fold(f64::NEG_INFINITY, f64::max),
        ];
        for m in &members {
            solver.offer(m.clone());
        }
        let n = solver.state.parameters.population;
        solver.state.population = nsga_select(members, n, measure);
        solver.state.hypervolume = hypervolume(&solver.state.archive.points(), solver.state.reference);
        solver.state.elapsed_s = solver.elapsed();
        Ok(solver)
    }

    /// Resumes from a serialised state.
    pub fn resume(layout: &'l Layout, state: RobustState) -> Result<RobustSolver<'l>, SolverError> {
        if state.version != ROBUST_STATE_VERSION {
            return Err(SolverError::BadState(format!(
                "state version {} is not {ROBUST_STATE_VERSION}",
                state.version
            )));
        }
        for m in state.population.iter().chain(state.archive.entries.iter().map(|e| &e.item)) {
            m.plan().validate(layout).map_err(|e| SolverError::InvalidPlan(e.to_string()))?;
        }
        Ok(RobustSolver {
            layout,
            proxy: Proxy::new(layout),
            shared: shared_welds(layout),
            pool: thread_pool(state.parameters.threads, "weldpath-robust")?,
            started: Instant::now(),
            elapsed_before: state.elapsed_s,
            state,
        })
    }

    /// The current state.
    pub fn state(&self) -> &RobustState {
        &self.state
    }

    /// Wall time since the run first started, s.
    pub fn elapsed(&self) -> f64 {
        self.elapsed_before + self.started.elapsed().as_secs_f64()
    }

    fn context<'s>(&'s self, stop: &'s AtomicBool) -> Context<'s> {
        Context { layout: self.layout, proxy: &self.proxy, shared: &self.shared, params: &self.state.parameters, stop }
    }

    fn offer(&mut self, m: RobustMember) {
        let point = m.point(self.state.parameters.robust.robustness);
        self.state.archive.offer(point, m, |a, b| a.sequences == b.sequences);
    }

    fn evaluate_all(&self, plans: Vec<Plan>) -> Result<(Vec<RobustMember>, u64), SolverError> {
        let ctx = self.context(&NEVER);
        let out: Result<Vec<(RobustMember, u64)>, SolverError> = match &self.pool {
            Some(pool) => pool.install(|| {
                use rayon::prelude::*;
                plans.into_par_iter().map_init(|| ctx.workspace(), |ws, p| ctx.member(ws, p)).collect()
            }),
            None => {
                let mut ws = ctx.workspace();
                plans.into_iter().map(|p| ctx.member(&mut ws, p)).collect()
            }
        };
        let out = out?;
        let used = out.iter().map(|(_, u)| u).sum();
        Ok((out.into_iter().map(|(m, _)| m).collect(), used))
    }

    /// The record of the current generation.
    pub fn record(&self) -> RobustRecord {
        let front: Vec<[f64; 2]> =
            self.state.archive.entries.iter().map(|e| [e.item.objective, e.item.robustness]).collect();
        let best_makespan = self
            .state
            .archive
            .entries
            .iter()
            .filter(|e| e.item.deadlocks == 0)
            .map(|e| e.item.makespan)
            .reduce(f64::min);
        let js: Vec<f64> = self.state.population.iter().map(|m| m.objective).collect();
        RobustRecord {
            generation: self.state.generation,
            elapsed_s: self.state.elapsed_s,
            evaluations: self.state.evaluations,
            front,
            hypervolume: self.state.hypervolume,
            best_makespan,
            best_objective: self.state.archive.entries.iter().map(|e| e.item.objective).fold(f64::INFINITY, f64::min),
            mean_objective: js.iter().sum::<f64>() / js.len().max(1) as f64,
            worst_objective: js.iter().copied().fold(f64::NEG_INFINITY, f64::max),
        }
    }

    /// Runs one generation.
    pub fn step(&mut self) -> Result<RobustRecord, SolverError> {
        self.step_until(&NEVER)
    }

    /// Runs one generation, unless `stop` is set before it ends: then the
    /// generation is discarded, the state stays as it was, and the answer is
    /// [`SolverError::Interrupted`].
    pub fn step_until(&mut self, stop: &AtomicBool) -> Result<RobustRecord, SolverError> {
        let g = self.state.generation + 1;
        let n = self.state.parameters.population;
        let children: Vec<(Vec<RobustMember>, u64)> = {
            let ctx = self.context(stop);
            let parents = &self.state.population;
            let r: Result<Vec<_>, SolverError> = match &self.pool {
                Some(pool) => pool.install(|| {
                    use rayon::prelude::*;
                    (0..n as u64)
                        .into_par_iter()
                        .map_init(|| ctx.workspace(), |ws, i| ctx.offspring(ws, parents, g, i))
                        .collect()
                }),
                None => {
                    let mut ws = ctx.workspace();
                    (0..n as u64).map(|i| ctx.offspring(&mut ws, parents, g, i)).collect()
                }
            };
            r?
        };
        let mut pool: Vec<RobustMember> = std::mem::take(&mut self.state.population);
        for (members, used) in children {
            self.state.evaluations += used;
            for m in members {
                self.offer(m.clone());
                pool.push(m);
            }
        }
        let mut seen: HashSet<Vec<Vec<WeldIndex>>> = HashSet::with_capacity(pool.len());
        let (mut unique, mut duplicates): (Vec<RobustMember>, Vec<RobustMember>) = (Vec::new(), Vec::new());
        for m in pool {
            if seen.insert(m.sequences.clone()) { unique.push(m) } else { duplicates.push(m) }
        }
        let measure = self.state.parameters.robust.robustness;
        let mut next = nsga_select(unique, n, measure);
        let mut fill = duplicates.into_iter();
        while next.len() < n {
            match fill.next() {
                Some(m) => next.push(m),
                None => next.push(next[0].clone()),
            }
        }
        self.state.population = next;
        let hv = hypervolume(&self.state.archive.points(), self.state.reference);
        if hv > self.state.hypervolume * (1.0 + 1e-12) + 1e-12 {
            self.state.stagnation = 0;
        } else {
            self.state.stagnation += 1;
        }
        self.state.hypervolume = hv;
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
            best_objective: self.record().best_objective,
        };
        limit_reached(&self.state.parameters, &progress, cancel)
    }

    /// Runs the search until a limit is reached or `cancel` is set; a
    /// generation under way when `cancel` is set is discarded. A run resumed
    /// in its final phase answers at once with the search's stop reason.
    pub fn run(&mut self, observer: &mut dyn RobustObserver, cancel: &AtomicBool) -> Result<StopReason, SolverError> {
        if let Some(finals) = &self.state.finals {
            return Ok(finals.stop_reason);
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

    /// The archive's schedules in front order: by makespan, then J.
    fn front_members(&self) -> Vec<&RobustMember> {
        let mut entries: Vec<&RobustMember> = self.state.archive.entries.iter().map(|e| &e.item).collect();
        entries.sort_by(|a, b| a.makespan.total_cmp(&b.makespan).then(a.objective.total_cmp(&b.objective)));
        entries
    }

    /// Whether the final phase has evaluated every point.
    pub fn is_finished(&self) -> bool {
        self.state.finals.as_ref().is_some_and(|f| f.figures.len() == self.state.archive.entries.len())
    }

    /// The final phase, after the search stopped for `search_stop`: gives
    /// each front point its Monte Carlo figures, as many points at a time as
    /// there are threads, telling `observer` after each batch so it can
    /// checkpoint. When `stop` is set it returns within a few scenarios with
    /// [`SolverError::Interrupted`], keeping the points already evaluated.
    pub fn finish(
        &mut self,
        search_stop: StopReason,
        observer: &mut dyn RobustObserver,
        stop: &AtomicBool,
    ) -> Result<(), SolverError> {
        self.state.finals.get_or_insert_with(|| FinalPhase { stop_reason: search_stop, figures: Vec::new() });
        let batch = self.pool.as_ref().map_or(1, |p| p.current_num_threads()).max(1);
        while !self.is_finished() {
            let done = self.state.finals.as_ref().map_or(0, |f| f.figures.len());
            let plans: Vec<Plan> = self.front_members().iter().skip(done).take(batch).map(|m| m.plan()).collect();
            let params = &self.state.parameters;
            let perturbation =
                Perturbation { distribution: params.robust.distribution, amount: params.robust.perturbation };
            let (layout, lambda, seed, samples) =
                (self.layout, params.lambda, params.seed, params.robust.final_samples);
            let evaluate = |plan: &Plan| -> Result<MonteCarloFigures, SolverError> {
                let mut sim = Simulator::new(layout, lambda);
                let (_, mc) = monte_carlo(&mut sim, plan, perturbation, seed, FINAL_SCENARIOS, samples, stop)?;
                Ok(mc)
            };
            let figures: Result<Vec<MonteCarloFigures>, SolverError> = match &self.pool {
                Some(pool) => pool.install(|| {
                    use rayon::prelude::*;
                    plans.par_iter().map(evaluate).collect()
                }),
                None => plans.iter().map(evaluate).collect(),
            };
            let figures = figures?;
            self.state.evaluations += (figures.len() * (samples + 1)) as u64;
            if let Some(f) = self.state.finals.as_mut() {
                f.figures.extend(figures);
            }
            self.state.elapsed_s = self.elapsed();
            observer.on_final_point(&self.state);
        }
        Ok(())
    }

    /// Runs to the end: the search, then the final phase, then the result.
    /// A cancel stops either; the result then holds the figures measured so
    /// far and stops for [`StopReason::Cancelled`].
    pub fn complete(
        &mut self,
        observer: &mut dyn RobustObserver,
        cancel: &AtomicBool,
    ) -> Result<RobustResult, SolverError> {
        let mut reason = self.run(observer, cancel)?;
        if reason != StopReason::Cancelled {
            match self.finish(reason, observer, cancel) {
                Ok(()) => {}
                Err(SolverError::Interrupted) => reason = StopReason::Cancelled,
                Err(e) => return Err(e),
            }
        }
        self.result(reason)
    }

    /// The final front with its plans and the Monte Carlo figures the final
    /// phase has measured so far, in front order: the stored schedules.
    pub fn schedules(&self) -> Vec<FrontSchedule> {
        let measured: &[MonteCarloFigures] = self.state.finals.as_ref().map_or(&[], |f| &f.figures);
        self.front_members()
            .into_iter()
            .enumerate()
            .map(|(index, m)| FrontSchedule {
                point: FrontPoint {
                    schedule_id: index,
                    makespan: m.makespan,
                    deadlocks: m.deadlocks,
                    objective: m.objective,
                    robustness: m.robustness,
                    monte_carlo: measured.get(index).cloned(),
                },
                plan: m.plan().document(self.layout),
            })
            .collect()
    }

    /// The final front with the Monte Carlo figures the final phase has
    /// measured so far, its best, knee and most robust points.
    pub fn result(&self, stop_reason: StopReason) -> Result<RobustResult, SolverError> {
        let params = &self.state.parameters;
        let measure = params.robust.robustness;
        let schedules = self.schedules();
        let front: Vec<&FrontPoint> = schedules.iter().map(|s| &s.point).collect();
        let fastest = best_index(front.iter().map(|p| (p.makespan, p.deadlocks, p.objective)));
        let loss = |p: &FrontPoint| match measure {
            Robustness::Slack => -p.robustness,
            Robustness::MonteCarlo | Robustness::Interlocked => p.robustness,
        };
        // N_D = 0 is the real constraint: the knee and the most robust point are
        // chosen among the deadlock-free schedules whenever there are any.
        let eligible: Vec<usize> = {
            let free: Vec<usize> = (0..front.len()).filter(|&i| front[i].deadlocks == 0).collect();
            if free.is_empty() { (0..front.len()).collect() } else { free }
        };
        let most_robust = eligible.iter().copied().min_by(|&a, &b| loss(front[a]).total_cmp(&loss(front[b])));
        let knee = eligible
            .get(knee_point(&eligible.iter().map(|&i| [front[i].objective, loss(front[i])]).collect::<Vec<_>>()))
            .copied();
        let pick = |i: Option<usize>| i.and_then(|i| schedules.get(i)).cloned();
        let hv = hypervolume(&self.state.archive.points(), self.state.reference);
        let result = RobustResult {
            mode: ResultMode::Robust,
            robustness: measure,
            front_size: schedules.len(),
            hypervolume: hv,
            reference: self.state.reference,
            fastest: pick(fastest),
            knee: pick(knee),
            most_robust: pick(most_robust),
            plan: pick(fastest).map(|s| s.plan),
            front: schedules.iter().map(|s| s.point.clone()).collect(),
            baseline: self.state.baseline.clone(),
            lower_bound: self.state.lower_bound,
            generations: self.state.generation,
            evaluations: self.state.evaluations,
            elapsed_s: self.elapsed(),
            seed: params.seed,
            stop_reason,
        };
        result.check_finite()?;
        Ok(result)
    }
}

/// The knee of a front sorted by the first objective: the point farthest
/// from the line through the two extreme points, in normalised coordinates.
pub fn knee_point(points: &[Point]) -> usize {
    if points.len() <= 2 {
        return 0;
    }
    let (lo0, hi0) = points.iter().fold((f64::INFINITY, f64::NEG_INFINITY), |(l, h), p| (l.min(p[0]), h.max(p[0])));
    let (lo1, hi1) = points.iter().fold((f64::INFINITY, f64::NEG_INFINITY), |(l, h), p| (l.min(p[1]), h.max(p[1])));
    let norm = |p: &Point| [(p[0] - lo0) / (hi0 - lo0).max(1e-12), (p[1] - lo1) / (hi1 - lo1).max(1e-12)];
    let a = norm(&points[0]);
    let b = norm(&points[points.len() - 1]);
    let (dx, dy) = (b[0] - a[0], b[1] - a[1]);
    let len = dx.hypot(dy).max(1e-12);
    (0..points.len())
        .max_by(|&i, &j| {
            let di = ((norm(&points[i])[0] - a[0]) * dy - (norm(&points[i])[1] - a[1]) * dx).abs() / len;
            let dj = ((norm(&points[j])[0] - a[0]) * dy - (norm(&points[j])[1] - a[1]) * dx).abs() / len;
            di.total_cmp(&dj).then(j.cmp(&i))
        })
        .unwrap_or(0)
}

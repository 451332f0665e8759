//! The two-objective GA: minimum J against maximum robustness, NSGA-II
//! selection (non-dominated sorting, crowding distance) with an external
//! archive that keeps every non-dominated schedule found: the paper's Pareto
//! preservation strategy. It runs on the shared [`Engine`] with the [`Nsga2`]
//! policy, and adds the final phase: Monte Carlo figures for every point of
//! the final front.

use serde::{Deserialize, Serialize};
use std::sync::atomic::AtomicBool;

use super::monte_carlo::{MonteCarloFigures, Perturbation, monte_carlo};
use super::pareto::{Archive, Point, crowding_distances, hypervolume, non_dominated_fronts};
pub use super::report::{FrontPoint, FrontSchedule, RobustResult};
use super::report::{ResultMode, best_index};
use super::slack::SlackMeter;
use crate::domain::checkpoint::{Checkpoint, CheckpointRef};
use crate::domain::interlock::monte_carlo::interlocked_figures;
use crate::domain::interlock::{DependencyGraph, Executor, InterlockError};
use crate::domain::layout::{Layout, WeldIndex};
use crate::domain::optimizer::engine::{Context, Engine, EngineState, Genome, Outcome, Policy};
pub use crate::domain::optimizer::engine::{NoObserver as NoRobustObserver, Observer};
use crate::domain::optimizer::operators::GaRng;
use crate::domain::optimizer::params::{Parameters, Robustness};
use crate::domain::optimizer::solver::{SolverError, StopReason};
use crate::domain::plan::Plan;
use crate::domain::simulator::Simulator;

/// Version of the serialised state: 2 added the final phase. The tail
/// swaps' weight, which robust runs never use, is added on resume to a state
/// written before it ([`Engine::resume`]).
pub const ROBUST_STATE_VERSION: u32 = 2;
/// First scenario number of the final front's Monte Carlo evaluation, apart
/// from the search's scenarios so the final figures are not fitted to them.
const FINAL_SCENARIOS: u64 = 1 << 40;
/// Probability of local search on an offspring. The makespan policy's 0.3
/// was measured here and shows no gain: slack fronts on trans-panel,
/// population 40, 60 generations, seeds 1–3, have hypervolumes 4.39 / 4.03 /
/// 4.18 × 10⁶ at 0.3 against 4.25 / 4.03 / 4.36 × 10⁶ at 0.2, and smaller fronts.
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

/// NSGA-II with an external archive of every non-dominated schedule found.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Nsga2;

/// What NSGA-II keeps besides the population.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Nsga2State {
    /// Every non-dominated schedule found.
    pub archive: Archive<RobustMember>,
    /// The hypervolume reference point, fixed at generation 0.
    pub reference: Point,
    /// The archive's hypervolume.
    pub hypervolume: f64,
    /// Once the search has ended: the final front's Monte Carlo phase so far.
    #[serde(default)]
    pub finals: Option<FinalPhase>,
}

/// The complete, serialisable state of a robust run.
pub type RobustState = EngineState<Nsga2>;
/// A robust run on one layout.
pub type RobustSolver<'l> = Engine<'l, Nsga2>;

impl RobustState {
    /// The archive's best schedule (see [`best_index`]): the fastest
    /// deadlock-free one, or the lowest-J one when none is deadlock-free.
    pub fn best(&self) -> Option<&RobustMember> {
        let items = || self.policy.archive.entries.iter().map(|e| &e.item);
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

/// Per-thread working memory.
pub struct Workspace<'a> {
    sim: Simulator<'a>,
    slack: SlackMeter<'a>,
    executor: Executor,
}

/// A dependency graph that cannot be built for a deadlock-free plan is an internal inconsistency.
fn interlock_error(e: InterlockError) -> SolverError {
    match e {
        InterlockError::Simulation(e) => SolverError::Simulation(e),
        other => SolverError::BadState(format!("cannot build the interlocks: {other}")),
    }
}

fn perturbation(params: &Parameters) -> Perturbation {
    Perturbation { distribution: params.robust.distribution, amount: params.robust.perturbation }
}

/// Offers a schedule to the archive.
fn offer(state: &mut Nsga2State, measure: Robustness, m: RobustMember) {
    let point = m.point(measure);
    state.archive.offer(point, m, |a, b| a.sequences == b.sequences);
}

impl Policy for Nsga2 {
    const VERSION: u32 = ROBUST_STATE_VERSION;
    const THREAD_NAME: &'static str = "weldpath-robust";
    type Member = RobustMember;
    type State = Nsga2State;
    type Record = RobustRecord;
    type Workspace<'a> = Workspace<'a>;

    fn workspace<'a>(ctx: &Context<'a>) -> Workspace<'a> {
        Workspace {
            sim: Simulator::new(ctx.layout, ctx.params.lambda),
            slack: SlackMeter::new(ctx.layout),
            executor: Executor::new(),
        }
    }

    /// Evaluates both objectives; returns the member and the simulations used.
    fn evaluate(ctx: &Context<'_>, ws: &mut Workspace<'_>, plan: Plan) -> Result<(RobustMember, u64), SolverError> {
        let lambda = ctx.params.lambda;
        let (out, robustness, used) = match ctx.params.robust.robustness {
            Robustness::Slack => {
                let (out, slack) = ws.slack.measure(&mut ws.sim, &plan)?;
                (out, slack, 1)
            }
            Robustness::MonteCarlo => {
                let samples = ctx.params.robust.mc_samples;
                let (out, f) =
                    monte_carlo(&mut ws.sim, &plan, perturbation(ctx.params), ctx.params.seed, 0, samples, ctx.stop)?;
                (out, f.objective(lambda), samples as u64 + 1)
            }
            Robustness::Interlocked => {
                let out = ws.sim.evaluate(&plan)?;
                if out.deadlocks > 0 {
                    // No interlocks exist for a plan that deadlocks nominally.
                    (out, out.objective + lambda, 1)
                } else {
                    let graph = DependencyGraph::build(&mut ws.sim, &plan).map_err(interlock_error)?;
                    let samples = ctx.params.robust.mc_samples;
                    let f = interlocked_figures(
                        &mut ws.executor,
                        &graph,
                        perturbation(ctx.params),
                        ctx.params.seed,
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

    fn objective(member: &RobustMember) -> f64 {
        member.objective
    }

    fn local_search_rate(_: &Layout) -> f64 {
        LS_RATE
    }

    /// Both go to the pool and the archive: a slower schedule may be the more robust.
    fn keep(original: RobustMember, improved: RobustMember, out: &mut Vec<RobustMember>) {
        out.push(original);
        out.push(improved);
    }

    fn start(params: &Parameters, members: Vec<RobustMember>) -> (Nsga2State, Vec<RobustMember>) {
        let measure = params.robust.robustness;
        let points: Vec<Point> = members.iter().map(|m| m.point(measure)).collect();
        let reference = [
            points.iter().map(|p| p[0]).fold(f64::NEG_INFINITY, f64::max),
            points.iter().map(|p| p[1]).fold(f64::NEG_INFINITY, f64::max),
        ];
        let mut state =
            Nsga2State { archive: Archive::new(params.robust.archive_size), reference, hypervolume: 0.0, finals: None };
        for m in &members {
            offer(&mut state, measure, m.clone());
        }
        let population = nsga_select(members, params.population, measure);
        state.hypervolume = hypervolume(&state.archive.points(), state.reference);
        (state, population)
    }

    fn absorb(state: &mut Nsga2State, params: &Parameters, pool: &mut Vec<RobustMember>, offspring: usize) {
        for m in &pool[offspring..] {
            offer(state, params.robust.robustness, m.clone());
        }
    }

    fn select(
        _: &mut Nsga2State,
        params: &Parameters,
        unique: Vec<RobustMember>,
        n: usize,
        _: &mut GaRng,
    ) -> Vec<RobustMember> {
        nsga_select(unique, n, params.robust.robustness)
    }

    /// Improvement is growth of the archive's hypervolume.
    fn settle(state: &mut Nsga2State, _: &mut [RobustMember]) -> bool {
        let hv = hypervolume(&state.archive.points(), state.reference);
        let grew = hv > state.hypervolume * (1.0 + 1e-12) + 1e-12;
        state.hypervolume = hv;
        grew
    }

    fn best_objective(state: &RobustState) -> f64 {
        state.policy.archive.entries.iter().map(|e| e.item.objective).fold(f64::INFINITY, f64::min)
    }

    fn record(state: &RobustState) -> RobustRecord {
        let archive = &state.policy.archive;
        let front: Vec<[f64; 2]> = archive.entries.iter().map(|e| [e.item.objective, e.item.robustness]).collect();
        let best_makespan =
            archive.entries.iter().filter(|e| e.item.deadlocks == 0).map(|e| e.item.makespan).reduce(f64::min);
        let js: Vec<f64> = state.population.iter().map(|m| m.objective).collect();
        RobustRecord {
            generation: state.generation,
            elapsed_s: state.elapsed_s,
            evaluations: state.evaluations,
            front,
            hypervolume: state.policy.hypervolume,
            best_makespan,
            best_objective: Self::best_objective(state),
            mean_objective: js.iter().sum::<f64>() / js.len().max(1) as f64,
            worst_objective: js.iter().copied().fold(f64::NEG_INFINITY, f64::max),
        }
    }

    fn kept(state: &Nsga2State) -> Vec<&RobustMember> {
        state.archive.entries.iter().map(|e| &e.item).collect()
    }

    fn ended(state: &Nsga2State) -> Option<StopReason> {
        state.finals.as_ref().map(|f| f.stop_reason)
    }

    fn finish(
        engine: &mut RobustSolver<'_>,
        reason: StopReason,
        observer: &mut dyn Observer<Nsga2>,
        stop: &AtomicBool,
    ) -> Result<(), SolverError> {
        engine.finish(reason, observer, stop)
    }

    type Result = RobustResult;

    /// Every front point is stored as a schedule; the best plan is the `fastest`'s.
    fn outcome(engine: &RobustSolver<'_>, reason: StopReason) -> Result<Outcome<RobustResult>, SolverError> {
        let result = engine.result(reason)?;
        Ok(Outcome { best: result.plan.clone(), schedules: engine.schedules(), result })
    }

    fn checkpoint(state: &RobustState) -> CheckpointRef<'_> {
        CheckpointRef::Robust(state)
    }

    fn from_checkpoint(checkpoint: Checkpoint) -> Option<RobustState> {
        match checkpoint {
            Checkpoint::Robust(state) => Some(state),
            Checkpoint::Makespan(_) => None,
        }
    }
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

impl RobustSolver<'_> {
    /// The archive's schedules in front order: by makespan, then J.
    fn front_members(&self) -> Vec<&RobustMember> {
        let mut entries: Vec<&RobustMember> = self.state.policy.archive.entries.iter().map(|e| &e.item).collect();
        entries.sort_by(|a, b| a.makespan.total_cmp(&b.makespan).then(a.objective.total_cmp(&b.objective)));
        entries
    }

    /// Whether the final phase has evaluated every point.
    pub fn is_finished(&self) -> bool {
        self.state.policy.finals.as_ref().is_some_and(|f| f.figures.len() == self.state.policy.archive.entries.len())
    }

    /// The final phase, after the search stopped for `search_stop`: gives
    /// each front point its Monte Carlo figures, as many points at a time as
    /// there are threads, telling `observer` after each batch so it can
    /// checkpoint. When `stop` is set it returns within a few scenarios with
    /// [`SolverError::Interrupted`], keeping the points already evaluated.
    pub fn finish(
        &mut self,
        search_stop: StopReason,
        observer: &mut dyn Observer<Nsga2>,
        stop: &AtomicBool,
    ) -> Result<(), SolverError> {
        self.state.policy.finals.get_or_insert_with(|| FinalPhase { stop_reason: search_stop, figures: Vec::new() });
        let batch = self.pool.as_ref().map_or(1, |p| p.current_num_threads()).max(1);
        while !self.is_finished() {
            let done = self.state.policy.finals.as_ref().map_or(0, |f| f.figures.len());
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
            if let Some(f) = self.state.policy.finals.as_mut() {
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
        observer: &mut dyn Observer<Nsga2>,
        cancel: &AtomicBool,
    ) -> Result<RobustResult, SolverError> {
        let reason = self.run_to_end(observer, cancel)?;
        self.result(reason)
    }

    /// The final front with its plans and the Monte Carlo figures the final
    /// phase has measured so far, in front order: the stored schedules.
    pub fn schedules(&self) -> Vec<FrontSchedule> {
        let measured: &[MonteCarloFigures] = self.state.policy.finals.as_ref().map_or(&[], |f| &f.figures);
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
        let hv = hypervolume(&self.state.policy.archive.points(), self.state.policy.reference);
        let result = RobustResult {
            mode: ResultMode::Robust,
            robustness: measure,
            front_size: schedules.len(),
            hypervolume: hv,
            reference: self.state.policy.reference,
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

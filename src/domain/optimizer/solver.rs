//! The makespan optimizer: the paper's genetic algorithm with ranking,
//! rank-based selection, order crossover, mutation and elitism, run on the
//! shared [`Engine`] with the [`Elitism`] policy.

use serde::{Deserialize, Serialize};

use super::bound::gap;
use super::breeding::{elites, rank_pick};
pub use super::engine::{Baseline, BaselineSource, Genome, NoObserver, Observer, SolverError, StopReason};
use super::engine::{Context, Engine, EngineState, Outcome, Policy};
use super::operators::GaRng;
use super::params::Parameters;
pub use super::report::{RobotResult, SolveResult};
use crate::domain::checkpoint::{Checkpoint, CheckpointRef};
use crate::domain::geometry::distance;
use crate::domain::layout::{Layout, WeldIndex};
use crate::domain::motion::{MotionKind, build_motions};
use crate::domain::plan::Plan;
use crate::domain::simulator::Simulator;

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

impl Genome for Member {
    fn sequences(&self) -> &[Vec<WeldIndex>] {
        &self.sequences
    }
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

/// Ranked elitism: the population is sorted by J; survivors are the best
/// tenth, then rank-based picks without replacement from the rest.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Elitism;

/// What elitism keeps besides the population.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ElitismState {
    /// The best individual found so far.
    pub best: Member,
}

/// The complete, serialisable state of a makespan run between generations.
pub type SolverState = EngineState<Elitism>;
/// A makespan run on one layout.
pub type Solver<'l> = Engine<'l, Elitism>;

/// Version of the serialised makespan state; bumped when its meaning
/// changes: 2 added the tail-swap operator and its weight, 3 its transfers
/// of a late weld to another robot, which change the search, 4 the restarts
/// of the population on a plateau ([`RESTART_AFTER`](super::engine::RESTART_AFTER)).
pub const STATE_VERSION: u32 = 4;

/// Sorts best first: by J, then makespan; stable, so ties keep their order.
fn rank(population: &mut [Member]) {
    population.sort_by(|a, b| a.objective.total_cmp(&b.objective).then(a.makespan.total_cmp(&b.makespan)));
}

impl Policy for Elitism {
    const VERSION: u32 = STATE_VERSION;
    const THREAD_NAME: &'static str = "weldpath-ga";
    type Member = Member;
    type State = ElitismState;
    type Record = GenerationRecord;
    type Workspace<'a> = Simulator<'a>;

    fn workspace<'a>(ctx: &Context<'a>) -> Simulator<'a> {
        Simulator::new(ctx.layout, ctx.params.lambda)
    }

    fn evaluate(_: &Context<'_>, sim: &mut Simulator<'_>, plan: Plan) -> Result<(Member, u64), SolverError> {
        let o = sim.evaluate(&plan)?;
        let m =
            Member { sequences: plan.sequences, objective: o.objective, makespan: o.makespan, deadlocks: o.deadlocks };
        Ok((m, 1))
    }

    const FOCUSED: bool = true;

    /// [`rank`] orders the population by J, then makespan.
    const RESTARTS: bool = true;

    fn simulated(plan: Plan, o: &crate::domain::simulator::Outcome) -> Option<Member> {
        Some(Member { sequences: plan.sequences, objective: o.objective, makespan: o.makespan, deadlocks: o.deadlocks })
    }

    fn objective(member: &Member) -> f64 {
        member.objective
    }

    /// 0.3 with interference (1.0 without, where the proxy is exact). The
    /// robust policy's 0.2 was measured here and loses: on trans-panel, 400
    /// generations, seeds 1–3, 0.2 ends at J 3 298.4 / 3 327.8 / 3 318.4
    /// against 3 296.6 / 3 327.8 / 3 296.6, and reaches J ≤ 3 300 in one seed
    /// of three (generation 370) against two (generations 255, 256).
    fn local_search_rate(layout: &Layout) -> f64 {
        if layout.interference.enabled { 0.3 } else { 1.0 }
    }

    /// The simulator decides: the improvement replaces the offspring only if its J is lower.
    fn keep(original: Member, improved: Member, out: &mut Vec<Member>) {
        out.push(if improved.objective < original.objective { improved } else { original });
    }

    fn start(_: &Parameters, mut members: Vec<Member>) -> (ElitismState, Vec<Member>) {
        rank(&mut members);
        (ElitismState { best: members[0].clone() }, members)
    }

    fn absorb(_: &mut ElitismState, _: &Parameters, pool: &mut Vec<Member>, _: usize) {
        rank(pool);
    }

    fn select(_: &mut ElitismState, _: &Parameters, mut unique: Vec<Member>, n: usize, rng: &mut GaRng) -> Vec<Member> {
        let elites = elites(n).min(unique.len());
        let mut next: Vec<Member> = unique.drain(..elites).collect();
        while next.len() < n && !unique.is_empty() {
            let i = rank_pick(unique.len(), rng);
            next.push(unique.remove(i));
        }
        next
    }

    fn settle(state: &mut ElitismState, population: &mut [Member]) -> bool {
        rank(population);
        let best = state.best.objective;
        let improved = population[0].objective < best - 1e-9 * best.abs().max(1.0);
        if improved {
            state.best = population[0].clone();
        }
        improved
    }

    fn best_objective(state: &SolverState) -> f64 {
        state.policy.best.objective
    }

    fn record(state: &SolverState) -> GenerationRecord {
        let ranked: Vec<f64> = state.population.iter().map(|m| m.objective).collect();
        let mean = ranked.iter().sum::<f64>() / ranked.len().max(1) as f64;
        let worst = ranked.last().copied().unwrap_or(f64::NAN);
        let best = &state.policy.best;
        GenerationRecord {
            generation: state.generation,
            elapsed_s: state.elapsed_s,
            evaluations: state.evaluations,
            best_objective: best.objective,
            best_makespan: best.makespan,
            best_deadlocks: best.deadlocks,
            mean_objective: mean,
            worst_objective: worst,
            ranked,
        }
    }

    fn kept(state: &ElitismState) -> Vec<&Member> {
        vec![&state.best]
    }

    type Result = SolveResult;

    fn outcome(engine: &Solver<'_>, reason: StopReason) -> Result<Outcome<SolveResult>, SolverError> {
        let result = engine.result(reason)?;
        Ok(Outcome { best: Some(result.plan.clone()), result, schedules: Vec::new() })
    }

    fn checkpoint(state: &SolverState) -> CheckpointRef<'_> {
        CheckpointRef::Makespan(state)
    }

    fn from_checkpoint(checkpoint: Checkpoint) -> Option<SolverState> {
        match checkpoint {
            Checkpoint::Makespan(state) => Some(state),
            Checkpoint::Robust(_) => None,
        }
    }
}

impl Solver<'_> {
    /// The result for the best plan so far.
    pub fn result(&self, stop_reason: StopReason) -> Result<SolveResult, SolverError> {
        let plan = self.state.policy.best.plan();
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
            incremental_evaluations: self.state.incremental_evaluations,
            abandoned_evaluations: self.state.abandoned_evaluations,
            screened_candidates: self.state.screened_candidates,
            restarts: self.state.restarts,
            elapsed_s: self.elapsed(),
            seed: self.state.parameters.seed,
            stop_reason,
            plan: plan.document(layout),
            robots,
            replan: None,
        };
        result.check_finite()?;
        Ok(result)
    }
}

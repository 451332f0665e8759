//! The bottleneck search: a short ruin-and-recreate descent from one plan,
//! scored by the exact simulator.
//!
//! Each round of a ruin search ([`Moves::Ruin`]) removes strings around a
//! weld of the bottleneck robot (the one whose completion is the makespan in
//! the simulated run), or, while the run has deadlocks and λ > 0, around a
//! weld that a robot of a deadlock was attempting (each costs λ, far more
//! than the makespan can gain), and reinserts them
//! by regret on the proxy ([`Ruin`]). Of [`SCREEN`] such candidates, the one
//! whose touched robots have the shortest longest proxy route is kept, and it
//! is simulated only when that route is not much longer than before: the
//! proxy screens, the simulator decides. A candidate leaves every untouched
//! robot's sequence as it was and each touched one's prefix up to its first
//! change, so it is simulated from the current plan's recorded run
//! ([`Simulator::evaluate_from`]). A candidate is kept when it lowers J, or
//! keeps J and lowers the sum of the robots' completions, which frees the
//! neighbours of the bottleneck for the next round.
//!
//! A search of tail moves ([`Moves::TailMoves`]) instead takes a weld of the
//! last [`TAIL_SHARE`] of the bottleneck robot's sequence each round, and
//! either swaps it with another of them or, in [`TAIL_TRANSFER`] of the
//! rounds, moves it to the tail of another robot that can do it. Its runs
//! resume where those late welds begin, so each costs a fraction of a
//! ruin's: on trans-panel's 30 s plan about 3.4 µs, against 5 µs to build a
//! ruin's candidates and 10 µs to simulate one.

use rand::RngExt;

use super::operators::{GaRng, assignment};
use super::proxy::Proxy;
use super::recordings::Recordings;
use super::ruin::{Recreation, Ruin};
use crate::domain::layout::{Layout, RobotIndex, WeldIndex};
use crate::domain::plan::Plan;
use crate::domain::simulator::{Outcome, RobotOutcome, SimulationError, Simulator, Snapshots};

/// Candidates built per round; the proxy picks one to simulate.
pub const SCREEN: usize = 3;
/// A candidate is simulated when its touched robots' longest proxy route is
/// at most this factor of what they had. On C15R4 (60 robots, seed 1, one
/// thread, 30 s) 1.02 ended at 5 779.2 (two deadlocks left) and 1.0 at
/// 3 741.7: the simulations saved go to candidates that can win.
pub const SCREEN_SLACK: f64 = 1.0;

/// What a round of the search tries.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Moves {
    /// A ruin of strings of about this many welds around a weld of the
    /// bottleneck robot, and regret reinsertion ([`Ruin`]).
    Ruin(usize),
    /// A swap of two late welds of the bottleneck robot ([`TAIL_SHARE`]),
    /// or a transfer of one of them to the tail of another robot
    /// ([`TAIL_TRANSFER`]).
    TailMoves,
}

/// The share of the bottleneck robot's sequence, from its end, that a tail
/// move ([`Moves::TailMoves`]) takes its welds from (at least two welds), and
/// of the other robot's, from its end, where a transfer puts its weld.
pub const TAIL_SHARE: f64 = 0.3;

/// The share of a tail search's rounds that move a late weld of the
/// bottleneck robot to another robot instead of swapping two
/// ([`Moves::TailMoves`]). On trans-panel (seeds 1–24, one thread, 10 s, two
/// runs at a time) 0.5 reached 3 300 s in 22 runs and swaps alone in 19;
/// over seeds 1–12, 0.25 reached it in 10. The runs that miss it stop at
/// plans such as 3 327.8 s, which differ from the best one in which robots
/// do some shared welds, and the transfers leave them more often.
pub const TAIL_TRANSFER: f64 = 0.5;

/// How many welds at the end of a sequence of `len` a tail move picks from.
pub fn tail_len(len: usize) -> usize {
    ((len as f64 * TAIL_SHARE).ceil() as usize).max(2).min(len)
}

/// Whether the proxy screens a candidate out: its touched robots' longest
/// proxy route `after` is longer than `before`, theirs in the current plan,
/// times [`SCREEN_SLACK`]. Up to a relative 10⁻⁹: a robot that leaves every
/// weld from its service position takes as long for its welds in any order
/// after the first, and only the rounding of the sums of its legs differs.
pub fn screened_out(after: f64, before: f64) -> bool {
    after > before * SCREEN_SLACK * (1.0 + 1e-9)
}

/// The simulations a search used.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct Simulations {
    /// Runs from the start.
    pub full: u64,
    /// Runs resumed from a recorded run.
    pub incremental: u64,
    /// Candidates the proxy screened out.
    pub screened: u64,
    /// Of the runs, those abandoned once the candidate's J was certain to
    /// exceed the current plan's.
    pub abandoned: u64,
}

impl Simulations {
    /// Counts a run that resumed `resumed_at` events into a recorded one
    /// (0: from the start).
    fn count(&mut self, resumed_at: u64) {
        if resumed_at > 0 {
            self.incremental += 1;
        } else {
            self.full += 1;
        }
    }
}

/// Where a search ended.
#[derive(Debug, Clone, PartialEq)]
pub struct Focused {
    /// The best plan found (the start plan if nothing beat it).
    pub plan: Plan,
    /// Its simulation.
    pub outcome: Outcome,
    /// J of the start plan.
    pub start_objective: f64,
    /// The simulations used.
    pub simulations: Simulations,
}

/// Working memory of the bottleneck search, one per thread.
pub struct Focus<'a> {
    layout: &'a Layout,
    proxy: &'a Proxy,
    ruin: &'a Ruin,
    /// The recorded runs of the plans searches ended at, shared by the
    /// threads: a search starting from one of them does not simulate it.
    recordings: &'a Recordings,
    sim: Simulator<'a>,
    /// The run of the current plan.
    recorded: Snapshots,
    /// Once the search has moved on from its start plan: that plan, its
    /// robot figures and its run, to leave on the shelf with the end plan's.
    /// The start plan stays in the population, and later searches start from
    /// it again; without its recording each would simulate it anew.
    start_plan: Plan,
    start_robots: Vec<RobotOutcome>,
    start_recorded: Snapshots,
    /// The current plan's robot figures.
    current_robots: Vec<RobotOutcome>,
    touched: Vec<RobotIndex>,
    deadlocked: Vec<WeldIndex>,
    removed: Vec<WeldIndex>,
    recreation: Recreation,
    /// The candidate being built and the round's pick so far, kept for their buffers.
    candidate: Plan,
    picked: Plan,
    /// Each robot's proxy time in the current plan, NaN until asked for.
    current_times: Vec<f64>,
}

/// J, then the sum of completions: the order in which a candidate must improve.
fn key(outcome: &Outcome, robots: &[RobotOutcome]) -> (f64, f64) {
    (outcome.objective, robots.iter().map(|r| r.completion).sum())
}

/// The robot whose completion is latest (the first of equals).
pub fn bottleneck(robots: &[RobotOutcome]) -> RobotIndex {
    let mut best = 0;
    for (r, o) in robots.iter().enumerate() {
        if o.completion > robots[best].completion {
            best = r;
        }
    }
    best
}

impl<'a> Focus<'a> {
    /// A search on `layout` with deadlock penalty `lambda`, which takes the
    /// recordings of its start plans from `recordings` where it can and
    /// leaves those of its end plans there.
    pub fn new(
        layout: &'a Layout,
        proxy: &'a Proxy,
        ruin: &'a Ruin,
        recordings: &'a Recordings,
        lambda: f64,
    ) -> Focus<'a> {
        Focus {
            layout,
            proxy,
            ruin,
            recordings,
            sim: Simulator::new(layout, lambda),
            recorded: recordings.lend(),
            start_plan: Plan::empty(0),
            start_robots: Vec::new(),
            start_recorded: recordings.lend(),
            current_robots: Vec::new(),
            touched: Vec::new(),
            deadlocked: Vec::new(),
            removed: Vec::new(),
            recreation: Recreation::default(),
            candidate: Plan::empty(0),
            picked: Plan::empty(0),
            current_times: Vec::new(),
        }
    }

    /// The longest proxy route among the touched robots of `plan`.
    fn touched_time(&self, plan: &Plan) -> f64 {
        self.touched.iter().map(|&r| self.proxy.route_time(r, &plan.sequences[r])).fold(0.0, f64::max)
    }

    /// The longest proxy route among the touched robots of `current`, whose
    /// robots' times `current_times` holds where known.
    fn touched_time_of_current(&mut self, current: &Plan) -> f64 {
        let mut longest = 0.0;
        for &r in &self.touched {
            if self.current_times[r].is_nan() {
                self.current_times[r] = self.proxy.route_time(r, &current.sequences[r]);
            }
            longest = f64::max(longest, self.current_times[r]);
        }
        longest
    }

    /// Builds [`SCREEN`] candidates from `current` by ruin of strings of
    /// about `average` welds around a weld of robot `neck` (or, while the
    /// run has deadlocks and λ > 0, of a deadlock) and regret reinsertion,
    /// leaves the one the proxy picks in `self.picked` and, unless the screen
    /// refuses it, simulates it within `bound`.
    #[allow(clippy::too_many_arguments)]
    fn ruin_round(
        &mut self,
        current: &Plan,
        neck: RobotIndex,
        owner: &[RobotIndex],
        average: usize,
        bound: f64,
        sims: &mut Simulations,
        rng: &mut GaRng,
    ) -> Result<Option<Outcome>, SimulationError> {
        self.deadlocked.clear();
        if self.sim.lambda() > 0.0 {
            self.deadlocked.extend(self.recorded.deadlocked_welds());
        }
        // The pick's touched robots' longest proxy route, after and before.
        let mut pick: Option<(f64, f64)> = None;
        for _ in 0..SCREEN {
            let seed = if self.deadlocked.is_empty() {
                let seq = &current.sequences[neck];
                seq[rng.random_range(0..seq.len())]
            } else {
                self.deadlocked[rng.random_range(0..self.deadlocked.len())]
            };
            self.candidate.sequences.clone_from(&current.sequences);
            let candidate = &mut self.candidate;
            self.ruin.ruin(candidate, owner, seed, average, &mut self.removed, &mut self.touched, rng);
            self.ruin.recreate(
                self.layout,
                self.proxy,
                candidate,
                &mut self.removed,
                &mut self.touched,
                &mut self.recreation,
                rng,
            );
            let before = self.touched_time_of_current(current);
            let after = self.touched_time(&self.candidate);
            if pick.is_none_or(|(a, b)| after / before < a / b) {
                pick = Some((after, before));
                std::mem::swap(&mut self.candidate, &mut self.picked);
            }
        }
        match pick {
            Some((after, before)) if !screened_out(after, before) && self.picked != *current => {
                self.try_picked(current, bound, sims)
            }
            _ => {
                sims.screened += 1;
                Ok(None)
            }
        }
    }

    /// One round of a tail search from `current`: a weld of the last
    /// [`TAIL_SHARE`] of robot `neck`'s sequence is, in [`TAIL_TRANSFER`] of
    /// the rounds, moved to the tail of another robot that can do it
    /// ([`Focus::tail_transfer`]), else swapped with another weld of that
    /// tail. The result is left in `self.picked` and, unless the proxy finds
    /// the longer route of the robots it changes longer than before,
    /// simulated within `bound`. Its run resumes late, so it costs a fraction
    /// of a ruin's.
    fn tail_round(
        &mut self,
        current: &Plan,
        neck: RobotIndex,
        bound: f64,
        sims: &mut Simulations,
        rng: &mut GaRng,
    ) -> Result<Option<Outcome>, SimulationError> {
        let len = current.sequences[neck].len();
        let tail = tail_len(len);
        if tail < 2 {
            return Ok(None);
        }
        let i = rng.random_range(len - tail..len);
        let to = if rng.random_bool(TAIL_TRANSFER) { self.tail_transfer(current, neck, i, rng) } else { None };
        self.picked.sequences.clone_from(&current.sequences);
        let other = match to {
            Some((other, at)) => {
                let w = self.picked.sequences[neck].remove(i);
                self.picked.sequences[other].insert(at, w);
                Some(other)
            }
            None => {
                let mut j = rng.random_range(len - tail..len - 1);
                if j >= i {
                    j += 1;
                }
                self.picked.sequences[neck].swap(i, j);
                None
            }
        };
        let (mut before, mut after) = (0.0, 0.0);
        for r in std::iter::once(neck).chain(other) {
            if self.current_times[r].is_nan() {
                self.current_times[r] = self.proxy.route_time(r, &current.sequences[r]);
            }
            before = f64::max(before, self.current_times[r]);
            after = f64::max(after, self.proxy.route_time(r, &self.picked.sequences[r]));
        }
        if screened_out(after, before) {
            sims.screened += 1;
            return Ok(None);
        }
        self.try_picked(current, bound, sims)
    }

    /// Where a tail round moves weld `i` of robot `neck`'s sequence in
    /// `current`: another robot that can do the weld, drawn uniformly, and a
    /// position in the last [`TAIL_SHARE`] of its sequence or after it
    /// (`None` when no other robot can do it).
    fn tail_transfer(
        &self,
        current: &Plan,
        neck: RobotIndex,
        i: usize,
        rng: &mut GaRng,
    ) -> Option<(RobotIndex, usize)> {
        let candidates = self.layout.welds[current.sequences[neck][i]].candidates();
        if candidates.len() < 2 {
            return None;
        }
        // Uniform among the others: the bottleneck robot, drawn, stands for the last.
        let mut k = rng.random_range(0..candidates.len() - 1);
        if candidates[k] == neck {
            k = candidates.len() - 1;
        }
        let other = candidates[k];
        let len = current.sequences[other].len();
        Some((other, rng.random_range(len - tail_len(len)..=len)))
    }

    /// Simulates `self.picked` from the run of `current`, giving up once its
    /// J must exceed `bound`: its outcome, or `None` when it gave up.
    fn try_picked(
        &mut self,
        current: &Plan,
        bound: f64,
        sims: &mut Simulations,
    ) -> Result<Option<Outcome>, SimulationError> {
        debug_assert!(self.picked != *current);
        let run = self.sim.evaluate_from_within(&self.picked, &self.recorded, bound)?;
        sims.count(self.sim.last_resumed_at());
        if run.is_none() {
            sims.abandoned += 1;
        }
        Ok(run)
    }

    /// Makes `self.picked`, whose run the simulator finished last, the
    /// current plan, and records its run.
    fn move_to_picked(
        &mut self,
        current: &mut Plan,
        start_kept: &mut bool,
        sims: &mut Simulations,
    ) -> Result<(), SimulationError> {
        let first_move = !*start_kept && self.recordings.would_keep(&self.recorded);
        if first_move {
            std::mem::swap(&mut self.start_robots, &mut self.current_robots);
        }
        self.current_robots.clear();
        self.current_robots.extend_from_slice(self.sim.robot_outcomes());
        std::mem::swap(current, &mut self.picked);
        self.current_times.fill(f64::NAN);
        // Recorded from where its run first differs from the last plan's,
        // over that recording, or, the first time, beside the start plan's,
        // which is kept.
        if first_move {
            self.sim.evaluate_recording_from(current, &self.recorded, &mut self.start_recorded)?;
            std::mem::swap(&mut self.recorded, &mut self.start_recorded);
            self.start_plan.sequences.clone_from(&self.picked.sequences);
            *start_kept = true;
        } else {
            self.sim.evaluate_recording(current, &mut self.recorded)?;
        }
        sims.count(self.sim.last_resumed_at());
        Ok(())
    }

    /// Runs `rounds` rounds of `moves` from `plan`.
    pub fn improve(
        &mut self,
        plan: Plan,
        moves: Moves,
        rounds: usize,
        rng: &mut GaRng,
    ) -> Result<Focused, SimulationError> {
        let welds = self.layout.welds.len();
        // The start plan's recording is one left by an earlier search, or
        // resumes from this worker's last one where it can, but counts as a
        // full run: which plans a worker saw before depends on the threads,
        // and the counts must not.
        let mut sims = Simulations { full: 1, ..Simulations::default() };
        let mut current = plan;
        let mut outcome = match self.recordings.take(&current, &mut self.recorded) {
            Some((outcome, robots)) => {
                self.current_robots = robots;
                outcome
            }
            None => {
                let outcome = self.sim.evaluate_recording(&current, &mut self.recorded)?;
                self.current_robots.clear();
                self.current_robots.extend_from_slice(self.sim.robot_outcomes());
                outcome
            }
        };
        let start_objective = outcome.objective;
        let start_outcome = outcome;
        // Whether `start_plan` and its figures and run are kept.
        let mut start_kept = false;
        let mut best_key = key(&outcome, &self.current_robots);
        let mut neck = bottleneck(&self.current_robots);
        // Which robot does each weld, for the ruins (a swap changes none).
        let mut owner = match moves {
            Moves::Ruin(_) => assignment(&current, welds),
            Moves::TailMoves => Vec::new(),
        };
        self.current_times.clear();
        self.current_times.resize(current.sequences.len(), f64::NAN);
        for _ in 0..rounds {
            if current.sequences[neck].is_empty() {
                break;
            }
            // The round's candidate is left in `self.picked`.
            let run = match moves {
                Moves::Ruin(average) => self.ruin_round(&current, neck, &owner, average, best_key.0, &mut sims, rng)?,
                Moves::TailMoves => self.tail_round(&current, neck, best_key.0, &mut sims, rng)?,
            };
            let Some(o) = run else { continue };
            let k = key(&o, self.sim.robot_outcomes());
            if k < best_key {
                best_key = k;
                outcome = o;
                self.move_to_picked(&mut current, &mut start_kept, &mut sims)?;
                neck = bottleneck(&self.current_robots);
                if let Moves::Ruin(_) = moves {
                    owner = assignment(&current, welds);
                }
            }
        }
        // The recording is of the plan accepted last, or of the start plan.
        if start_kept {
            self.recordings.put(&self.start_plan, start_outcome, &self.start_robots, &mut self.start_recorded);
        }
        self.recordings.put(&current, outcome, &self.current_robots, &mut self.recorded);
        Ok(Focused { plan: current, outcome, start_objective, simulations: sims })
    }
}

impl Drop for Focus<'_> {
    /// Gives the recording buffers back for the next search.
    fn drop(&mut self) {
        self.recordings.give_back(std::mem::take(&mut self.recorded));
        self.recordings.give_back(std::mem::take(&mut self.start_recorded));
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::domain::examples::example;
    use rand::SeedableRng;

    #[test]
    fn the_search_never_worsens_and_reports_the_simulated_outcome() {
        let (layout, naive) = example("trans-panel.json", "trans-panel.plan.json");
        let proxy = Proxy::new(&layout);
        let ruin = Ruin::new(&layout);
        let none = Recordings::new(0, 0);
        let mut focus = Focus::new(&layout, &proxy, &ruin, &none, 0.0);
        let mut rng = GaRng::seed_from_u64(2);
        let mut plan = naive;
        let mut improved = false;
        let mut incremental = 0;
        for _ in 0..10 {
            let found = focus.improve(plan, Moves::Ruin(8), 10, &mut rng).unwrap();
            found.plan.validate(&layout).unwrap();
            assert!(found.outcome.objective <= found.start_objective);
            improved |= found.outcome.objective < found.start_objective;
            incremental += found.simulations.incremental;
            let again = Simulator::new(&layout, 0.0).evaluate(&found.plan).unwrap();
            assert_eq!(again, found.outcome);
            plan = found.plan;
        }
        assert!(improved, "ten descents from the naive plan found nothing better");
        assert!(incremental > 0, "no candidate resumed a recorded run");
    }

    /// One round of tail moves either swaps two welds of the bottleneck
    /// robot's last [`TAIL_SHARE`] or moves one of them into the last
    /// [`TAIL_SHARE`] of another robot that can do it, and keeps the change
    /// only when it is better; both kinds are kept in 60 rounds, and many
    /// rounds shorten the naive plan.
    #[test]
    fn a_tail_round_swaps_two_late_welds_of_the_bottleneck_robot_or_moves_one_to_another() {
        let (layout, naive) = example("trans-panel.json", "trans-panel.plan.json");
        let proxy = Proxy::new(&layout);
        let ruin = Ruin::new(&layout);
        let none = Recordings::new(0, 0);
        let mut sim = Simulator::new(&layout, crate::domain::simulator::DEFAULT_LAMBDA);
        let mut focus = Focus::new(&layout, &proxy, &ruin, &none, crate::domain::simulator::DEFAULT_LAMBDA);
        let mut rng = GaRng::seed_from_u64(4);
        let (mut plan, mut swaps, mut transfers, mut incremental) = (naive.clone(), 0, 0, 0);
        let late = |i: usize, len: usize| i >= len - tail_len(len);
        for _ in 0..60 {
            let before = sim.evaluate(&plan).unwrap();
            let neck = bottleneck(sim.robot_outcomes());
            let found = focus.improve(plan.clone(), Moves::TailMoves, 1, &mut rng).unwrap();
            assert_eq!(found.start_objective, before.objective);
            assert_eq!(found.outcome, sim.evaluate(&found.plan).unwrap());
            assert!(found.outcome.objective <= before.objective);
            incremental += found.simulations.incremental;
            let changed: Vec<usize> =
                (0..plan.sequences.len()).filter(|&r| plan.sequences[r] != found.plan.sequences[r]).collect();
            match changed[..] {
                [] => {}
                [r] => {
                    assert_eq!(r, neck, "only the bottleneck robot {neck} swaps");
                    let (a, b) = (&plan.sequences[r], &found.plan.sequences[r]);
                    let differ: Vec<usize> = (0..a.len()).filter(|&i| a[i] != b[i]).collect();
                    let [i, j] = differ[..] else { panic!("robot {r}: positions {differ:?} changed") };
                    assert!(late(i, a.len()), "robot {r}: {i} of {} is not late", a.len());
                    assert_eq!((a[i], a[j]), (b[j], b[i]));
                    swaps += 1;
                }
                [_, _] => {
                    let other = if changed[0] == neck { changed[1] } else { changed[0] };
                    assert!(changed.contains(&neck), "robots {changed:?} changed, not the bottleneck {neck}");
                    let (a, b) = (&plan.sequences[neck], &found.plan.sequences[neck]);
                    let i = (0..b.len()).find(|&i| a[i] != b[i]).unwrap_or(b.len());
                    assert!(late(i, a.len()), "weld {i} of {} is not late", a.len());
                    assert_eq!([&a[..i], &a[i + 1..]].concat(), *b, "the bottleneck robot loses one weld");
                    let w = a[i];
                    assert!(layout.welds[w].candidates().contains(&other));
                    let (c, d) = (&plan.sequences[other], &found.plan.sequences[other]);
                    let at = d.iter().position(|&x| x == w).expect("the other robot does the weld");
                    assert!(at >= c.len() - tail_len(c.len()), "inserted at {at} of {}", c.len());
                    assert_eq!([&d[..at], &d[at + 1..]].concat(), *c, "robot {other} gains only that weld");
                    transfers += 1;
                }
                _ => panic!("robots {changed:?} changed"),
            }
            plan = found.plan;
        }
        assert!(
            swaps > 0 && transfers > 0 && incremental > 0,
            "{swaps} swaps, {transfers} transfers kept, {incremental} resumed runs"
        );
        let fixed = focus.improve(naive, Moves::TailMoves, 200, &mut GaRng::seed_from_u64(1)).unwrap();
        assert!(fixed.outcome.objective < fixed.start_objective - 1.0, "{fixed:?}");
    }

    #[test]
    fn the_tail_takes_a_share_of_the_sequence_and_at_least_two_welds() {
        assert_eq!(tail_len(0), 0);
        assert_eq!(tail_len(1), 1);
        assert_eq!(tail_len(2), 2);
        assert_eq!(tail_len(5), 2);
        assert_eq!(tail_len(10), 3);
        assert_eq!(tail_len(23), 7);
    }

    /// On trans-panel, a robot's welds after its first in reverse order take
    /// exactly as long on the proxy, but the sum of the legs can round the
    /// other way; such a candidate must not be screened out for that.
    #[test]
    fn routes_that_differ_only_by_rounding_pass_the_screen() {
        let (layout, naive) = example("trans-panel.json", "trans-panel.plan.json");
        let proxy = Proxy::new(&layout);
        let mut rounded = 0;
        for (r, seq) in naive.sequences.iter().enumerate() {
            assert!(proxy.leaves_from_service(r));
            let mut other = seq.clone();
            other[1..].reverse();
            let (before, after) = (proxy.route_time(r, seq), proxy.route_time(r, &other));
            assert!((after - before).abs() <= 1e-9 * before, "robot {r}: {after} vs {before}");
            rounded += usize::from(after > before);
            assert!(!screened_out(after, before), "robot {r}: {after} vs {before}");
            assert!(screened_out(before * 1.001, before));
        }
        assert!(rounded > 0, "no reversed route rounded longer");
    }

    #[test]
    fn the_search_goes_for_the_deadlocks_first() {
        let (layout, plan) = example("tiny-deadlock.json", "tiny-deadlock.plan.json");
        let proxy = Proxy::new(&layout);
        let ruin = Ruin::new(&layout);
        let none = Recordings::new(0, 0);
        let mut sim = Simulator::new(&layout, crate::domain::simulator::DEFAULT_LAMBDA);
        let mut recorded = Snapshots::new();
        let o = sim.evaluate_recording(&plan, &mut recorded).unwrap();
        assert!(o.deadlocks > 0);
        let welds: Vec<WeldIndex> = recorded.deadlocked_welds().collect();
        assert!(!welds.is_empty() && welds.iter().all(|&w| w < layout.welds.len()), "{welds:?}");
        let mut focus = Focus::new(&layout, &proxy, &ruin, &none, crate::domain::simulator::DEFAULT_LAMBDA);
        let found = focus.improve(plan, Moves::Ruin(2), 20, &mut GaRng::seed_from_u64(3)).unwrap();
        assert_eq!(found.outcome.deadlocks, 0, "{:?}", found.plan);
        // A run without deadlocks records none.
        sim.evaluate_recording(&found.plan, &mut recorded).unwrap();
        assert_eq!(recorded.deadlocked_welds().count(), 0);
    }

    #[test]
    fn the_same_generator_gives_the_same_search() {
        let (layout, naive) = example("trans-panel.json", "trans-panel.plan.json");
        let proxy = Proxy::new(&layout);
        let ruin = Ruin::new(&layout);
        let none = Recordings::new(0, 0);
        let run = || {
            let mut focus = Focus::new(&layout, &proxy, &ruin, &none, 0.0);
            focus.improve(naive.clone(), Moves::Ruin(10), 8, &mut GaRng::seed_from_u64(7)).unwrap()
        };
        assert_eq!(run(), run());
    }

    #[test]
    fn a_search_that_kept_its_buffers_searches_as_a_new_one() {
        // The buffers a search keeps between calls (candidate plans, proxy
        // times, legs, slots) carry nothing from one call into the next.
        let (layout, naive) = example("trans-panel.json", "trans-panel.plan.json");
        let proxy = Proxy::new(&layout);
        let ruin = Ruin::new(&layout);
        let none = Recordings::new(0, 0);
        let mut used = Focus::new(&layout, &proxy, &ruin, &none, 0.0);
        let other = used.improve(naive.clone(), Moves::Ruin(12), 20, &mut GaRng::seed_from_u64(5)).unwrap();
        assert_ne!(other.plan, naive);
        let again = used.improve(naive.clone(), Moves::Ruin(10), 8, &mut GaRng::seed_from_u64(7)).unwrap();
        let fresh = Focus::new(&layout, &proxy, &ruin, &none, 0.0)
            .improve(naive, Moves::Ruin(10), 8, &mut GaRng::seed_from_u64(7))
            .unwrap();
        assert_eq!(again, fresh);
    }

    #[test]
    fn a_search_from_a_plan_on_the_shelf_searches_as_one_that_simulates_it() {
        let (layout, naive) = example("trans-panel.json", "trans-panel.plan.json");
        let proxy = Proxy::new(&layout);
        let ruin = Ruin::new(&layout);
        let none = Recordings::new(0, 0);
        // Room for every plan put: nothing is evicted.
        let shelf = Recordings::new(8, usize::MAX);
        let mut shelved = Focus::new(&layout, &proxy, &ruin, &shelf, 0.0);
        let mut fresh = Focus::new(&layout, &proxy, &ruin, &none, 0.0);
        let mut plan = naive;
        let mut moved_from = None;
        for seed in 0..6 {
            let found = shelved.improve(plan.clone(), Moves::Ruin(10), 8, &mut GaRng::seed_from_u64(seed)).unwrap();
            let again = fresh.improve(plan.clone(), Moves::Ruin(10), 8, &mut GaRng::seed_from_u64(seed)).unwrap();
            assert_eq!(found, again, "search {seed}");
            assert_eq!(shelf.hits(), seed, "every search but the first starts from the last one's end");
            if found.plan != plan {
                moved_from = Some(plan);
            }
            plan = found.plan;
        }
        assert!(none.is_empty());
        // A search that moved on left its start plan's recording too: a
        // search from that plan finds it, and searches as one without it.
        let start = moved_from.expect("no search moved on from its start plan");
        let found = shelved.improve(start.clone(), Moves::Ruin(10), 8, &mut GaRng::seed_from_u64(9)).unwrap();
        assert_eq!(shelf.hits(), 6);
        assert_eq!(found, fresh.improve(start, Moves::Ruin(10), 8, &mut GaRng::seed_from_u64(9)).unwrap());
    }

    /// A search made for the next generation gets the recording buffers of
    /// the last one, and searches as one with new buffers.
    #[test]
    fn a_search_gives_its_recording_buffers_to_the_next() {
        let (layout, naive) = example("trans-panel.json", "trans-panel.plan.json");
        let proxy = Proxy::new(&layout);
        let ruin = Ruin::new(&layout);
        let none = Recordings::new(0, 0);
        let found = Focus::new(&layout, &proxy, &ruin, &none, 0.0)
            .improve(naive.clone(), Moves::Ruin(10), 8, &mut GaRng::seed_from_u64(3))
            .unwrap();
        assert!(found.plan != naive, "the search found nothing better");
        // The shelf holds no recording, but the two buffers of the search,
        // one with the run it recorded last (the other is for a start plan's
        // run, which a shelf without room does not take).
        assert!(none.is_empty());
        let lent = [none.lend(), none.lend()];
        assert_eq!(lent.iter().filter(|s| !s.is_empty()).count(), 1, "a search's buffers were not given back");
        assert!(none.lend().is_empty() && none.lend().footprint() == Snapshots::new().footprint());
        lent.into_iter().for_each(|s| none.give_back(s));
        let again = Focus::new(&layout, &proxy, &ruin, &none, 0.0)
            .improve(naive.clone(), Moves::Ruin(10), 8, &mut GaRng::seed_from_u64(3))
            .unwrap();
        assert_eq!(again, found);
        let empty = Recordings::new(0, 0);
        let fresh = Focus::new(&layout, &proxy, &ruin, &empty, 0.0)
            .improve(naive, Moves::Ruin(10), 8, &mut GaRng::seed_from_u64(3))
            .unwrap();
        assert_eq!(fresh, found);
    }
}

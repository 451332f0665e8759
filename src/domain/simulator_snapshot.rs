//! Incremental evaluation: a parent plan's run kept as snapshots, and a
//! child plan simulated from the latest snapshot before its run can first
//! differ from the parent's.
//!
//! A run first diverges at the first *attempt* (not start) of a changed
//! motion, and a robot whose sequence got longer or shorter already differs
//! when it starts its last unchanged motion (its queue entry or its finish
//! depends on what follows). So for every changed robot k, with s_k its first
//! differing motion, the child's run equals the parent's up to the first
//! attempt of motion s_k − 1: every event before it handles unchanged motions
//! on unchanged states. The child resumes from the latest snapshot taken no
//! later than the earliest of those attempts; a robot whose first motion
//! changed (or who gains or loses all its welds) means a full run.
//!
//! A snapshot holds the queue, the insertion counter, every robot's state
//! (its waits included) and the counts; one is taken every
//! [`default_interval`] events: max(16, n²/16) for n robots.

use super::{
    Cursor, Layout, Motion, NoRecord, Outcome, Plan, Recorder, RobotIndex, RobotState, SimulationError, Simulator,
    StartQueue, Step, WeldIndex,
};

/// Events between snapshots for `robots` robots unless a recording is given
/// its own: max(16, n²/16). A snapshot copies n robot states, and a run has
/// about n times a robot's motions of events, so the bytes of a recording's
/// snapshots grow with n²/interval: with the interval growing as n², a
/// recording of a 60-robot cell is not 9.3 times that of a 10-robot one but
/// 2.5 times (both from 16 events at 10 robots), so the shelf's byte bound
/// holds as many, and taking them copies as little per event. A resumed run
/// repeats half an interval on average. C15R4 (60 robots) at 60 instead of
/// 225 took 18–21 % longer, C10R4 (40 robots) at 40 instead of 100 12–15 %
/// longer (docs/simulator-at-scale-log.md).
fn default_interval(robots: usize) -> u64 {
    (robots * robots / 16).max(16) as u64
}

/// Fills `out` with, for each weld of `seq`, the index in `steps` of the
/// first motion of its cycle (0 for every weld from the first whose cycle is
/// not found, so that comparisons from there start at the first motion). A weld's
/// motions depend only on the welds up to it (and where the robot starts),
/// so two sequences that begin with the same welds have the same motions up
/// to the cycle of the last of them.
fn cycle_starts(seq: &[WeldIndex], steps: &[Step], out: &mut Vec<u32>) {
    out.clear();
    let mut j = 0;
    for &w in seq {
        while j < steps.len() && steps[j].weld as usize != w {
            j += 1;
        }
        if j == steps.len() {
            out.resize(seq.len(), 0);
            return;
        }
        out.push(j as u32);
    }
}

/// One moment of a run: everything the event loop needs to go on from there.
#[derive(Debug, Clone)]
struct Snapshot {
    cursor: Cursor,
    states: Vec<RobotState>,
    queue: StartQueue,
    /// How many entries `Snapshots::deadlocked` had then.
    deadlocked: usize,
}

/// A parent plan's run, recorded by [`Simulator::evaluate_recording`] for
/// [`Simulator::evaluate_from`]. Reusing one keeps its allocations.
#[derive(Debug, Clone, Default)]
pub struct Snapshots {
    /// The parent's motions (as steps: the same prefix of steps is the same
    /// prefix of motions), to find where a child first differs.
    motions: Vec<Vec<Step>>,
    /// The parent's sequences: a robot whose sequence is the same has the
    /// same motions, and its motions need not be compared.
    sequences: Vec<Vec<WeldIndex>>,
    /// For every robot and weld of its sequence, the index of the first of
    /// its cycle's motions (see [`cycle_starts`]).
    cycles: Vec<Vec<u32>>,
    /// For every robot and motion, the events handled before its first attempt.
    first_attempt: Vec<Vec<u64>>,
    /// Snapshots in event order; only the first `used` are of this run.
    taken: Vec<Snapshot>,
    used: usize,
    /// Events between snapshots, and when the next is due.
    every: u64,
    next_at: u64,
    /// The motion each robot attempted last, to recognise a first attempt.
    attempted: Vec<usize>,
    /// The recorded run finished.
    complete: bool,
    /// The address of the layout it ran on: a recording is only valid for
    /// simulators of that very layout.
    layout: usize,
    /// A fixed `every`, else [`default_interval`].
    interval: Option<u64>,
    /// The welds the robots of each deadlock were attempting, in run order.
    deadlocked: Vec<u32>,
}

impl Snapshots {
    /// An empty recording that snapshots every [`default_interval`] events.
    pub fn new() -> Snapshots {
        Snapshots::default()
    }

    /// An empty recording that snapshots every `events` events (at least 1):
    /// more snapshots cost memory and copying, and skip more events.
    pub fn with_interval(events: u64) -> Snapshots {
        Snapshots { interval: Some(events.max(1)), ..Snapshots::default() }
    }

    /// How many snapshots the last recording took.
    pub fn len(&self) -> usize {
        self.used
    }

    /// Whether the last recording took none (or there was none).
    pub fn is_empty(&self) -> bool {
        self.used == 0
    }

    /// The bytes the recording holds, about: its snapshots (those of an
    /// earlier, longer run whose buffers it kept too), and per robot its
    /// motions, sequence, cycle starts and first attempts, and the welds of
    /// its deadlocks.
    pub fn footprint(&self) -> usize {
        use std::mem::size_of;
        fn per_robot<T>(lists: &[Vec<T>]) -> usize {
            lists.iter().map(|l| size_of::<Vec<T>>() + l.len() * size_of::<T>()).sum()
        }
        let snapshots: usize = self
            .taken
            .iter()
            .map(|s| size_of::<Snapshot>() + s.states.len() * size_of::<RobotState>() + s.queue.footprint())
            .sum();
        size_of::<Snapshots>()
            + snapshots
            + per_robot(&self.motions)
            + per_robot(&self.sequences)
            + per_robot(&self.cycles)
            + per_robot(&self.first_attempt)
            + self.attempted.len() * size_of::<usize>()
            + self.deadlocked.len() * size_of::<u32>()
    }

    /// The welds that the robots of the recorded run's deadlocks (the
    /// blocked robot, then the chain or the parked robot) were attempting
    /// when it was overridden, in run order; a weld may repeat.
    pub fn deadlocked_welds(&self) -> impl Iterator<Item = crate::domain::layout::WeldIndex> + '_ {
        self.deadlocked.iter().filter(|&&w| w != crate::domain::motion::NO_WELD).map(|&w| w as usize)
    }

    fn begin(&mut self, layout: &Layout, plan: &Plan, motions: &[Vec<Step>]) {
        let address = std::ptr::from_ref(layout) as usize;
        let n = motions.len();
        // The motions of a robot whose sequence is the one recorded last
        // on this layout are the ones kept: the simulator loads every
        // recording unperturbed.
        let kept = if self.layout == address && self.sequences.len() == n && self.motions.len() == n { n } else { 0 };
        self.layout = address;
        self.motions.resize_with(n, Vec::new);
        self.sequences.resize_with(n, Vec::new);
        self.cycles.resize_with(n, Vec::new);
        for (r, theirs) in motions.iter().enumerate() {
            if r >= kept || self.sequences[r] != plan.sequences[r] {
                self.set_robot(r, &plan.sequences[r], theirs);
            }
        }
        self.first_attempt.resize_with(n, Vec::new);
        self.first_attempt.iter_mut().for_each(Vec::clear);
        self.attempted.clear();
        self.attempted.resize(n, usize::MAX);
        self.used = 0;
        self.every = self.interval.unwrap_or_else(|| default_interval(n));
        self.next_at = 0;
        self.complete = false;
        self.deadlocked.clear();
    }

    /// Keeps robot `r`'s sequence `seq` and its loaded motions `steps`.
    fn set_robot(&mut self, r: RobotIndex, seq: &[WeldIndex], steps: &[Step]) {
        self.motions[r].clear();
        self.motions[r].extend_from_slice(steps);
        self.sequences[r].clear();
        self.sequences[r].extend_from_slice(seq);
        cycle_starts(seq, steps, &mut self.cycles[r]);
    }

    /// The snapshot a child with these motions can resume from, if any.
    fn resume_point(&self, layout: &Layout, plan: &Plan, motions: &[Vec<Step>]) -> Option<&Snapshot> {
        self.resume_index(layout, plan, motions).map(|i| &self.taken[i])
    }

    /// Makes this recording (of a parent plan) the start of `plan`'s, whose
    /// loaded motions are `motions`: kept up to the snapshot `plan`'s run can
    /// resume from, whose index it returns, and begun afresh when there is
    /// none. The events before that snapshot are the same in both runs, and
    /// so are the snapshots, first attempts and deadlocks recorded for them.
    fn rebase(&mut self, layout: &Layout, plan: &Plan, motions: &[Vec<Step>]) -> Option<usize> {
        let Some(i) = self.resume_index(layout, plan, motions) else {
            self.begin(layout, plan, motions);
            return None;
        };
        for (r, seq) in plan.sequences.iter().enumerate() {
            if self.sequences[r] != *seq {
                self.set_robot(r, seq, &motions[r]);
            }
        }
        let at = self.taken[i].cursor.events;
        for (first, attempted) in self.first_attempt.iter_mut().zip(&mut self.attempted) {
            // One entry per motion attempted, in order: the last kept is
            // the motion the robot attempted last before `at`.
            first.truncate(first.partition_point(|&e| e < at));
            *attempted = first.len().checked_sub(1).unwrap_or(usize::MAX);
        }
        self.deadlocked.truncate(self.taken[i].deadlocked);
        // The resumed run's first attempt takes snapshot i again.
        self.used = i;
        self.next_at = at;
        self.complete = false;
        Some(i)
    }

    /// The index of [`Snapshots::resume_point`].
    fn resume_index(&self, layout: &Layout, plan: &Plan, motions: &[Vec<Step>]) -> Option<usize> {
        if !self.complete
            || self.layout != std::ptr::from_ref(layout) as usize
            || motions.len() != self.motions.len()
            || plan.sequences.len() != self.sequences.len()
        {
            return None;
        }
        let mut diverge = u64::MAX;
        for (k, (child, parent)) in motions.iter().zip(&self.motions).enumerate() {
            if plan.sequences[k] == self.sequences[k] {
                continue;
            }
            // The motions of the welds both sequences begin with, but the
            // last of them, are the same: start comparing at that weld's cycle.
            let welds = plan.sequences[k].iter().zip(&self.sequences[k]).take_while(|(a, b)| a == b).count();
            let from =
                welds.checked_sub(1).map_or(0, |i| self.cycles[k][i] as usize).min(child.len()).min(parent.len());
            debug_assert_eq!(child[..from], parent[..from], "robot {k}");
            let same = from + child[from..].iter().zip(&parent[from..]).take_while(|(a, b)| a == b).count();
            if same == child.len() && same == parent.len() {
                continue;
            }
            if same == 0 {
                return None;
            }
            diverge = diverge.min(self.first_attempt[k][same - 1]);
        }
        let i = self.taken[..self.used].partition_point(|s| s.cursor.events <= diverge);
        i.checked_sub(1)
    }
}

impl Recorder for Snapshots {
    #[inline(always)]
    fn blocked(&mut self, _: RobotIndex, _: f64, _: &[RobotIndex]) {}
    #[inline(always)]
    fn started(&mut self, _: RobotIndex, _: &Motion, _: f64, _: f64, _: bool) {}
    fn deadlock(&mut self, _: f64, k: RobotIndex, involved: &[RobotIndex]) {
        for &r in std::iter::once(&k).chain(involved) {
            if let Some(m) = self.motions[r].get(self.attempted[r]) {
                self.deadlocked.push(m.weld);
            }
        }
    }

    // Called at every event of a recording, so inlined into the loop; the
    // snapshot, taken at one event in `every`, is not.
    #[inline(always)]
    fn attempt(&mut self, k: RobotIndex, cursor: Cursor, states: &[RobotState], queue: &StartQueue) {
        if cursor.events >= self.next_at {
            self.take(cursor, states, queue);
        }
        let next = states[k].next;
        if self.attempted[k] != next {
            self.attempted[k] = next;
            self.first_attempt[k].push(cursor.events);
        }
    }
}

impl Snapshot {
    /// Copies `other` into the buffers already allocated.
    fn copy_from(&mut self, other: &Snapshot) {
        self.cursor = other.cursor;
        self.states.clone_from(&other.states);
        self.queue.clone_from(&other.queue);
        self.deadlocked = other.deadlocked;
    }
}

impl Snapshots {
    /// Makes this a copy of `source` that holds only its first `snapshots`
    /// snapshots, into the buffers already allocated: enough to resume, or
    /// to rebase, at any of them.
    fn assign_prefix(&mut self, source: &Snapshots, snapshots: usize) {
        let n = source.motions.len();
        self.motions.resize_with(n, Vec::new);
        self.sequences.resize_with(n, Vec::new);
        self.cycles.resize_with(n, Vec::new);
        self.first_attempt.resize_with(n, Vec::new);
        for r in 0..n {
            self.motions[r].clone_from(&source.motions[r]);
            self.sequences[r].clone_from(&source.sequences[r]);
            self.cycles[r].clone_from(&source.cycles[r]);
            self.first_attempt[r].clone_from(&source.first_attempt[r]);
        }
        let snapshots = snapshots.min(source.used);
        for (i, s) in source.taken[..snapshots].iter().enumerate() {
            match self.taken.get_mut(i) {
                Some(mine) => mine.copy_from(s),
                None => self.taken.push(s.clone()),
            }
        }
        self.used = snapshots;
        self.every = source.every;
        self.next_at = source.next_at;
        self.attempted.clone_from(&source.attempted);
        self.complete = source.complete;
        self.layout = source.layout;
        self.interval = source.interval;
        self.deadlocked.clone_from(&source.deadlocked);
    }

    /// Takes a snapshot at `cursor`, into the buffers of an earlier one where
    /// there is one.
    #[inline(never)]
    fn take(&mut self, cursor: Cursor, states: &[RobotState], queue: &StartQueue) {
        let deadlocked = self.deadlocked.len();
        if let Some(s) = self.taken.get_mut(self.used) {
            s.cursor = cursor;
            s.states.clone_from_slice(states);
            s.queue.clone_from(queue);
            s.deadlocked = deadlocked;
        } else {
            self.taken.push(Snapshot { cursor, states: states.to_vec(), queue: queue.clone(), deadlocked });
        }
        self.used += 1;
        self.next_at = cursor.events + self.every;
    }
}

impl Simulator<'_> {
    /// Simulates `plan` like [`Simulator::evaluate`] and records its run into
    /// `snapshots`, so that plans that differ from it a little can be
    /// simulated from where they first differ. The run already recorded
    /// there (of another plan on the same layout) is kept up to where the two
    /// can first differ, and `plan`'s run resumes from that point
    /// ([`Simulator::last_resumed_at`] tells how many events it skipped);
    /// outcome and recording are those of a run from the start.
    pub fn evaluate_recording(&mut self, plan: &Plan, snapshots: &mut Snapshots) -> Result<Outcome, SimulationError> {
        self.load_changed(plan)?;
        let from = snapshots.rebase(self.layout, plan, &self.motions);
        let cursor = self.resume_at(from.map(|i| &snapshots.taken[i]));
        let out = self.resume(cursor, snapshots)?;
        snapshots.complete = true;
        Ok(out)
    }

    /// [`Simulator::evaluate_recording`] into `into`, resuming the run
    /// recorded in `parent` (of another plan on the same layout), which stays
    /// as it is: `into` gets the part of `parent`'s recording that `plan`'s
    /// run shares, copied, and the rest of `plan`'s run. Outcome and
    /// recording are those of a run from the start.
    pub fn evaluate_recording_from(
        &mut self,
        plan: &Plan,
        parent: &Snapshots,
        into: &mut Snapshots,
    ) -> Result<Outcome, SimulationError> {
        self.load_changed(plan)?;
        match parent.resume_index(self.layout, plan, &self.motions) {
            // Snapshot i is the one `plan`'s run resumes from: the rebase in
            // `evaluate_recording` finds it again among the first i + 1.
            Some(i) => into.assign_prefix(parent, i + 1),
            // A full run, as over `parent`: not resumed from whatever run
            // `into` held, so that where a run resumes (and how it counts)
            // depends on `parent` alone.
            None => into.complete = false,
        }
        self.evaluate_recording(plan, into)
    }

    /// Simulates `plan`, resuming the run recorded in `parent` (of another
    /// plan on the same layout) from the latest snapshot before the two runs
    /// can differ; a recording made on another layout gives a full run. The
    /// outcome, per-robot figures and event count are bit-identical to
    /// [`Simulator::evaluate`]'s; [`Simulator::last_resumed_at`] tells how
    /// many events were skipped.
    pub fn evaluate_from(&mut self, plan: &Plan, parent: &Snapshots) -> Result<Outcome, SimulationError> {
        let cursor = self.restore(plan, parent)?;
        self.resume(cursor, &mut NoRecord)
    }

    /// Loads `plan` and puts the event loop where the run recorded in
    /// `parent` can first differ from its run (at the start when it can
    /// resume from no snapshot), setting [`Simulator::last_resumed_at`].
    fn restore(&mut self, plan: &Plan, parent: &Snapshots) -> Result<Cursor, SimulationError> {
        self.load_changed(plan)?;
        let snapshot = parent.resume_point(self.layout, plan, &self.motions);
        Ok(self.resume_at(snapshot))
    }

    /// Puts the event loop at `snapshot` (at the start without one) and sets
    /// [`Simulator::last_resumed_at`]; returns the cursor to resume from.
    fn resume_at(&mut self, snapshot: Option<&Snapshot>) -> Cursor {
        let Some(snapshot) = snapshot else {
            self.last_resumed_at = 0;
            return self.begin();
        };
        self.states.copy_from_slice(&snapshot.states);
        self.queue.clone_from(&snapshot.queue);
        self.last_resumed_at = snapshot.cursor.events;
        snapshot.cursor
    }

    /// [`Simulator::evaluate_from`] for a search that only wants plans whose
    /// J is at most `bound`: the run is abandoned, and `None` returned, as
    /// soon as J is certain to exceed it (by more than a relative 10⁻⁹, far
    /// above the rounding of the bound's sums). A run that finishes is
    /// bit-identical to [`Simulator::evaluate_from`]'s; an abandoned one
    /// leaves the per-robot figures undefined, and [`Simulator::last_events`]
    /// counts the events it handled.
    pub fn evaluate_from_within(
        &mut self,
        plan: &Plan,
        parent: &Snapshots,
        bound: f64,
    ) -> Result<Option<Outcome>, SimulationError> {
        let cursor = self.restore(plan, parent)?;
        self.fill_remaining();
        self.abandon_above = bound + 1e-9 * bound.abs().max(1.0);
        let run = self.resume_within::<NoRecord, true>(cursor, &mut NoRecord);
        self.abandon_above = f64::INFINITY;
        run
    }

    /// The events the last [`Simulator::evaluate_from`] took from its
    /// snapshot instead of simulating them (0 for a full run).
    pub fn last_resumed_at(&self) -> u64 {
        self.last_resumed_at
    }

    /// The simulated time at which the last run gave up (only a bounded one,
    /// [`Simulator::evaluate_from_within`], does): that of the attempt after
    /// which J was certain to exceed the bound; +∞ when the last run did not
    /// give up (it finished, or failed). Up to then the run is the one that
    /// [`Simulator::evaluate_from`] would simulate.
    pub fn last_abandoned_at(&self) -> f64 {
        self.abandoned_at
    }
}

#[cfg(test)]
mod tests {
    use rand::{RngExt, SeedableRng};

    use super::*;
    use crate::domain::examples::example;
    use crate::domain::motion::NO_WELD;
    use crate::domain::optimizer::operators::GaRng;

    /// Everything of a recording that later runs read, as text (floats in
    /// full): the snapshots in use, first attempts, deadlocks and motions.
    fn live(s: &Snapshots) -> String {
        let taken: Vec<_> = s.taken[..s.used].iter().map(|t| format!("{t:?}")).collect();
        format!(
            "{taken:?} {:?} {:?} {:?} {:?} {:?} {:?} {} {} {}",
            s.first_attempt,
            s.attempted,
            s.deadlocked,
            s.motions,
            s.sequences,
            s.cycles,
            s.every,
            s.next_at,
            s.complete
        )
    }

    /// A swap, move or reversal in each of one to three random robots.
    fn child_of(plan: &Plan, rng: &mut GaRng) -> Plan {
        let mut child = plan.clone();
        for _ in 0..rng.random_range(1..=3) {
            let r = rng.random_range(0..child.sequences.len());
            let seq = &mut child.sequences[r];
            if seq.len() < 2 {
                continue;
            }
            let (i, j) = (rng.random_range(0..seq.len()), rng.random_range(0..seq.len()));
            match rng.random_range(0..3u8) {
                0 => seq.swap(i, j),
                1 => {
                    let w = seq.remove(i);
                    seq.insert(j, w);
                }
                _ => seq[i.min(j)..=i.max(j)].reverse(),
            }
        }
        child
    }

    #[test]
    fn a_recording_made_over_another_plans_equals_one_made_afresh() {
        let (layout, naive) = example("trans-panel.json", "trans-panel.plan.json");
        let mut sim = Simulator::new(&layout, 1000.0);
        let mut fresh_sim = Simulator::new(&layout, 1000.0);
        let mut rng = GaRng::seed_from_u64(5);
        let mut recorded = Snapshots::new();
        sim.evaluate_recording(&naive, &mut recorded).unwrap();
        let (mut plan, mut resumed, mut with_deadlocks) = (naive, 0, 0);
        for i in 0..300 {
            // Mostly children of the last plan; now and then one whose first
            // robot starts with another weld, which begins afresh and keeps
            // only the other robots' motions.
            let next = if i % 25 == 24 {
                let mut p = plan.clone();
                p.sequences[0].reverse();
                p
            } else {
                child_of(&plan, &mut rng)
            };
            let out = sim.evaluate_recording(&next, &mut recorded).unwrap();
            resumed += usize::from(sim.last_resumed_at() > 0);
            let mut fresh = Snapshots::new();
            let expected = fresh_sim.evaluate_recording(&next, &mut fresh).unwrap();
            assert_eq!(out, expected, "step {i}");
            assert_eq!(live(&recorded), live(&fresh), "step {i}");
            with_deadlocks += usize::from(out.deadlocks > 0);
            plan = next;
        }
        assert!((150..=288).contains(&resumed), "{resumed} of 300 recordings resumed");
        assert!(with_deadlocks > 0, "no run had a deadlock");
    }

    /// Where a child resumes, found by comparing every motion of each
    /// changed robot, as before the cycles were kept.
    fn resume_index_by_motions(s: &Snapshots, plan: &Plan, motions: &[Vec<Step>]) -> Option<usize> {
        let mut diverge = u64::MAX;
        for (k, (child, parent)) in motions.iter().zip(&s.motions).enumerate() {
            let same = child.iter().zip(parent).take_while(|(a, b)| a == b).count();
            if plan.sequences[k] == s.sequences[k] || (same == child.len() && same == parent.len()) {
                continue;
            }
            if same == 0 {
                return None;
            }
            diverge = diverge.min(s.first_attempt[k][same - 1]);
        }
        s.taken[..s.used].partition_point(|t| t.cursor.events <= diverge).checked_sub(1)
    }

    /// The comparison of motions starts at the cycle of the last weld a
    /// child's robot begins with as its parent's did, and finds the same
    /// resume point as one that compares them all: on trans-panel, on a
    /// residual layout of it (whose robots start mid-cycle) and on a cell
    /// with a robot without a service position, welds that start or end at
    /// the service position and a spot weld.
    #[test]
    fn a_child_resumes_where_a_comparison_of_all_its_motions_says() {
        let (layout, naive) = example("trans-panel.json", "trans-panel.plan.json");
        let state = Simulator::new(&layout, 1000.0).state_at(&naive, 1200.0, &[]).unwrap();
        let residual = state.residual(&layout).unwrap();
        let rest = residual.project(&layout, &naive);
        let edges = super::super::templates::tests::edges();
        let edge_plan = Plan { sequences: vec![vec![0, 1], vec![3, 2], vec![]] };
        let mut rng = GaRng::seed_from_u64(21);
        for (layout, plan) in [(&layout, &naive), (&residual.layout, &rest), (&edges, &edge_plan)] {
            let mut sim = Simulator::new(layout, 1000.0);
            let mut recorded = Snapshots::with_interval(3);
            sim.evaluate_recording(plan, &mut recorded).unwrap();
            let mut resumed = 0;
            for _ in 0..300 {
                let mut child = child_of(plan, &mut rng);
                if rng.random_bool(0.2) {
                    let r = rng.random_range(0..child.sequences.len());
                    let len = child.sequences[r].len();
                    child.sequences[r].truncate(rng.random_range(0..=len));
                }
                sim.load(&child).unwrap();
                let expected = resume_index_by_motions(&recorded, &child, &sim.motions);
                assert_eq!(recorded.resume_index(layout, &child, &sim.motions), expected, "{child:?}");
                resumed += usize::from(expected.is_some_and(|i| i > 0));
            }
            assert!(resumed > 100, "{resumed} of 300 children resumed past the first snapshot");
        }
        let mut cycles = Vec::new();
        let steps = |welds: &[u32]| -> Vec<Step> { welds.iter().map(|&weld| Step { weld, ..Step::NONE }).collect() };
        cycle_starts(&[4, 2], &steps(&[NO_WELD, 4, 4, 2, 2, NO_WELD]), &mut cycles);
        assert_eq!(cycles, [1, 3]);
        cycle_starts(&[4, 9, 2], &steps(&[4, 2]), &mut cycles);
        assert_eq!(cycles, [0, 0, 0], "a cycle not found starts every later comparison at 0");
    }

    #[test]
    fn a_recording_of_a_larger_cell_takes_not_much_more_for_its_snapshots() {
        let bytes = |cell: &str| {
            let (layout, naive) = example(&format!("{cell}.json"), &format!("{cell}.plan.json"));
            let mut s = Snapshots::new();
            Simulator::new(&layout, 1000.0).evaluate_recording(&naive, &mut s).unwrap();
            let n = layout.robots.len();
            assert_eq!(s.every, default_interval(n));
            s.used * n * std::mem::size_of::<RobotState>()
        };
        let (small, large) = (bytes("trans-panel"), bytes("trans-panel-C15R4"));
        // One snapshot every n events, as before, made this 9.3 times.
        assert!(large <= 3 * small, "{large} bytes on C15R4 against {small} on trans-panel");
        assert_eq!(default_interval(10), 16);
        assert_eq!(default_interval(60), 225);
    }

    /// The shelf's byte bound divides by this figure, so every per-weld
    /// buffer a recording keeps must be in it.
    #[test]
    fn a_recordings_footprint_counts_every_buffer_it_keeps() {
        use std::mem::size_of;
        let (layout, naive) = example("tiny-deadlock.json", "tiny-deadlock.plan.json");
        let mut s = Snapshots::new();
        Simulator::new(&layout, 1000.0).evaluate_recording(&naive, &mut s).unwrap();
        assert!(!s.deadlocked.is_empty());
        let bytes = |lists: usize, items: usize, item: usize| lists * size_of::<Vec<u8>>() + items * item;
        let n = layout.robots.len();
        let welds: usize = naive.sequences.iter().map(Vec::len).sum();
        assert_eq!(s.sequences.iter().map(Vec::len).sum::<usize>(), welds);
        assert_eq!(s.cycles.iter().map(Vec::len).sum::<usize>(), welds);
        let snapshots: usize = s
            .taken
            .iter()
            .map(|t| size_of::<Snapshot>() + t.states.len() * size_of::<RobotState>() + t.queue.footprint())
            .sum();
        let least = size_of::<Snapshots>()
            + snapshots
            + s.attempted.len() * size_of::<usize>()
            + bytes(n, s.motions.iter().map(Vec::len).sum(), size_of::<Step>())
            + bytes(n, welds, size_of::<WeldIndex>())
            + bytes(n, welds, size_of::<u32>())
            + bytes(n, s.first_attempt.iter().map(Vec::len).sum(), size_of::<u64>())
            + s.deadlocked.len() * size_of::<u32>();
        assert!(s.footprint() >= least, "{} bytes counted, {least} held", s.footprint());
    }

    #[test]
    fn a_recording_made_from_another_leaves_it_and_equals_one_made_afresh() {
        let (layout, naive) = example("trans-panel.json", "trans-panel.plan.json");
        let mut sim = Simulator::new(&layout, 1000.0);
        let mut fresh_sim = Simulator::new(&layout, 1000.0);
        let mut rng = GaRng::seed_from_u64(11);
        let mut parent = Snapshots::new();
        sim.evaluate_recording(&naive, &mut parent).unwrap();
        // `into` is used again and again, and holds a longer run at first,
        // so stale snapshots and attempts beyond the copied part must not count.
        let mut into = Snapshots::new();
        let mut longer = naive.clone();
        longer.sequences[0].reverse();
        sim.evaluate_recording(&longer, &mut into).unwrap();
        // A plan whose run shares nothing with `longer`'s is simulated in
        // full, even though the run `into` holds (the naive plan's) shares
        // most of it: where a run resumes depends on the parent alone.
        let mut other = Snapshots::new();
        sim.evaluate_recording(&naive, &mut other).unwrap();
        let mut close = naive.clone();
        close.sequences[3].swap(5, 6);
        sim.evaluate_recording_from(&close, &into, &mut other).unwrap();
        assert_eq!(sim.last_resumed_at(), 0);
        assert_eq!(
            live(&other),
            live(&{
                let mut fresh = Snapshots::new();
                fresh_sim.evaluate_recording(&close, &mut fresh).unwrap();
                fresh
            })
        );
        let (mut plan, mut resumed) = (naive, 0);
        for i in 0..200 {
            let next = child_of(&plan, &mut rng);
            let before = live(&parent);
            let mut over = parent.clone();
            sim.evaluate_recording(&next, &mut over).unwrap();
            let resumed_over = sim.last_resumed_at();
            let out = sim.evaluate_recording_from(&next, &parent, &mut into).unwrap();
            assert_eq!(sim.last_resumed_at(), resumed_over, "step {i}: resumed elsewhere than over the parent");
            resumed += usize::from(sim.last_resumed_at() > 0);
            assert_eq!(live(&parent), before, "step {i}: the parent's recording changed");
            let mut fresh = Snapshots::new();
            let expected = fresh_sim.evaluate_recording(&next, &mut fresh).unwrap();
            assert_eq!(out, expected, "step {i}");
            assert_eq!(live(&into), live(&fresh), "step {i}");
            // Candidates resume from the new recording as from a fresh one.
            let child = child_of(&next, &mut rng);
            assert_eq!(sim.evaluate_from(&child, &into).unwrap(), fresh_sim.evaluate(&child).unwrap(), "step {i}");
            if i % 3 == 0 {
                std::mem::swap(&mut parent, &mut into);
                plan = next;
            }
        }
        assert!(resumed > 100, "{resumed} of 200 recordings resumed");
    }
}

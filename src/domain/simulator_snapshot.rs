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
//! (its waits included) and the counts; one is taken every max(n, 16) events,
//! so a recording costs O(events) memory and copying stays O(1) per event.

use super::{
    Cursor, Layout, Motion, NoRecord, Outcome, Plan, Recorder, RobotIndex, RobotState, SimulationError, Simulator,
    StartQueue, WeldIndex,
};

/// One moment of a run: everything the event loop needs to go on from there.
#[derive(Debug, Clone)]
struct Snapshot {
    cursor: Cursor,
    states: Vec<RobotState>,
    queue: StartQueue,
}

/// A parent plan's run, recorded by [`Simulator::evaluate_recording`] for
/// [`Simulator::evaluate_from`]. Reusing one keeps its allocations.
#[derive(Debug, Clone, Default)]
pub struct Snapshots {
    /// The parent's motions, to find where a child first differs.
    motions: Vec<Vec<Motion>>,
    /// The parent's sequences: a robot whose sequence is the same has the
    /// same motions, and its motions need not be compared.
    sequences: Vec<Vec<WeldIndex>>,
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
    /// A fixed `every`, else max(n, 16).
    interval: Option<u64>,
    /// The welds the robots of each deadlock were attempting, in run order.
    deadlocked: Vec<u32>,
}

impl Snapshots {
    /// An empty recording that snapshots every max(n, 16) events for n robots.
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

    /// The welds that the robots of the recorded run's deadlocks (the
    /// blocked robot, then the chain or the parked robot) were attempting
    /// when it was overridden, in run order; a weld may repeat.
    pub fn deadlocked_welds(&self) -> impl Iterator<Item = crate::domain::layout::WeldIndex> + '_ {
        self.deadlocked.iter().filter(|&&w| w != crate::domain::motion::NO_WELD).map(|&w| w as usize)
    }

    fn begin(&mut self, layout: &Layout, plan: &Plan, motions: &[Vec<Motion>]) {
        self.layout = std::ptr::from_ref(layout) as usize;
        let n = motions.len();
        self.sequences.clone_from(&plan.sequences);
        self.motions.resize_with(n, Vec::new);
        for (mine, theirs) in self.motions.iter_mut().zip(motions) {
            mine.clone_from(theirs);
        }
        self.first_attempt.resize_with(n, Vec::new);
        self.first_attempt.iter_mut().for_each(Vec::clear);
        self.attempted.clear();
        self.attempted.resize(n, usize::MAX);
        self.used = 0;
        self.every = self.interval.unwrap_or(n.max(16) as u64);
        self.next_at = 0;
        self.complete = false;
        self.deadlocked.clear();
    }

    /// The snapshot a child with these motions can resume from, if any.
    fn resume_point(&self, layout: &Layout, plan: &Plan, motions: &[Vec<Motion>]) -> Option<&Snapshot> {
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
            let same = child.iter().zip(parent).take_while(|(a, b)| a == b).count();
            if same == child.len() && same == parent.len() {
                continue;
            }
            if same == 0 {
                return None;
            }
            diverge = diverge.min(self.first_attempt[k][same - 1]);
        }
        let i = self.taken[..self.used].partition_point(|s| s.cursor.events <= diverge);
        i.checked_sub(1).map(|i| &self.taken[i])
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

    fn attempt(&mut self, k: RobotIndex, cursor: Cursor, states: &[RobotState], queue: &StartQueue) {
        if cursor.events >= self.next_at {
            if let Some(s) = self.taken.get_mut(self.used) {
                s.cursor = cursor;
                s.states.clone_from_slice(states);
                s.queue.clone_from(queue);
            } else {
                self.taken.push(Snapshot { cursor, states: states.to_vec(), queue: queue.clone() });
            }
            self.used += 1;
            self.next_at = cursor.events + self.every;
        }
        let next = states[k].next;
        if self.attempted[k] != next {
            self.attempted[k] = next;
            self.first_attempt[k].push(cursor.events);
        }
    }
}

impl Simulator<'_> {
    /// Simulates `plan` like [`Simulator::evaluate`] and records its run into
    /// `snapshots`, so that plans that differ from it a little can be
    /// simulated from where they first differ.
    pub fn evaluate_recording(&mut self, plan: &Plan, snapshots: &mut Snapshots) -> Result<Outcome, SimulationError> {
        self.load_changed(plan)?;
        snapshots.begin(self.layout, plan, &self.motions);
        let out = self.run(snapshots)?;
        snapshots.complete = true;
        Ok(out)
    }

    /// Simulates `plan`, resuming the run recorded in `parent` (of another
    /// plan on the same layout) from the latest snapshot before the two runs
    /// can differ; a recording made on another layout gives a full run. The outcome, per-robot figures and event count are
    /// bit-identical to [`Simulator::evaluate`]'s; [`Simulator::last_resumed_at`]
    /// tells how many events were skipped.
    pub fn evaluate_from(&mut self, plan: &Plan, parent: &Snapshots) -> Result<Outcome, SimulationError> {
        let cursor = self.restore(plan, parent)?;
        self.resume(cursor, &mut NoRecord)
    }

    /// Loads `plan` and puts the event loop where the run recorded in
    /// `parent` can first differ from its run (at the start when it can
    /// resume from no snapshot), setting [`Simulator::last_resumed_at`].
    fn restore(&mut self, plan: &Plan, parent: &Snapshots) -> Result<Cursor, SimulationError> {
        self.load_changed(plan)?;
        let Some(snapshot) = parent.resume_point(self.layout, plan, &self.motions) else {
            self.last_resumed_at = 0;
            return Ok(self.begin());
        };
        self.states.copy_from_slice(&snapshot.states);
        self.queue.clone_from(&snapshot.queue);
        self.last_resumed_at = snapshot.cursor.events;
        Ok(snapshot.cursor)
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
}

//! Recorded runs of the plans the bottleneck search ended at, kept for the
//! next search that starts from one of them.
//!
//! A search starts from a member of the population and first records that
//! plan's run, which it can resume its candidates from. The plan is one a
//! search ended at (or a GA child) and is picked again and again while it
//! stays in the population; recording it anew each time was a fifth of a
//! trans-panel `solve`. So each search leaves its end plan's recording here,
//! and a search that starts from a plan found here takes the recording instead
//! of simulating the plan again. A search that moved on from its start plan
//! leaves that plan's recording too: taking it emptied its entry, but the plan
//! stays in the population and is picked again (on C15R4 most of the starts
//! that found nothing were such plans).
//!
//! The run of a plan is the same whoever records it, so what is found here
//! changes neither the search nor its counts (a start counts as a full run
//! either way): only which plans were recorded before, which depends on the
//! threads, decides whether a start finds its recording. The shelf is shared
//! by the threads of one run and bounded by entries and by bytes.

use std::sync::{Mutex, MutexGuard};

use crate::domain::layout::WeldIndex;
use crate::domain::plan::Plan;
use crate::domain::simulator::{Outcome, RobotOutcome, Snapshots};

/// The bytes the recordings of one run may take unless the run is given
/// another bound ([`super::engine::Engine::limit_recordings`]).
pub const BUDGET_BYTES: usize = 128 << 20;

/// A plan's run: its outcome, each robot's figures, and its recording.
struct Entry {
    /// [`fingerprint`] of `sequences`.
    fingerprint: u64,
    sequences: Vec<Vec<WeldIndex>>,
    /// False once the recording has been taken: the entry then holds only
    /// buffers to reuse.
    valid: bool,
    outcome: Outcome,
    robots: Vec<RobotOutcome>,
    snapshots: Snapshots,
    /// When the entry was last put or found, for the eviction order.
    used: u64,
}

#[derive(Default)]
struct Shelf {
    entries: Vec<Entry>,
    clock: u64,
    /// Starts that found their recording.
    hits: u64,
    /// Recording buffers that searches gave back ([`Recordings::give_back`]),
    /// at most [`SPARES`].
    spares: Vec<Snapshots>,
}

/// Buffers the shelf keeps for the next searches: two per search running at
/// once, for up to eight threads. They are the buffers the searches of a
/// generation hold anyway, so they are outside the byte budget, and add no
/// more than the searches' own peak.
const SPARES: usize = 16;

/// The recorded runs of one optimizer run, shared by its threads.
pub struct Recordings {
    shelf: Mutex<Shelf>,
    /// At most this many entries.
    capacity: usize,
    /// And at most this many bytes, as [`Snapshots::footprint`] counts them.
    budget: usize,
}

/// A hash of a plan's sequences, to pass over most entries without
/// comparing them.
fn fingerprint(sequences: &[Vec<WeldIndex>]) -> u64 {
    let mut h: u64 = 0xcbf2_9ce4_8422_2325;
    for seq in sequences {
        for &w in seq.iter().chain(std::iter::once(&usize::MAX)) {
            h = (h ^ w as u64).wrapping_mul(0x0000_0100_0000_01b3).rotate_left(29);
        }
    }
    h
}

impl Recordings {
    /// A shelf of at most `capacity` recordings and `budget` bytes.
    pub fn new(capacity: usize, budget: usize) -> Recordings {
        Recordings { shelf: Mutex::new(Shelf::default()), capacity, budget }
    }

    /// The shelf; a thread that panicked holding it left it whole, since
    /// every change is a swap.
    fn shelf(&self) -> MutexGuard<'_, Shelf> {
        self.shelf.lock().unwrap_or_else(std::sync::PoisonError::into_inner)
    }

    /// How many starts found their recording.
    pub fn hits(&self) -> u64 {
        self.shelf().hits
    }

    /// How many recordings the shelf holds.
    pub fn len(&self) -> usize {
        self.shelf().entries.iter().filter(|e| e.valid).count()
    }

    /// Whether the shelf holds no recording.
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// How many recordings of the size of `snapshots` the shelf may hold.
    fn limit(&self, snapshots: &Snapshots) -> usize {
        self.capacity.min(self.budget / snapshots.footprint().max(1))
    }

    /// Whether the shelf would take a recording of the size of `snapshots`.
    pub fn would_keep(&self, snapshots: &Snapshots) -> bool {
        self.limit(snapshots) > 0
    }

    /// A recording buffer given back by an earlier search, or a new one. A
    /// search is made per generation; without this it allocates its
    /// recordings' snapshots anew and frees them at its end (perf put the
    /// freeing alone at about 1 % of a trans-panel `solve`;
    /// docs/simulator-at-scale-log.md, "A search's recording buffers outlive
    /// its generation"). What a buffer holds changes no result: a recording
    /// made over another run equals one made afresh.
    pub fn lend(&self) -> Snapshots {
        self.shelf().spares.pop().unwrap_or_default()
    }

    /// Keeps `snapshots`' buffers for [`Recordings::lend`], up to [`SPARES`].
    pub fn give_back(&self, snapshots: Snapshots) {
        let mut shelf = self.shelf();
        if shelf.spares.len() < SPARES {
            shelf.spares.push(snapshots);
        }
    }

    /// `plan`'s outcome and robot figures, with its recording swapped into
    /// `snapshots`, if the shelf holds them; the entry is then gone.
    pub fn take(&self, plan: &Plan, snapshots: &mut Snapshots) -> Option<(Outcome, Vec<RobotOutcome>)> {
        let f = fingerprint(&plan.sequences);
        let mut shelf = self.shelf();
        let e = shelf.entries.iter_mut().find(|e| e.valid && e.fingerprint == f && e.sequences == plan.sequences)?;
        e.valid = false;
        std::mem::swap(&mut e.snapshots, snapshots);
        let found = (e.outcome, std::mem::take(&mut e.robots));
        shelf.hits += 1;
        Some(found)
    }

    /// Leaves `plan`'s run (its outcome, robot figures and the recording in
    /// `snapshots`) on the shelf. `snapshots` gets the buffers of an entry
    /// that was free, or of the one used longest ago, or none; a plan
    /// already on the shelf is kept as it is.
    pub fn put(&self, plan: &Plan, outcome: Outcome, robots: &[RobotOutcome], snapshots: &mut Snapshots) {
        let f = fingerprint(&plan.sequences);
        let limit = self.limit(snapshots);
        if limit == 0 {
            return;
        }
        let mut shelf = self.shelf();
        shelf.clock += 1;
        let clock = shelf.clock;
        if let Some(e) =
            shelf.entries.iter_mut().find(|e| e.valid && e.fingerprint == f && e.sequences == plan.sequences)
        {
            e.used = clock;
            return;
        }
        let slot = match shelf.entries.iter().position(|e| !e.valid) {
            Some(i) => Some(i),
            None if shelf.entries.len() < limit => None,
            None => shelf.entries.iter().enumerate().min_by_key(|(_, e)| e.used).map(|(i, _)| i),
        };
        let entry = Entry {
            fingerprint: f,
            sequences: Vec::new(),
            valid: true,
            outcome,
            robots: Vec::new(),
            snapshots: Snapshots::new(),
            used: clock,
        };
        let i = match slot {
            Some(i) => i,
            None => {
                shelf.entries.push(entry);
                shelf.entries.len() - 1
            }
        };
        let e = &mut shelf.entries[i];
        e.fingerprint = f;
        e.sequences.clone_from(&plan.sequences);
        e.valid = true;
        e.outcome = outcome;
        e.robots.clear();
        e.robots.extend_from_slice(robots);
        e.used = clock;
        std::mem::swap(&mut e.snapshots, snapshots);
        // A shelf over its budget (its recordings grew) drops the oldest.
        while shelf.entries.len() > limit {
            let Some((oldest, _)) = shelf.entries.iter().enumerate().min_by_key(|(_, e)| e.used) else { break };
            shelf.entries.swap_remove(oldest);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::domain::examples::example;
    use crate::domain::simulator::Simulator;

    fn recorded(sim: &mut Simulator<'_>, plan: &Plan) -> (Outcome, Vec<RobotOutcome>, Snapshots) {
        let mut s = Snapshots::new();
        let o = sim.evaluate_recording(plan, &mut s).unwrap();
        (o, sim.robot_outcomes().to_vec(), s)
    }

    /// The naive plan with robot `r`'s first two welds swapped.
    fn variant(naive: &Plan, r: usize) -> Plan {
        let mut p = naive.clone();
        p.sequences[r].swap(0, 1);
        p
    }

    #[test]
    fn a_plan_put_is_found_once_with_its_run() {
        let (layout, naive) = example("trans-panel.json", "trans-panel.plan.json");
        let mut sim = Simulator::new(&layout, 0.0);
        let shelf = Recordings::new(4, usize::MAX);
        let (o, robots, mut s) = recorded(&mut sim, &naive);
        let events = s.len();
        shelf.put(&naive, o, &robots, &mut s);
        assert_eq!(shelf.len(), 1);
        let mut into = Snapshots::new();
        assert!(shelf.take(&variant(&naive, 0), &mut into).is_none());
        let (found, found_robots) = shelf.take(&naive, &mut into).unwrap();
        assert_eq!((found, found_robots), (o, robots));
        assert_eq!(into.len(), events);
        assert!(shelf.take(&naive, &mut into).is_none(), "an entry is taken only once");
        assert_eq!(shelf.hits(), 1);
        assert!(shelf.is_empty());
        // A child resumes from the recording taken as from a fresh one.
        let mut child = naive.clone();
        let last = child.sequences[3].len() - 1;
        child.sequences[3].swap(last - 1, last);
        let mut fresh = Simulator::new(&layout, 0.0);
        let parent = recorded(&mut fresh, &naive).2;
        assert_eq!(sim.evaluate_from(&child, &into).unwrap(), fresh.evaluate_from(&child, &parent).unwrap());
        assert!(sim.last_resumed_at() > 0);
    }

    #[test]
    fn the_shelf_keeps_the_plans_used_last_within_its_entries_and_bytes() {
        let (layout, naive) = example("trans-panel.json", "trans-panel.plan.json");
        let mut sim = Simulator::new(&layout, 0.0);
        let plans: Vec<Plan> = (0..5).map(|r| variant(&naive, r)).collect();
        let shelf = Recordings::new(3, usize::MAX);
        for p in &plans[..3] {
            let (o, robots, mut s) = recorded(&mut sim, p);
            shelf.put(p, o, &robots, &mut s);
        }
        // Putting plan 0 again makes it the newest; plan 1 is then the oldest.
        let (o, robots, mut s) = recorded(&mut sim, &plans[0]);
        shelf.put(&plans[0], o, &robots, &mut s);
        let (o, robots, mut s) = recorded(&mut sim, &plans[3]);
        shelf.put(&plans[3], o, &robots, &mut s);
        assert_eq!(shelf.len(), 3);
        let mut into = Snapshots::new();
        assert!(shelf.take(&plans[1], &mut into).is_none());
        for i in [0, 2, 3] {
            assert!(shelf.take(&plans[i], &mut into).is_some(), "plan {i}");
        }
        // A budget of two and a half recordings' bytes holds two, whatever
        // the capacity (these differ in a few bytes).
        let (o, robots, mut s) = recorded(&mut sim, &plans[4]);
        let shelf = Recordings::new(10, 5 * s.footprint() / 2);
        shelf.put(&plans[4], o, &robots, &mut s);
        for p in &plans[..3] {
            let (o, robots, mut s) = recorded(&mut sim, p);
            shelf.put(p, o, &robots, &mut s);
        }
        assert_eq!(shelf.len(), 2);
        assert!(shelf.take(&plans[4], &mut into).is_none());
        // A budget below one recording keeps none.
        let shelf = Recordings::new(10, 1);
        let (o, robots, mut s) = recorded(&mut sim, &plans[4]);
        shelf.put(&plans[4], o, &robots, &mut s);
        assert!(shelf.is_empty());
    }
}

//! The simulator from a start state, and the start state of a nominal
//! simulation at a time T: both ends of the simulator's snapshot written as
//! a [`StartState`].

use std::collections::HashSet;

use super::{
    Aabb, Cursor, Layout, Motion, NOBODY, Plan, Recorder, RobotIndex, RobotState, SimulationError, Simulator,
    StartQueue, Step, Trace, Vec2, position_on_move,
    step::{motions_of, steps_of},
};
use crate::domain::motion::{MotionKind, NO_WELD};
use crate::domain::start_state::{
    Availability, InProgress, Pending, RobotAt, Start, StartState, WhenDown, weld_finished,
};

/// The bounding box of nothing: disjoint from every box.
const NOWHERE: Aabb =
    Aabb { min: Vec2 { x: f64::INFINITY, y: f64::INFINITY }, max: Vec2 { x: f64::NEG_INFINITY, y: f64::NEG_INFINITY } };

/// Why a state could not be taken.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum StateError {
    /// The simulation failed.
    #[error(transparent)]
    Simulation(#[from] SimulationError),
    /// States are taken from a nominal simulation from home.
    #[error("a state is taken from a simulation of the full layout, not from another state")]
    FromState,
    /// T is not a time.
    #[error("the time {0} is not a finite time ≥ 0 s")]
    BadTime(f64),
}

/// Every robot's pending start: time and insertion number.
type PendingStarts = Vec<Option<(f64, u64)>>;

/// Captures the states and the queue at the first attempt at or after `at`.
struct Capture {
    at: f64,
    taken: Option<(Vec<RobotState>, PendingStarts)>,
}

impl Recorder for Capture {
    #[inline(always)]
    fn blocked(&mut self, _: RobotIndex, _: f64, _: &[RobotIndex]) {}
    #[inline(always)]
    fn started(&mut self, _: RobotIndex, _: &Motion, _: f64, _: f64, _: bool) {}
    #[inline(always)]
    fn deadlock(&mut self, _: f64, _: RobotIndex, _: &[RobotIndex]) {}

    fn attempt(&mut self, k: RobotIndex, _: Cursor, states: &[RobotState], queue: &StartQueue) {
        if self.taken.is_none() && queue.pending(k) >= self.at {
            let pending = (0..states.len()).map(|r| queue.order(r).map(|o| (queue.pending(r), o))).collect();
            self.taken = Some((states.to_vec(), pending));
        }
    }
}

impl Simulator<'_> {
    /// Expands `plan` (of the remaining welds) after each robot's rest of cycle.
    pub(super) fn load_from(&mut self, start: &Start, plan: &Plan) {
        let layout: &Layout = self.layout;
        for (r, seq) in plan.sequences.iter().enumerate() {
            start.motions(layout, r, seq, &mut self.expansion);
            let motions = &mut self.motions[r];
            steps_of(&self.expansion, motions);
            let earliest = &mut self.earliest[r];
            earliest.clear();
            if !start.not_before.is_empty() {
                earliest.extend(motions.iter().map(|m| match m.weld_index() {
                    Some(w) if m.kind == MotionKind::Approach => start.not_before[w],
                    _ => f64::NEG_INFINITY,
                }));
            }
            self.outcomes[r] = super::RobotOutcome { completion: 0.0, wait: 0.0, welds: seq.len() };
        }
    }

    /// Puts every robot where the start state has it and queues its pending start.
    pub(super) fn begin_from(&mut self, start: &Start) -> Cursor {
        self.queue.clear();
        let mut order = start.robots.iter().filter_map(|s| s.pending.map(|p| p.1 + 1)).max().unwrap_or(0);
        for (r, s) in start.robots.iter().enumerate() {
            let has = !self.motions[r].is_empty();
            self.states[r] = RobotState {
                next: 0,
                step: self.motions[r].first().copied().unwrap_or(Step::NONE),
                pos: s.to,
                heading: s.heading,
                cur_start: s.start,
                cur_end: s.end,
                cur_from: s.from,
                cur_moving: s.moving,
                waiting_for: s.waiting_for.unwrap_or(NOBODY),
                finished: !has,
                completion: if has { 0.0 } else { s.end },
                wait: 0.0,
                envelope: if s.absent { NOWHERE } else { s.envelope },
                down_until: if s.absent { f64::NEG_INFINITY } else { s.down_until },
                clean: false,
            };
            if has {
                let (mut t, rank) = match s.pending {
                    Some(p) => p,
                    None => {
                        order += 1;
                        (start.t0.max(s.end), order - 1)
                    }
                };
                t = t.max(s.down_until);
                if let Some(&e) = self.earliest[r].first() {
                    t = t.max(e);
                }
                self.queue.push(r, t, rank);
            }
        }
        Cursor { order, deadlocks: 0, events: 0 }
    }

    /// [`Simulator::trace`] from a residual layout, with the rest of each
    /// cycle under way at `t0` named by its weld.
    pub fn trace_from_start(&mut self, plan: &Plan) -> Result<Trace, SimulationError> {
        let mut trace = self.trace(plan)?;
        if let Some(start) = &self.layout.start {
            let mut left: Vec<usize> = start.robots.iter().map(|s| s.remainder.len()).collect();
            for m in &mut trace.motions {
                if left[m.robot_index] > 0 {
                    left[m.robot_index] -= 1;
                    m.weld = start.carried(m.robot_index).map(str::to_string);
                }
            }
        }
        Ok(trace)
    }

    /// The start state the nominal simulation of `plan` has at time `at`:
    /// every event before `at` handled, none at or after it. `down` lists
    /// robots that go down at `at` (by index) and until when.
    pub fn state_at(
        &mut self,
        plan: &Plan,
        at: f64,
        down: &[(RobotIndex, Availability, WhenDown)],
    ) -> Result<StartState, StateError> {
        if self.layout.start.is_some() {
            return Err(StateError::FromState);
        }
        if !(at.is_finite() && at >= 0.0) {
            return Err(StateError::BadTime(at));
        }
        self.load(plan)?;
        let mut cap = Capture { at, taken: None };
        self.run(&mut cap)?;
        let (states, mut pending) = cap.taken.unwrap_or_else(|| (self.states.clone(), vec![None; self.states.len()]));
        let layout = self.layout;
        let weld_id = |m: &Motion| m.weld_index().map(|w| layout.welds[w].id.clone());
        let mut done: Vec<String> = Vec::new();
        let mut seen = HashSet::new();
        let mut robots = Vec::with_capacity(states.len());
        let mut next_rank = pending.iter().flatten().map(|p| p.1 + 1).max().unwrap_or(0);
        for (r, s) in states.iter().enumerate() {
            let ms: Vec<Motion> = motions_of(self.start_position(r), &self.motions[r]).collect();
            let last = s.next.checked_sub(1).map(|i| ms[i]);
            let mid_cycle = last.is_some_and(|m| m.weld != NO_WELD && ms.get(s.next).is_some_and(|n| n.weld == m.weld));
            let running = last.is_some() && at < s.cur_end;
            let position = if s.cur_moving && at < s.cur_end { position_on_move(s, at) } else { s.pos };
            let mut in_progress = last.filter(|_| running || mid_cycle).map(|m| InProgress {
                kind: m.kind,
                weld: weld_id(&m),
                from: m.from,
                to: m.to,
                start: s.cur_start,
                end: s.cur_end,
            });
            let mut committed: Vec<String> = ms[..s.next].iter().filter_map(weld_id).collect();
            let (mut available_from, mut when_down) = (Availability::Available, WhenDown::InPlace);
            if let Some(&(_, avail, how)) = down.iter().find(|d| d.0 == r) {
                available_from = avail;
                when_down = how;
                pending[r] = match avail {
                    Availability::Until(u) if u > at => {
                        next_rank += 1;
                        Some((u, next_rank - 1))
                    }
                    Availability::Never => None,
                    _ => pending[r],
                };
                // A weld motion that has not ended is not done: it is welded again.
                if let (Some(ip), Some(l)) = (&in_progress, last) {
                    let cycle: Vec<Motion> = ms.iter().filter(|m| m.weld == l.weld).copied().collect();
                    if !weld_finished(&cycle, ip.kind, ip.end <= at) {
                        committed.retain(|w| Some(w) != ip.weld.as_ref());
                        in_progress = None;
                    }
                }
            }
            for w in committed {
                if seen.insert(w.clone()) {
                    done.push(w);
                }
            }
            robots.push(RobotAt {
                id: layout.robots[r].id.clone(),
                position,
                heading: s.heading,
                in_progress,
                pending: pending[r].map(|(time, rank)| Pending {
                    time,
                    rank,
                    waiting_for: (s.waiting_for != NOBODY && !down.iter().any(|d| d.0 == r))
                        .then(|| layout.robots[s.waiting_for].id.clone()),
                }),
                available_from,
                when_down,
            });
        }
        // Ranks 0, 1, …: only their order matters.
        let mut ranks: Vec<u64> = robots.iter().filter_map(|r| r.pending.as_ref().map(|p| p.rank)).collect();
        ranks.sort_unstable();
        for robot in &mut robots {
            if let Some(p) = &mut robot.pending {
                p.rank = ranks.partition_point(|&x| x < p.rank) as u64;
            }
        }
        Ok(StartState { t0: at, done, robots, not_before: Default::default() })
    }
}

//! The exact event-driven interference simulator.
//!
//! It follows the normative rules of the simulator issue: a start queue
//! ordered by (time, insertion number); a robot whose next motion's region
//! interferes with a neighbour's current region waits until the earliest time
//! that interference clears; a cycle of waits, or a block by a finished and
//! parked robot, is a deadlock that is counted and then overridden.
//!
//! [`Simulator::evaluate`] returns only the summary figures and allocates
//! nothing once its buffers have grown; [`Simulator::trace`] runs the very same
//! event loop with a recorder attached.

use super::broad_phase::Neighbours;
use super::geometry::{Aabb, Region, Vec2, regions_interfere, sweep_clear_fraction};
use super::layout::{Layout, RobotIndex, WeldIndex};
use super::motion::{Motion, build_motions, start_region};
use super::plan::Plan;
use super::start_queue::{QueueKind, StartQueue};
use super::trace::{DeadlockEvent, MotionRecord, RobotSummary, Summary, Trace};

/// The default deadlock penalty λ, s.
pub const DEFAULT_LAMBDA: f64 = 1000.0;

/// Marker for "waiting for nobody".
const NOBODY: usize = usize::MAX;

/// Why a simulation could not finish.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum SimulationError {
    /// The plan does not fit the layout the simulator was built for.
    #[error("the plan has {plan} robot sequences but the layout has {layout} robots")]
    PlanShape {
        /// Sequences in the plan.
        plan: usize,
        /// Robots in the layout.
        layout: usize,
    },
    /// The event loop exceeded its safety bound without finishing.
    #[error("the simulation made no progress after {0} events")]
    NoProgress(u64),
    /// A duration factor was not a positive finite number.
    #[error("duration factor {0} is not a positive finite number")]
    BadFactor(f64),
}

/// The summary figures of one simulation, without per-robot detail.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Outcome {
    /// max over robots of the completion time, s.
    pub makespan: f64,
    /// Number of deadlocks N_D.
    pub deadlocks: u32,
    /// J = makespan + λ·N_D.
    pub objective: f64,
    /// Sum of every robot's wait time, s.
    pub total_wait: f64,
}

/// One robot's figures after a simulation.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct RobotOutcome {
    /// Completion time C(k), s.
    pub completion: f64,
    /// Total wait, s.
    pub wait: f64,
    /// Number of welds in its sequence.
    pub welds: usize,
}

/// Options that change how the simulator finds its work, for testing: none
/// of them changes a result.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct SimulatorOptions {
    /// Check every pair of robots instead of the precomputed neighbour lists.
    pub all_pairs: bool,
    /// The start queue's layout: the heap, or the scanned array as a reference.
    pub queue: QueueKind,
    /// Check every static motion's start too, as the reference does; by
    /// default a robot whose region is clean starts one unchecked (see
    /// [`RobotState::clean`]).
    pub check_static_motions: bool,
}

/// Per-robot state of the event loop.
#[derive(Debug, Clone, Copy)]
struct RobotState {
    /// Index of the next motion to start.
    next: usize,
    /// That motion, copied from the robot's motions when it started the one
    /// before (a placeholder once there is none): an attempt reads it from
    /// the state it reads anyway, one dependent load after the queue's first
    /// instead of three.
    step: Step,
    /// Position at the end of the current or last motion.
    pos: Vec2,
    /// Unit direction of the last move started.
    heading: Vec2,
    /// Current (or last) motion: start and end time, start point, and whether it moves.
    cur_start: f64,
    cur_end: f64,
    cur_from: Vec2,
    cur_moving: bool,
    /// The robot this one is waiting for, or [`NOBODY`].
    waiting_for: usize,
    /// Whether the last motion has been started.
    finished: bool,
    completion: f64,
    wait: f64,
    /// Bounding box of the region at the last start. Regions only shrink
    /// until the next start, so it covers every region the robot occupies
    /// until then, parked or not.
    envelope: Aabb,
    /// Down (standing in place) until then: a block by it is a deadlock, as a
    /// parked robot's. −∞ for a robot that was never down.
    down_until: f64,
    /// No neighbour's region interferes with this robot's, and until either
    /// starts again each one's later regions lie inside its current one.
    ///
    /// A static motion (descend, sense, ascend, service) stands exactly in
    /// the region its robot holds once its previous motion has ended, and
    /// every region a neighbour takes until its next start lies inside the
    /// one that was checked against this robot, with the same axes; on the
    /// same axes the overlap of contained rectangles is no larger. So the
    /// start of a static motion of a clean robot is never blocked, and the
    /// simulator skips its check. A checked start that finds no blocker
    /// makes a robot clean; an override (a deadlock) makes it and its
    /// blockers unclean. Robots start clean only when no two homes interfere,
    /// and never from a start state, which may place robots anywhere. When
    /// static starts are checked ([`SimulatorOptions::check_static_motions`])
    /// no robot is ever clean.
    clean: bool,
}

impl RobotState {
    fn parked_at_home(home: Vec2) -> RobotState {
        RobotState {
            next: 0,
            step: Step::NONE,
            pos: home,
            heading: Vec2::UNIT_X,
            cur_start: 0.0,
            cur_end: 0.0,
            cur_from: home,
            cur_moving: false,
            waiting_for: NOBODY,
            finished: true,
            completion: 0.0,
            wait: 0.0,
            envelope: Aabb { min: home, max: home },
            down_until: f64::NEG_INFINITY,
            clean: false,
        }
    }

    /// In a motion at `t` (a motion that ends exactly at `t` does not count).
    #[inline]
    fn in_motion(&self, t: f64) -> bool {
        t < self.cur_end
    }

    /// Finished and parked, or down in place, at `t`.
    #[inline]
    fn parked(&self, t: f64) -> bool {
        (self.finished && t >= self.cur_end) || t < self.down_until
    }
}

/// Receives the events of a simulation. The evaluation mode uses a recorder
/// that does nothing, so both modes run the same code.
trait Recorder {
    /// An attempt of robot `k` to start its next motion at `t` was blocked by `blockers`.
    fn blocked(&mut self, k: RobotIndex, t: f64, blockers: &[RobotIndex]);
    /// Robot `k` started `motion` at `start`.
    fn started(&mut self, k: RobotIndex, motion: &Motion, start: f64, end: f64, deadlock: bool);
    /// A deadlock at `t` blocked robot `k`; `involved` lists the chain or the parked robot.
    fn deadlock(&mut self, t: f64, k: RobotIndex, involved: &[RobotIndex]);
    /// Robot `k` is about to attempt its next motion; `cursor` counts the
    /// events before this one. Only the snapshot recorder looks.
    #[inline(always)]
    fn attempt(&mut self, _k: RobotIndex, _cursor: Cursor, _states: &[RobotState], _queue: &StartQueue) {}
}

/// Where an event loop stands, apart from the robots' states and the queue.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
struct Cursor {
    /// The next insertion number.
    order: u64,
    /// Deadlocks so far.
    deadlocks: u32,
    /// Events handled so far.
    events: u64,
}

/// The recorder of the evaluation mode.
struct NoRecord;

impl Recorder for NoRecord {
    #[inline(always)]
    fn blocked(&mut self, _: RobotIndex, _: f64, _: &[RobotIndex]) {}
    #[inline(always)]
    fn started(&mut self, _: RobotIndex, _: &Motion, _: f64, _: f64, _: bool) {}
    #[inline(always)]
    fn deadlock(&mut self, _: f64, _: RobotIndex, _: &[RobotIndex]) {}
}

/// One executed motion on the timeline: who, where and when.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Span {
    /// The robot.
    pub robot: RobotIndex,
    /// Position at the start.
    pub from: Vec2,
    /// Position at the end.
    pub to: Vec2,
    /// Start time, s.
    pub start: f64,
    /// End time, s.
    pub end: f64,
}

/// The recorder of the timeline mode.
struct SpanRecorder {
    spans: Vec<Span>,
}

impl Recorder for SpanRecorder {
    #[inline(always)]
    fn blocked(&mut self, _: RobotIndex, _: f64, _: &[RobotIndex]) {}
    #[inline]
    fn started(&mut self, k: RobotIndex, motion: &Motion, start: f64, end: f64, _: bool) {
        self.spans.push(Span { robot: k, from: motion.from, to: motion.to, start, end });
    }
    #[inline(always)]
    fn deadlock(&mut self, _: f64, _: RobotIndex, _: &[RobotIndex]) {}
}

/// The recorder of the trace mode.
struct TraceRecorder<'l> {
    layout: &'l Layout,
    first_fail: Vec<Option<f64>>,
    /// The robots each robot has been blocked by since its last start: a few
    /// of its neighbours, never a row of all robots.
    waited_for: Vec<Vec<RobotIndex>>,
    motions: Vec<MotionRecord>,
    deadlocks: Vec<DeadlockEvent>,
}

impl<'l> TraceRecorder<'l> {
    fn new(layout: &'l Layout) -> Self {
        let n = layout.robots.len();
        TraceRecorder {
            layout,
            first_fail: vec![None; n],
            waited_for: vec![Vec::new(); n],
            motions: Vec::new(),
            deadlocks: Vec::new(),
        }
    }

    fn ids(&self, robots: impl Iterator<Item = RobotIndex>) -> Vec<String> {
        robots.map(|r| self.layout.robots[r].id.clone()).collect()
    }
}

impl Recorder for TraceRecorder<'_> {
    fn blocked(&mut self, k: RobotIndex, t: f64, blockers: &[RobotIndex]) {
        self.first_fail[k].get_or_insert(t);
        let waited = &mut self.waited_for[k];
        for &b in blockers {
            if !waited.contains(&b) {
                waited.push(b);
            }
        }
    }

    fn started(&mut self, k: RobotIndex, motion: &Motion, start: f64, end: f64, deadlock: bool) {
        let wait_before = self.first_fail[k].take().map_or(0.0, |t0| start - t0);
        let mut waited = std::mem::take(&mut self.waited_for[k]);
        waited.sort_unstable();
        self.motions.push(MotionRecord {
            robot: self.layout.robots[k].id.clone(),
            weld: motion.weld_index().map(|w| self.layout.welds[w].id.clone()),
            kind: motion.kind,
            start,
            end,
            from: motion.from,
            to: motion.to,
            wait_before,
            waited_for: self.ids(waited.into_iter()),
            deadlock,
            robot_index: k,
        });
    }

    fn deadlock(&mut self, t: f64, k: RobotIndex, involved: &[RobotIndex]) {
        self.deadlocks.push(DeadlockEvent {
            time: t,
            robot: self.layout.robots[k].id.clone(),
            involved: self.ids(involved.iter().copied()),
        });
    }
}

/// A simulator for one layout. It owns reusable buffers: after the first
/// call on a plan of a given size, [`Simulator::evaluate`] allocates nothing
/// but the motion template of a (robot, weld) pair it has not loaded before.
pub struct Simulator<'l> {
    layout: &'l Layout,
    lambda: f64,
    delta_along: f64,
    delta_across: f64,
    neighbours: Neighbours,
    /// Each robot's motions, as steps: a motion's start point is where its
    /// robot stands when it starts it ([`step`]). Nor is a motion's start
    /// region D_k stored: the loop derives it when the robot attempts the
    /// motion, from the motion, that position and the heading of the last
    /// move the robot started ([`start_region`]), which is the region the
    /// expansion defines. 48 bytes per motion to load and to read, against
    /// 64 for a whole motion and 144 for one with its region.
    motions: Vec<Vec<Step>>,
    /// The expansion of a robot without a service position (a buffer kept
    /// for reuse).
    expansion: Vec<Motion>,
    /// The earliest start of every motion (a late workpiece's `not_before`
    /// holds back its approach); empty without a start state.
    earliest: Vec<Vec<f64>>,
    /// Whether any motion has an earliest start: only a layout with a start
    /// state sets them, so the loop reads `earliest` only then.
    timed: bool,
    /// The sequences whose motions `motions` holds, when `loaded_valid`:
    /// the incremental evaluations rebuild only the robots whose sequence
    /// differs from them.
    loaded: Vec<Vec<WeldIndex>>,
    loaded_valid: bool,
    /// For a run with a bound only: the duration of each motion and all its
    /// robot's motions after it, a lower bound on the robot's completion
    /// from the moment it attempts that motion (waits only add). Emptied
    /// whenever its robot's motions change, and filled again only then.
    remaining: Vec<Vec<f64>>,
    /// The run gives up once its J is certain to exceed this (+∞: never).
    abandon_above: f64,
    last_deadlocks: u32,
    /// Queue events (starts and blocked attempts) of the last simulation.
    last_events: u64,
    /// Events the last incremental evaluation took from a snapshot.
    last_resumed_at: u64,
    /// The time of the attempt at which the last bounded run gave up
    /// (+∞ for a run that did not).
    abandoned_at: f64,
    states: Vec<RobotState>,
    outcomes: Vec<RobotOutcome>,
    /// The start queue: each robot's pending start, by (time, insertion number).
    queue: StartQueue,
    blockers: Vec<RobotIndex>,
    chain: Vec<RobotIndex>,
    /// Whether each robot starts clean at home (no neighbour's home region
    /// interferes with its own); all false when static starts are checked.
    clean_at_home: Vec<bool>,
    /// Whether a robot can be clean, and then starts its static motions
    /// unchecked.
    skip_static_checks: bool,
    /// The motions of each (robot, weld) pair, and of each robot's return
    /// home, built once and copied at every load.
    templates: Templates,
}

/// For each robot, the robots whose reach rectangles, each grown by the
/// largest distance a region extends from its robot's segment, overlap its
/// own, in layout order. Found by a grid, not by comparing every pair; a
/// crowd too large to list is "everyone" (see [`Neighbours`]).
pub fn neighbour_lists(layout: &Layout) -> Neighbours {
    let margin = layout.interference.reach_margin();
    let grown: Vec<_> = layout.robots.iter().map(|r| r.reach.grown(margin)).collect();
    Neighbours::of_boxes(&grown)
}

impl<'l> Simulator<'l> {
    /// Builds a simulator for `layout` with deadlock penalty `lambda`.
    pub fn new(layout: &'l Layout, lambda: f64) -> Simulator<'l> {
        Simulator::with_options(layout, lambda, SimulatorOptions::default())
    }

    /// Builds a simulator with explicit options.
    pub fn with_options(layout: &'l Layout, lambda: f64, options: SimulatorOptions) -> Simulator<'l> {
        let n = layout.robots.len();
        let neighbours = if !layout.interference.enabled {
            Neighbours::none(n)
        } else if options.all_pairs {
            Neighbours::Everyone(n)
        } else {
            neighbour_lists(layout)
        };
        let (d1, d2) = (layout.interference.delta_along, layout.interference.delta_across);
        let home_region = |r: RobotIndex| Region::stationary(layout.robots[r].home, Vec2::UNIT_X, d1, d2);
        let clean_at_home = (0..n)
            .map(|k| {
                !options.check_static_motions
                    && neighbours.of(k).all(|m| !regions_interfere(&home_region(k), &home_region(m)))
            })
            .collect();
        Simulator {
            layout,
            lambda,
            delta_along: layout.interference.delta_along,
            delta_across: layout.interference.delta_across,
            neighbours,
            motions: vec![Vec::new(); n],
            expansion: Vec::new(),
            earliest: vec![Vec::new(); n],
            timed: layout.start.is_some(),
            loaded: vec![Vec::new(); n],
            loaded_valid: false,
            remaining: vec![Vec::new(); n],
            abandon_above: f64::INFINITY,
            last_deadlocks: 0,
            last_events: 0,
            last_resumed_at: 0,
            abandoned_at: f64::INFINITY,
            states: vec![RobotState::parked_at_home(Vec2::UNIT_X); n],
            outcomes: vec![RobotOutcome::default(); n],
            queue: StartQueue::new(n, options.queue),
            blockers: Vec::with_capacity(n),
            chain: Vec::with_capacity(n + 1),
            clean_at_home,
            skip_static_checks: !options.check_static_motions,
            templates: Templates::new(layout),
        }
    }

    /// The layout this simulator was built for.
    pub fn layout(&self) -> &'l Layout {
        self.layout
    }

    /// The deadlock penalty λ.
    pub fn lambda(&self) -> f64 {
        self.lambda
    }

    /// The robots the broad phase compares with each robot.
    pub fn neighbours(&self) -> &Neighbours {
        &self.neighbours
    }

    /// Simulates `plan` and returns its summary figures. Per-robot figures are
    /// then available from [`Simulator::robot_outcomes`].
    pub fn evaluate(&mut self, plan: &Plan) -> Result<Outcome, SimulationError> {
        self.load(plan)?;
        self.run(&mut NoRecord)
    }

    /// Simulates `plan` with every motion's duration multiplied by
    /// `factor(robot, motion)`. The plan's order and the priority rules are
    /// unchanged: it is the same simulator with perturbed durations.
    pub fn evaluate_perturbed(
        &mut self,
        plan: &Plan,
        factor: &mut dyn FnMut(RobotIndex, &Motion) -> f64,
    ) -> Result<Outcome, SimulationError> {
        self.load(plan)?;
        self.perturb(factor)?;
        self.run(&mut NoRecord)
    }

    /// Simulates `plan` and fills `spans` with every executed motion in start
    /// order, reusing its allocation: the timeline without the trace's ids.
    pub fn timeline(&mut self, plan: &Plan, spans: &mut Vec<Span>) -> Result<Outcome, SimulationError> {
        self.load(plan)?;
        spans.clear();
        let mut rec = SpanRecorder { spans: std::mem::take(spans) };
        let out = self.run(&mut rec);
        *spans = rec.spans;
        out
    }

    fn perturb(&mut self, factor: &mut dyn FnMut(RobotIndex, &Motion) -> f64) -> Result<(), SimulationError> {
        self.loaded_valid = false;
        self.remaining.iter_mut().for_each(Vec::clear);
        for r in 0..self.motions.len() {
            let mut at = self.start_position(r);
            for m in self.motions[r].iter_mut() {
                let f = factor(r, &m.motion(at));
                if !(f.is_finite() && f > 0.0) {
                    return Err(SimulationError::BadFactor(f));
                }
                m.duration *= f;
                at = m.to;
            }
        }
        Ok(())
    }

    /// Simulates `plan` and records every executed motion and deadlock.
    pub fn trace(&mut self, plan: &Plan) -> Result<Trace, SimulationError> {
        self.load(plan)?;
        self.record_trace()
    }

    /// [`Simulator::trace`] with every motion's duration multiplied by
    /// `factor(robot, motion)`, as in [`Simulator::evaluate_perturbed`].
    pub fn trace_perturbed(
        &mut self,
        plan: &Plan,
        factor: &mut dyn FnMut(RobotIndex, &Motion) -> f64,
    ) -> Result<Trace, SimulationError> {
        self.load(plan)?;
        self.perturb(factor)?;
        self.record_trace()
    }

    /// Runs the loaded motions, recording every motion and deadlock.
    fn record_trace(&mut self) -> Result<Trace, SimulationError> {
        let mut rec = TraceRecorder::new(self.layout);
        self.run(&mut rec)?;
        Ok(Trace { summary: self.summary(), motions: rec.motions, deadlocks: rec.deadlocks })
    }

    /// Simulates `plan` and returns the full summary with per-robot figures.
    pub fn summarize(&mut self, plan: &Plan) -> Result<Summary, SimulationError> {
        self.evaluate(plan)?;
        Ok(self.summary())
    }

    /// How many events the start queue handed out in the last simulation:
    /// every start and every blocked attempt. The unit of "cost per event".
    pub fn last_events(&self) -> u64 {
        self.last_events
    }

    /// Per-robot figures of the last simulation, in layout order.
    pub fn robot_outcomes(&self) -> &[RobotOutcome] {
        &self.outcomes
    }

    /// The full summary of the last simulation.
    pub fn summary(&self) -> Summary {
        let robots: Vec<RobotSummary> = self
            .layout
            .robots
            .iter()
            .zip(&self.outcomes)
            .map(|(r, o)| RobotSummary {
                id: r.id.clone(),
                completion_time: o.completion,
                wait_time: o.wait,
                welds: o.welds,
            })
            .collect();
        let outcome = self.last_outcome();
        Summary {
            makespan: outcome.makespan,
            deadlocks: outcome.deadlocks,
            objective: outcome.objective,
            total_wait: outcome.total_wait,
            robots,
        }
    }

    fn last_outcome(&self) -> Outcome {
        let makespan = self.outcomes.iter().map(|o| o.completion).fold(0.0, f64::max);
        let total_wait = self.outcomes.iter().map(|o| o.wait).sum();
        let deadlocks = self.last_deadlocks;
        Outcome { makespan, deadlocks, objective: makespan + self.lambda * f64::from(deadlocks), total_wait }
    }

    /// Expands the plan into motion buffers and resets the robot states.
    fn load(&mut self, plan: &Plan) -> Result<(), SimulationError> {
        let n = self.layout.robots.len();
        if plan.sequences.len() != n {
            return Err(SimulationError::PlanShape { plan: plan.sequences.len(), layout: n });
        }
        let layout = self.layout;
        if let Some(start) = &layout.start {
            self.loaded_valid = false;
            self.remaining.iter_mut().for_each(Vec::clear);
            self.load_from(start, plan);
            return Ok(());
        }
        for (r, seq) in plan.sequences.iter().enumerate() {
            self.load_robot(r, seq, 0);
        }
        self.loaded_valid = true;
        Ok(())
    }

    /// [`Simulator::load`] that keeps the motions of every robot whose
    /// sequence is the one loaded last: the incremental evaluations'
    /// candidates differ from each other in a few robots.
    fn load_changed(&mut self, plan: &Plan) -> Result<(), SimulationError> {
        if !self.loaded_valid || plan.sequences.len() != self.loaded.len() || self.layout.start.is_some() {
            return self.load(plan);
        }
        for (r, seq) in plan.sequences.iter().enumerate() {
            if self.loaded[r] != *seq {
                let kept = self.loaded[r].iter().zip(seq).take_while(|(a, b)| a == b).count();
                self.load_robot(r, seq, kept);
            }
        }
        Ok(())
    }

    /// Where robot `r` stands before its first motion: home, or where the
    /// layout's start state has it. Its first motion starts there.
    fn start_position(&self, r: RobotIndex) -> Vec2 {
        match &self.layout.start {
            Some(start) => start.robots[r].to,
            None => self.layout.robots[r].home,
        }
    }

    /// Robot `r`'s loaded motions, start points included.
    #[cfg(test)]
    fn loaded_motions(&self, r: RobotIndex) -> Vec<Motion> {
        step::motions_of(self.start_position(r), &self.motions[r]).collect()
    }

    /// Builds robot `r`'s motions for `seq`: copied from the templates when
    /// the robot has a service position, else by expanding the whole sequence.
    /// The motions it holds are those loaded for a sequence whose first
    /// `kept` welds are `seq`'s (0 when they may be anything else); with the
    /// templates, those welds' motions are kept as they are.
    fn load_robot(&mut self, r: RobotIndex, seq: &[WeldIndex], kept: usize) {
        let layout = self.layout;
        let robot = &layout.robots[r];
        let motions = &mut self.motions[r];
        match robot.service_position {
            Some(service) => self.templates.load(layout, (r, service), seq, kept, motions),
            None => {
                build_motions(layout, r, seq, &mut self.expansion);
                steps_of(&self.expansion, motions);
            }
        }
        self.outcomes[r] = RobotOutcome { completion: 0.0, wait: 0.0, welds: seq.len() };
        self.loaded[r].clear();
        self.loaded[r].extend_from_slice(seq);
        self.remaining[r].clear();
    }
}

/// Where a moving robot is at `t`: linear in time between its start and end.
#[inline]
fn position_on_move(s: &RobotState, t: f64) -> Vec2 {
    let f = ((t - s.cur_start) / (s.cur_end - s.cur_start)).clamp(0.0, 1.0);
    s.cur_from.lerp(s.pos, f)
}

/// The region a robot in state `s` occupies at time `t`: its shrinking sweep
/// while it moves, else the rectangle around its position along its heading.
#[inline]
fn region_of(s: &RobotState, t: f64, delta_along: f64, delta_across: f64) -> Region {
    if s.cur_moving && s.in_motion(t) {
        Region::sweep(position_on_move(s, t), s.pos, s.heading, delta_along, delta_across)
    } else {
        Region::stationary(s.pos, s.heading, delta_along, delta_across)
    }
}

/// Whether the region of a robot in state `s` at `t` interferes with `dk`,
/// whose bounding box is `bounds`: the envelope test first, as it is cheap.
#[inline(always)]
fn blocks(s: &RobotState, dk: &Region, bounds: &Aabb, t: f64, delta_along: f64, delta_across: f64) -> bool {
    !bounds.disjoint(&s.envelope) && regions_interfere(dk, &region_of(s, t, delta_along, delta_across))
}

impl Simulator<'_> {
    /// Upper bound on events before the loop gives up: far above anything a
    /// terminating run needs, so it only guards against a defect. It also
    /// keeps every insertion number (at most one per event after one per
    /// robot) within what the start queue holds.
    fn event_limit(&self) -> u64 {
        let motions: usize = self.motions.iter().map(Vec::len).sum();
        let robots = self.layout.robots.len();
        let n = robots as u64;
        let limit = 1_000_000u64.saturating_add((motions as u64 + 1).saturating_mul(64).saturating_mul(n + 1));
        limit.min(StartQueue::max_order(robots) - n - 1)
    }

    /// Runs the event loop on the loaded motions.
    fn run<R: Recorder>(&mut self, rec: &mut R) -> Result<Outcome, SimulationError> {
        let cursor = self.begin();
        self.resume(cursor, rec)
    }

    /// Puts every robot at home and queues those with motions.
    fn begin(&mut self) -> Cursor {
        let layout = self.layout;
        if let Some(start) = &layout.start {
            return self.begin_from(start);
        }
        let mut order: u64 = 0;
        self.queue.clear();
        for (r, robot) in self.layout.robots.iter().enumerate() {
            let mut s = RobotState::parked_at_home(robot.home);
            s.envelope = Region::stationary(robot.home, Vec2::UNIT_X, self.delta_along, self.delta_across).aabb();
            s.clean = self.clean_at_home[r];
            if let Some(&first) = self.motions[r].first() {
                s.step = first;
                s.finished = false;
                self.queue.push(r, 0.0, order);
                order += 1;
            }
            self.states[r] = s;
        }
        Cursor { order, deadlocks: 0, events: 0 }
    }

    /// Runs the event loop from `cursor` and the current states and queue.
    fn resume<R: Recorder>(&mut self, cursor: Cursor, rec: &mut R) -> Result<Outcome, SimulationError> {
        // Without a bound the loop never gives up.
        self.resume_within::<R, false>(cursor, rec)?.ok_or(SimulationError::NoProgress(self.last_events))
    }

    /// Sets `remaining` from the loaded motions, for a run with a bound:
    /// only for the robots whose motions changed since it was last set.
    fn fill_remaining(&mut self) {
        for (remaining, motions) in self.remaining.iter_mut().zip(&self.motions) {
            if remaining.len() == motions.len() {
                continue;
            }
            remaining.resize(motions.len(), 0.0);
            let mut after = 0.0;
            for (r, m) in remaining.iter_mut().zip(motions).rev() {
                after += m.duration;
                *r = after;
            }
        }
    }

    /// [`Simulator::resume`], which, when `BOUNDED`, gives up and returns
    /// `None` as soon as J is certain to exceed `abandon_above`: a robot that
    /// attempts motion i at t completes no earlier than t + `remaining[i]`
    /// (a blocked one, re-queued at t', no earlier than t' + `remaining[i]`),
    /// and every deadlock so far costs λ.
    fn resume_within<R: Recorder, const BOUNDED: bool>(
        &mut self,
        cursor: Cursor,
        rec: &mut R,
    ) -> Result<Option<Outcome>, SimulationError> {
        let Cursor { mut order, mut deadlocks, mut events } = cursor;
        let limit = self.event_limit();
        let mut latest = 0.0f64;
        self.abandoned_at = f64::INFINITY;
        // The first robot stays queued while it is handled; every branch below
        // re-queues or drops it.
        while let Some((k, t)) = self.queue.first() {
            rec.attempt(k, Cursor { order, deadlocks, events }, &self.states, &self.queue);
            events += 1;
            if events > limit {
                return Err(SimulationError::NoProgress(events));
            }
            if BOUNDED {
                latest = latest.max(t + self.remaining[k][self.states[k].next]);
                if latest + self.lambda * f64::from(deadlocks) > self.abandon_above {
                    self.abandoned_at = t;
                    self.last_events = events;
                    return Ok(None);
                }
            }
            let s = &self.states[k];
            let m = &s.step;
            let dk = start_region(&m.motion(s.pos), s.heading, self.delta_along, self.delta_across);
            let dk_bounds = dk.aabb();
            if s.clean && !m.is_move() {
                self.start(k, t, &dk_bounds, false, &mut order, rec);
                continue;
            }
            self.collect_blockers(k, &dk, &dk_bounds, t);
            if self.blockers.is_empty() {
                self.states[k].clean = self.skip_static_checks;
                self.start(k, t, &dk_bounds, false, &mut order, rec);
                continue;
            }
            rec.blocked(k, t, &self.blockers);
            if self.find_deadlock(k, t) {
                deadlocks += 1;
                rec.deadlock(t, k, &self.chain);
                self.states[k].clean = false;
                for &b in &self.blockers {
                    self.states[b].clean = false;
                }
                self.start(k, t, &dk_bounds, true, &mut order, rec);
                continue;
            }
            let mut resume = t;
            for i in 0..self.blockers.len() {
                let m = self.blockers[i];
                resume = resume.max(self.release_time(m, &dk, t));
            }
            if BOUNDED {
                // The robot attempts again no earlier than `resume`.
                latest = latest.max(resume + self.remaining[k][self.states[k].next]);
            }
            let s = &mut self.states[k];
            s.waiting_for = self.blockers[0];
            s.wait += resume - t;
            self.queue.requeue_first(k, resume, order);
            order += 1;
        }
        for (o, s) in self.outcomes.iter_mut().zip(&self.states) {
            o.completion = s.completion;
            o.wait = s.wait;
        }
        self.last_deadlocks = deadlocks;
        self.last_events = events;
        Ok(Some(self.last_outcome()))
    }

    /// The region robot `m` occupies at time `t`.
    #[inline]
    fn region_at(&self, m: RobotIndex, t: f64) -> Region {
        region_of(&self.states[m], t, self.delta_along, self.delta_across)
    }

    /// Fills `self.blockers` with the robots whose region at `t` interferes
    /// with `dk`, in layout order. Without interference every robot's list
    /// of neighbours is empty ([`Neighbours::none`]).
    #[inline(always)]
    fn collect_blockers(&mut self, k: RobotIndex, dk: &Region, bounds: &Aabb, t: f64) {
        self.blockers.clear();
        let (d1, d2) = (self.delta_along, self.delta_across);
        let listed = match &self.neighbours {
            Neighbours::Lists { offsets, members } => &members[offsets[k]..offsets[k + 1]],
            Neighbours::Everyone(n) => {
                for m in (0..*n).filter(|&m| m != k) {
                    if blocks(&self.states[m], dk, bounds, t, d1, d2) {
                        self.blockers.push(m);
                    }
                }
                return;
            }
        };
        for &m in listed {
            if blocks(&self.states[m], dk, bounds, t, d1, d2) {
                self.blockers.push(m);
            }
        }
    }

    /// Whether the blocked start of `k` at `t` is a deadlock; fills `self.chain`
    /// with the robots involved.
    fn find_deadlock(&mut self, k: RobotIndex, t: f64) -> bool {
        self.chain.clear();
        if let Some(&m) = self.blockers.iter().find(|&&m| self.states[m].parked(t)) {
            self.chain.push(m);
            return true;
        }
        for &m in &self.blockers {
            self.chain.clear();
            self.chain.push(m);
            let mut x = m;
            loop {
                let y = self.states[x].waiting_for;
                if y == NOBODY {
                    break;
                }
                if y == k || self.chain.contains(&y) {
                    return true;
                }
                self.chain.push(y);
                x = y;
            }
        }
        self.chain.clear();
        false
    }

    /// The time from which blocker `m` no longer stands in the way of `dk`.
    fn release_time(&self, m: RobotIndex, dk: &Region, t: f64) -> f64 {
        let s = &self.states[m];
        if !s.in_motion(t) {
            // Waiting or between motions: its own pending start comes first.
            let pending = self.queue.pending(m);
            return if pending.is_finite() { pending } else { t };
        }
        if !s.cur_moving {
            return s.cur_end;
        }
        let end = s.cur_end;
        let mut at = self.release_estimate(s, dk).clamp(t, end);
        // Make the time one at which the test itself reports no interference.
        let mut step = (at.abs() * f64::EPSILON).max(1e-12);
        while at < end && regions_interfere(dk, &self.region_at(m, at)) {
            at += step;
            step *= 2.0;
        }
        at.min(end)
    }

    /// The earliest time at which the shrinking region of the moving robot `s`
    /// stops interfering with `dk`, in closed form: per separating axis, the rear
    /// edge's projection moves linearly, and the axis separates once the
    /// penetration on it falls to the threshold.
    fn release_estimate(&self, s: &RobotState, dk: &Region) -> f64 {
        let fraction = sweep_clear_fraction(s.cur_from, s.pos, s.heading, self.delta_along, self.delta_across, dk);
        s.cur_end.min(s.cur_start + fraction * (s.cur_end - s.cur_start))
    }

    /// Starts robot `k`'s next motion at `t`; `k` is the queue's first.
    #[inline(always)]
    fn start<R: Recorder>(
        &mut self,
        k: RobotIndex,
        t: f64,
        dk_bounds: &Aabb,
        deadlock: bool,
        order: &mut u64,
        rec: &mut R,
    ) {
        let s = &mut self.states[k];
        s.envelope = *dk_bounds;
        let m = s.step;
        let from = s.pos;
        let end = t + m.duration;
        s.cur_start = t;
        s.cur_end = end;
        s.cur_from = from;
        s.cur_moving = m.is_move();
        if s.cur_moving {
            s.heading = m.axis;
        }
        s.pos = m.to;
        s.waiting_for = NOBODY;
        s.next += 1;
        if let Some(&step) = self.motions[k].get(s.next) {
            s.step = step;
            let at = if self.timed { self.earliest[k].get(s.next).map_or(end, |&e| end.max(e)) } else { end };
            self.queue.requeue_first(k, at, *order);
            *order += 1;
        } else {
            s.finished = true;
            s.completion = end;
            self.queue.drop_first();
        }
        rec.started(k, &m.motion(from), t, end, deadlock);
    }
}

#[cfg(test)]
#[path = "simulator_scenarios.rs"]
mod scenarios;

#[path = "simulator_snapshot.rs"]
mod snapshot;

#[path = "simulator_step.rs"]
mod step;
use step::{Step, steps_of};

#[path = "simulator_templates.rs"]
mod templates;
pub use snapshot::Snapshots;
use templates::Templates;

#[path = "simulator_start.rs"]
mod from_start;
pub use from_start::StateError;

/// The loop derives each motion's start region when its robot attempts it;
/// these tests hold that region to the expansion's ([`start_regions_from`]).
#[cfg(test)]
mod derived_regions {
    use rand::SeedableRng;
    use rand::seq::SliceRandom;

    use super::*;
    use crate::domain::examples::example;
    use crate::domain::motion::start_regions_from;
    use crate::domain::optimizer::operators::GaRng;
    use crate::domain::start_state::{Availability, WhenDown};

    /// Every attempt: who, which motion, and the heading and position the loop had.
    struct Attempts(Vec<(RobotIndex, usize, Vec2, Vec2)>);

    impl Recorder for Attempts {
        fn blocked(&mut self, _: RobotIndex, _: f64, _: &[RobotIndex]) {}
        fn started(&mut self, _: RobotIndex, _: &Motion, _: f64, _: f64, _: bool) {}
        fn deadlock(&mut self, _: f64, _: RobotIndex, _: &[RobotIndex]) {}
        fn attempt(&mut self, k: RobotIndex, _: Cursor, states: &[RobotState], _: &StartQueue) {
            self.0.push((k, states[k].next, states[k].heading, states[k].pos));
        }
    }

    /// Runs `plan` and compares the region of every attempt, derived from
    /// the step, the robot's position and its heading, with the expansion's
    /// start region of that motion (so the position is the expansion's start
    /// point, bit for bit); `heading` is each robot's heading before its first
    /// motion. Returns the attempts checked.
    fn check(sim: &mut Simulator<'_>, plan: &Plan, heading: impl Fn(RobotIndex) -> Vec2) -> usize {
        sim.load(plan).unwrap();
        let mut attempts = Attempts(Vec::new());
        sim.run(&mut attempts).unwrap();
        let (d1, d2) = (sim.delta_along, sim.delta_across);
        let layout = sim.layout;
        let expansion = |r: RobotIndex| {
            let mut motions = Vec::new();
            match &layout.start {
                Some(start) => start.motions(layout, r, &plan.sequences[r], &mut motions),
                None => build_motions(layout, r, &plan.sequences[r], &mut motions),
            }
            motions
        };
        let expected: Vec<Vec<Region>> = (0..plan.sequences.len())
            .map(|r| start_regions_from(heading(r), &expansion(r), d1, d2).collect())
            .collect();
        for &(k, next, h, at) in &attempts.0 {
            let step = &sim.motions[k][next];
            assert_eq!(start_region(&step.motion(at), h, d1, d2), expected[k][next], "robot {k}, motion {next}");
        }
        attempts.0.len()
    }

    #[test]
    fn every_attempt_derives_the_expansions_start_region() {
        let (layout, naive) = example("trans-panel.json", "trans-panel.plan.json");
        let mut sim = Simulator::new(&layout, DEFAULT_LAMBDA);
        let mut rng = GaRng::seed_from_u64(11);
        let mut plan = naive.clone();
        let mut checked = 0;
        for _ in 0..30 {
            checked += check(&mut sim, &plan, |_| Vec2::UNIT_X);
            plan.sequences.iter_mut().for_each(|seq| seq.shuffle(&mut rng));
        }
        assert!(checked > 30 * 1000, "{checked} attempts");
        // From a start state, mid-cycle, each robot's first heading is the state's.
        let state = sim.state_at(&naive, 1200.0, &[]).unwrap();
        let residual = state.residual(&layout).unwrap();
        let rest = residual.project(&layout, &naive);
        let start = residual.layout.start.clone().unwrap();
        let mut sim = Simulator::new(&residual.layout, DEFAULT_LAMBDA);
        assert!(check(&mut sim, &rest, |r| start.robots[r].heading) > 100);
        // A robot down in place mid-motion goes on with the rest of its
        // motion from where it stopped.
        for r in 0..layout.robots.len() {
            let down = [(r, Availability::Until(1500.0), WhenDown::InPlace)];
            let state = Simulator::new(&layout, DEFAULT_LAMBDA).state_at(&naive, 1234.5, &down).unwrap();
            let residual = state.residual(&layout).unwrap();
            let rest = residual.project(&layout, &naive);
            let start = residual.layout.start.clone().unwrap();
            let mut sim = Simulator::new(&residual.layout, DEFAULT_LAMBDA);
            assert!(check(&mut sim, &rest, |r| start.robots[r].heading) > 100);
        }
        // A weld that starts at the service position: its static motions
        // before its first move stand along the last weld's heading.
        let layout = super::templates::tests::edges();
        let mut sim = Simulator::new(&layout, DEFAULT_LAMBDA);
        for seqs in [[vec![0, 1], vec![3, 0, 2], vec![1, 0, 2, 3]], [vec![], vec![2, 0, 1], vec![3, 2, 1, 0]]] {
            let plan = Plan { sequences: seqs.to_vec() };
            assert!(check(&mut sim, &plan, |_| Vec2::UNIT_X) > 10);
        }
    }
}

#[cfg(test)]
mod scale {
    use serde_json::{Value, json};

    use super::*;

    /// `n` robots in a row of 400 mm areas, each reaching 100 mm into its
    /// neighbours' areas, δ1 = δ2 = 100 mm: grown by √2·100 mm, each reach
    /// meets those of the two robots on either side and no others.
    fn row_of_robots(n: usize, welds: Value) -> Layout {
        let robots: Vec<Value> = (0..n)
            .map(|i| {
                let x0 = 200.0 * i as f64;
                json!({"id": format!("R{i}"), "home": [x0 + 100.0, 250],
                       "reach": {"min": [(x0 - 50.0).max(0.0), 0], "max": [x0 + 250.0, 500]}})
            })
            .collect();
        Layout::from_value_within(
            &json!({
                "table": {"width": 200.0 * n as f64 + 50.0, "height": 500},
                "defaults": {"travel_speed": 100, "weld_speed": 10, "descend_time": 1, "sense_time": 1,
                             "ascend_time": 1, "service_time": 0},
                "interference": {"delta_along": 50, "delta_across": 50},
                "robots": robots,
                "workpieces": [{"id": "P", "origin": [0, 0], "welds": welds}]
            }),
            &crate::domain::layout::LayoutLimits { max_robots: 100_000, ..Default::default() },
        )
        .unwrap()
    }

    /// The neighbour lists by definition, comparing every pair.
    fn all_pairs_lists(layout: &Layout) -> Vec<Vec<RobotIndex>> {
        let margin = layout.interference.reach_margin();
        let grown: Vec<_> = layout.robots.iter().map(|r| r.reach.grown(margin)).collect();
        (0..grown.len())
            .map(|k| (0..grown.len()).filter(|&j| j != k && grown[k].touches(&grown[j])).collect())
            .collect()
    }

    #[test]
    fn neighbour_lists_equal_the_all_pairs_definition() {
        let layout = row_of_robots(300, json!([{"id": "W1", "start": [50, 250], "end": [150, 250]}]));
        let neighbours = neighbour_lists(&layout);
        let lists: Vec<Vec<RobotIndex>> = (0..300).map(|k| neighbours.of(k).collect()).collect();
        assert_eq!(lists, all_pairs_lists(&layout));
        // Two on either side, fewer at the ends: 2·((n − 1) + (n − 2)) entries.
        assert_eq!(neighbours.stored_entries(), 2 * (299 + 298));
    }

    #[test]
    fn a_long_row_of_robots_costs_memory_linear_in_robots() {
        // 40 000 robots: all pairs would be 1.6·10⁹ comparisons and a
        // 40 000 × 40 000 table in the trace; the lists hold 4 per robot.
        let n = 40_000;
        let welds = json!([{"id": "W1", "start": [4225, 200], "end": [4225, 300]},
                           {"id": "W2", "start": [4175, 200], "end": [4175, 300], "robot": "R20"}]);
        let layout = row_of_robots(n, welds);
        let mut sim = Simulator::new(&layout, DEFAULT_LAMBDA);
        assert_eq!(sim.neighbours().stored_entries(), 2 * ((n - 1) + (n - 2)));
        assert!((0..n).all(|k| sim.neighbours().of(k).count() <= 4));
        assert_eq!(sim.neighbours().of(20).collect::<Vec<_>>(), vec![18, 19, 21, 22]);
        // R20 and R21 weld 50 mm apart at the same time: one waits for the other.
        let plan = Plan::from_value(&layout, &json!({"sequences": {"R20": ["W2"], "R21": ["W1"]}})).unwrap();
        let trace = sim.trace(&plan).unwrap();
        assert_eq!(trace.summary.robots.len(), n);
        assert!(trace.summary.total_wait > 0.0);
        let waited: Vec<&MotionRecord> = trace.motions.iter().filter(|m| m.wait_before > 0.0).collect();
        assert!(!waited.is_empty());
        assert!(waited.iter().all(|m| m.waited_for.len() == 1));
    }

    #[test]
    fn forty_thousand_robots_that_all_overlap_store_no_neighbour_lists() {
        // The denial of service of issue 9: every reach covers the whole
        // table. All pairs would be 1.6·10⁹ list entries (12.8 GB).
        let n = 40_000;
        let robots: Vec<Value> = (0..n)
            .map(|i| {
                json!({"id": format!("R{i}"), "home": [(i % 200) * 10, (i / 200) * 10],
                            "reach": {"min": [0, 0], "max": [2000, 2000]}})
            })
            .collect();
        let layout = Layout::from_value_within(&json!({
            "table": {"width": 2000, "height": 2000},
            "defaults": {"travel_speed": 100, "weld_speed": 10, "descend_time": 1, "sense_time": 1,
                         "ascend_time": 1, "service_time": 0},
            "interference": {"delta_along": 100, "delta_across": 100},
            "robots": robots,
            "workpieces": [{"id": "P", "origin": [0, 0], "welds": [{"id": "W1", "start": [1000, 1000], "end": [1200, 1000], "robot": "R0"}]}]
        }), &crate::domain::layout::LayoutLimits { max_robots: 100_000, ..Default::default() })
        .unwrap();
        let mut sim = Simulator::new(&layout, DEFAULT_LAMBDA);
        assert_eq!(sim.neighbours(), &Neighbours::Everyone(n));
        assert_eq!(sim.neighbours().stored_entries(), 0);
        // R0 travels among the parked robots: every start is a deadlock with a parked robot.
        let plan = Plan::from_value(&layout, &json!({"sequences": {"R0": ["W1"]}})).unwrap();
        let out = sim.evaluate(&plan).unwrap();
        assert!(out.deadlocks > 0);
        assert_eq!(sim.robot_outcomes().len(), n);
    }
}

//! Interlocked execution: a replay in which a step starts as soon as its
//! robot is free and every latch it waits for holds, under any durations.
//!
//! A latch's time is known once the step it names has started, so the run
//! is exact without a clock: each robot advances while the steps its next
//! step waits for have started, and otherwise waits on the robot it needs,
//! which wakes it when it starts a step. This gives the same start times as
//! an event-driven replay. A robot that can never advance (only possible for
//! a program with a cycle of waits) is reported as stuck, never skipped.
//!
//! After warm-up on a plan, [`Executor::run`] allocates nothing.

use crate::domain::layout::RobotIndex;
use crate::domain::motion::Motion;
use crate::domain::simulator::SimulationError;

use super::graph::DependencyGraph;
use super::latch::Latch;

/// One executed step.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct StepRun {
    /// Start time, s.
    pub start: f64,
    /// End time, s.
    pub end: f64,
    /// Time between the robot becoming free (its previous step's end, or 0) and this start, s.
    pub wait: f64,
    /// Index in the step's `wait_for` of the latch that held the wait, if it waited.
    pub held_by: Option<usize>,
}

/// The summary of one interlocked execution.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ExecutionOutcome {
    /// max over robots of the last step's end, s.
    pub makespan: f64,
    /// Sum of every step's wait, s.
    pub total_wait: f64,
    /// Some step never started: the program has a cycle of waits.
    pub stuck: bool,
}

/// The time at which `run`'s step reaches fraction `progress`: its start
/// for 0, its end for 1, and otherwise the first time `t` at which
/// `(t − start) / (end − start)` is at least `progress`, so that the
/// position read back from the times is never short of the latch.
pub fn reached_at(run: &StepRun, progress: f64) -> f64 {
    if progress <= 0.0 {
        return run.start;
    }
    if progress >= 1.0 {
        return run.end;
    }
    let d = run.end - run.start;
    let mut t = run.start + progress * d;
    while t < run.end && (t - run.start) / d < progress {
        t = t.next_up();
    }
    t.min(run.end)
}

/// Runs dependency graphs under given durations, reusing its buffers.
#[derive(Debug, Default)]
pub struct Executor {
    durations: Vec<Vec<f64>>,
    runs: Vec<Vec<StepRun>>,
    waiters: Vec<Vec<RobotIndex>>,
    stack: Vec<RobotIndex>,
}

impl Executor {
    /// An executor with empty buffers.
    pub fn new() -> Executor {
        Executor::default()
    }

    /// Executes `graph` with every step's duration multiplied by
    /// `factor(robot, motion)`. A factor must be a positive finite number.
    pub fn run(
        &mut self,
        graph: &DependencyGraph,
        factor: &mut dyn FnMut(RobotIndex, &Motion) -> f64,
    ) -> Result<ExecutionOutcome, SimulationError> {
        let n = graph.steps.robots.len();
        self.durations.resize_with(n, Vec::new);
        self.runs.resize_with(n, Vec::new);
        self.waiters.resize_with(n, Vec::new);
        for (r, steps) in graph.steps.robots.iter().enumerate() {
            let d = &mut self.durations[r];
            d.clear();
            for s in steps {
                let f = factor(r, &s.motion);
                if !(f.is_finite() && f > 0.0) {
                    return Err(SimulationError::BadFactor(f));
                }
                d.push(s.motion.duration * f);
            }
            self.runs[r].clear();
            self.waiters[r].clear();
        }
        self.stack.clear();
        self.stack.extend((0..n).rev());
        while let Some(r) = self.stack.pop() {
            self.advance(graph, r);
        }
        let mut outcome = ExecutionOutcome { makespan: 0.0, total_wait: 0.0, stuck: false };
        for (r, runs) in self.runs.iter().enumerate() {
            outcome.stuck |= runs.len() < self.durations[r].len();
            outcome.makespan = runs.last().map_or(outcome.makespan, |s| outcome.makespan.max(s.end));
            outcome.total_wait += runs.iter().map(|s| s.wait).sum::<f64>();
        }
        Ok(outcome)
    }

    /// Starts robot `r`'s steps until one needs a step not yet started.
    fn advance(&mut self, graph: &DependencyGraph, r: RobotIndex) {
        while self.runs[r].len() < self.durations[r].len() {
            let s = self.runs[r].len();
            let latches = &graph.wait_for[r][s];
            if let Some(l) = latches.iter().find(|l| self.runs[l.robot].len() <= l.at.step) {
                self.waiters[l.robot].push(r);
                return;
            }
            let free = self.runs[r].last().map_or(0.0, |p| p.end);
            let (mut start, mut held_by) = (free, None);
            for (i, l) in latches.iter().enumerate() {
                let t = self.reached(l);
                if t > start {
                    start = t;
                    held_by = Some(i);
                }
            }
            let end = start + self.durations[r][s];
            self.runs[r].push(StepRun { start, end, wait: start - free, held_by });
            self.stack.append(&mut self.waiters[r]);
        }
    }

    /// When the latch held in the last run. Its step must have started.
    pub fn reached(&self, latch: &Latch) -> f64 {
        reached_at(&self.runs[latch.robot][latch.at.step], latch.at.progress)
    }

    /// Every robot's executed steps in the last run, in order.
    pub fn runs(&self) -> &[Vec<StepRun>] {
        &self.runs
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_latch_time_reads_back_as_at_least_its_progress() {
        let run = StepRun { start: 1234.5678, end: 1240.1, wait: 0.0, held_by: None };
        for k in 1..1000 {
            let p = f64::from(k) / 1000.0 + 1e-17 * f64::from(k);
            let t = reached_at(&run, p);
            assert!((t - run.start) / (run.end - run.start) >= p, "{p}");
            assert!(t - (run.start + p * (run.end - run.start)) < 1e-9);
        }
        assert_eq!(reached_at(&run, 0.0), run.start);
        assert_eq!(reached_at(&run, 1.0), run.end);
    }
}

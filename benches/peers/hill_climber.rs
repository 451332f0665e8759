//! The order-only hill climber, the peer of the scaling benchmark (issue 13).
//!
//! It keeps the naive plan's assignment of welds to robots. Each step picks a
//! random robot and applies a random swap, move or reversal within its
//! sequence; it keeps the change when J does not get worse. One thread, the
//! full simulator for every step.

use std::time::Instant;

use rand::{RngExt, SeedableRng};
use rand_xoshiro::Xoshiro256PlusPlus;
use weldpath::domain::layout::Layout;
use weldpath::domain::naive::naive_plan;
use weldpath::domain::plan::Plan;
use weldpath::domain::simulator::{DEFAULT_LAMBDA, Outcome, SimulationError, Simulator};

/// The best J found by a given time.
#[derive(Debug, Clone, Copy)]
pub struct Checkpoint {
    /// Seconds since the climb started.
    pub elapsed_s: f64,
    /// Steps (simulations) so far.
    pub steps: u64,
    /// The best plan's figures.
    pub best: Outcome,
}

/// Climbs from the naive plan for `time_limit_s` seconds of wall time, and
/// reports the best at every time in `report_at_s` (ascending) and at the end.
pub fn climb(
    layout: &Layout,
    seed: u64,
    time_limit_s: f64,
    report_at_s: &[f64],
) -> Result<(Plan, Vec<Checkpoint>), SimulationError> {
    let mut rng = Xoshiro256PlusPlus::seed_from_u64(seed);
    let mut sim = Simulator::new(layout, DEFAULT_LAMBDA);
    let mut plan = naive_plan(layout);
    let mut best = sim.evaluate(&plan)?;
    let movable: Vec<usize> = (0..plan.sequences.len()).filter(|&r| plan.sequences[r].len() >= 2).collect();
    let started = Instant::now();
    let mut checkpoints = Vec::new();
    let mut next_report = 0;
    let mut steps = 0u64;
    loop {
        let elapsed_s = started.elapsed().as_secs_f64();
        while next_report < report_at_s.len() && elapsed_s >= report_at_s[next_report] {
            checkpoints.push(Checkpoint { elapsed_s, steps, best });
            next_report += 1;
        }
        if elapsed_s >= time_limit_s || movable.is_empty() {
            checkpoints.push(Checkpoint { elapsed_s, steps, best });
            return Ok((plan, checkpoints));
        }
        let r = movable[rng.random_range(0..movable.len())];
        let n = plan.sequences[r].len();
        let (i, j) = (rng.random_range(0..n), rng.random_range(0..n));
        let kind = rng.random_range(0..3u8);
        let before = plan.sequences[r].clone();
        let seq = &mut plan.sequences[r];
        match kind {
            0 => seq.swap(i, j),
            1 => {
                let w = seq.remove(i);
                seq.insert(j, w);
            }
            _ => seq[i.min(j)..=i.max(j)].reverse(),
        }
        steps += 1;
        let out = sim.evaluate(&plan)?;
        if out.objective <= best.objective {
            best = out;
        } else {
            plan.sequences[r] = before;
        }
    }
}

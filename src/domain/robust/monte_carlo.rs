//! Monte Carlo robustness: the same plan re-simulated under perturbed motion
//! durations. Each scenario's factor for a motion depends only on (seed,
//! scenario, weld, motion kind), so every plan meets the same drift on the
//! same motion: common random numbers make comparisons between plans fair.

use serde::{Deserialize, Serialize};
use std::sync::atomic::{AtomicBool, Ordering};

use crate::domain::layout::Layout;
use crate::domain::motion::{Motion, NO_WELD};
use crate::domain::optimizer::params::Distribution;
use crate::domain::plan::Plan;
use crate::domain::simulator::{Outcome, SimulationError, Simulator};

/// How durations are perturbed.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Perturbation {
    /// Uniform or normal factors.
    pub distribution: Distribution,
    /// p for uniform, σ for normal.
    pub amount: f64,
}

/// The Monte Carlo figures of one plan.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[cfg_attr(feature = "openapi", derive(utoipa::ToSchema))]
pub struct MonteCarloFigures {
    /// Scenarios simulated.
    pub samples: usize,
    /// Makespan without perturbation, s.
    #[serde(serialize_with = "crate::domain::finite::number")]
    pub nominal_makespan: f64,
    /// Mean makespan over the scenarios, s.
    #[serde(serialize_with = "crate::domain::finite::number")]
    pub mean_makespan: f64,
    /// 95th-percentile makespan (nearest rank), s.
    #[serde(serialize_with = "crate::domain::finite::number")]
    pub p95_makespan: f64,
    /// Mean over scenarios of the total wait minus the nominal total wait, s.
    #[serde(serialize_with = "crate::domain::finite::number")]
    pub mean_added_wait: f64,
    /// Share of scenarios with at least one deadlock.
    #[serde(serialize_with = "crate::domain::finite::number")]
    pub deadlock_probability: f64,
}

impl MonteCarloFigures {
    /// The robust objective: p95 makespan + λ × deadlock probability (minimised).
    pub fn objective(&self, lambda: f64) -> f64 {
        self.p95_makespan + lambda * self.deadlock_probability
    }
}

/// SplitMix64 finaliser.
fn mix(mut z: u64) -> u64 {
    z = z.wrapping_add(0x9e37_79b9_7f4a_7c15);
    z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
    z ^ (z >> 31)
}

/// A uniform number in [0, 1) from a key.
fn unit(key: u64) -> f64 {
    (mix(key) >> 11) as f64 * (1.0 / (1u64 << 53) as f64)
}

/// The duration factor of `motion` of robot `robot` in `scenario`.
pub fn factor(p: Perturbation, seed: u64, scenario: u64, robot: usize, motion: &Motion) -> f64 {
    if p.amount == 0.0 {
        return 1.0;
    }
    // A weld's motions are tied to the weld; the return home to the robot.
    let owner = if motion.weld == NO_WELD { u64::MAX - robot as u64 } else { u64::from(motion.weld) };
    let base = mix(seed ^ mix(scenario ^ mix(owner ^ mix(motion.kind.cycle_index()))));
    match p.distribution {
        Distribution::Uniform => 1.0 + p.amount * (2.0 * unit(base) - 1.0),
        Distribution::Normal => {
            // Box–Muller, redrawn until |z| <= 3: a truncated standard normal.
            let mut attempt = 0u64;
            let z = loop {
                let u1 = 1.0 - unit(base ^ mix(2 * attempt + 1));
                let u2 = unit(base ^ mix(2 * attempt + 2));
                let z = (-2.0 * u1.ln()).sqrt() * (std::f64::consts::TAU * u2).cos();
                if z.abs() <= 3.0 {
                    break z;
                }
                attempt += 1;
            };
            (1.0 + p.amount * z).max(0.05)
        }
    }
}

/// Scenarios between two looks at the stop flag.
const STOP_CHECK_EVERY: u64 = 32;

/// Why a Monte Carlo evaluation did not finish.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum MonteCarloError {
    /// The simulator failed.
    #[error(transparent)]
    Simulation(#[from] SimulationError),
    /// The stop flag was set; nothing was measured.
    #[error("interrupted")]
    Interrupted,
}

/// Simulates `plan` once unperturbed and under `samples` scenarios numbered
/// from `first_scenario`; returns the nominal outcome and the figures. Stops
/// with [`MonteCarloError::Interrupted`] within [`STOP_CHECK_EVERY`]
/// scenarios of `stop` being set.
pub fn monte_carlo(
    sim: &mut Simulator<'_>,
    plan: &Plan,
    p: Perturbation,
    seed: u64,
    first_scenario: u64,
    samples: usize,
    stop: &AtomicBool,
) -> Result<(Outcome, MonteCarloFigures), MonteCarloError> {
    monte_carlo_makespans(sim, plan, p, seed, first_scenario, samples, stop)
        .map(|(nominal, figures, _)| (nominal, figures))
}

/// [`monte_carlo`], also returning every scenario's makespan, sorted.
pub fn monte_carlo_makespans(
    sim: &mut Simulator<'_>,
    plan: &Plan,
    p: Perturbation,
    seed: u64,
    first_scenario: u64,
    samples: usize,
    stop: &AtomicBool,
) -> Result<(Outcome, MonteCarloFigures, Vec<f64>), MonteCarloError> {
    let nominal = sim.evaluate(plan)?;
    let mut makespans = Vec::with_capacity(samples);
    let (mut wait, mut deadlocked) = (0.0, 0usize);
    for s in 0..samples as u64 {
        if s % STOP_CHECK_EVERY == 0 && stop.load(Ordering::Relaxed) {
            return Err(MonteCarloError::Interrupted);
        }
        let scenario = first_scenario + s;
        let out = sim.evaluate_perturbed(plan, &mut |r, m| factor(p, seed, scenario, r, m))?;
        makespans.push(out.makespan);
        wait += out.total_wait;
        deadlocked += usize::from(out.deadlocks > 0);
    }
    let figures = summarize(nominal.makespan, nominal.total_wait, &mut makespans, wait, deadlocked);
    Ok((nominal, figures, makespans))
}

/// The figures of a set of scenarios: their `makespans` (sorted in place),
/// the sum of their total waits and how many deadlocked, against the
/// nominal makespan and total wait.
pub fn summarize(
    nominal_makespan: f64,
    nominal_wait: f64,
    makespans: &mut [f64],
    wait: f64,
    deadlocked: usize,
) -> MonteCarloFigures {
    let samples = makespans.len();
    let n = samples.max(1) as f64;
    makespans.sort_by(f64::total_cmp);
    MonteCarloFigures {
        samples,
        nominal_makespan,
        mean_makespan: makespans.iter().sum::<f64>() / n,
        p95_makespan: nearest_rank(makespans, 0.95).unwrap_or(nominal_makespan),
        mean_added_wait: wait / n - nominal_wait,
        deadlock_probability: deadlocked as f64 / n,
    }
}

/// The `q`-quantile of sorted values by nearest rank, if there are any.
pub fn nearest_rank(sorted: &[f64], q: f64) -> Option<f64> {
    let rank = ((q * sorted.len() as f64).ceil() as usize).clamp(1, sorted.len().max(1));
    sorted.get(rank - 1).copied()
}

/// Monte Carlo figures of `plan` on `layout`, with a fresh simulator.
pub fn figures(
    layout: &Layout,
    plan: &Plan,
    lambda: f64,
    p: Perturbation,
    seed: u64,
    samples: usize,
) -> Result<MonteCarloFigures, MonteCarloError> {
    let never = AtomicBool::new(false);
    monte_carlo(&mut Simulator::new(layout, lambda), plan, p, seed, 0, samples, &never).map(|(_, f)| f)
}

#[cfg(test)]
mod tests {
    use super::*;
    use serde_json::json;

    fn example() -> (Layout, Plan) {
        crate::domain::examples::example("trans-panel.json", "trans-panel.plan.json")
    }

    #[test]
    fn zero_perturbation_reproduces_the_nominal_makespan_exactly() {
        let (layout, plan) = example();
        for distribution in [Distribution::Uniform, Distribution::Normal] {
            let f = figures(&layout, &plan, 1000.0, Perturbation { distribution, amount: 0.0 }, 7, 5).unwrap();
            assert_eq!(f.mean_makespan, f.nominal_makespan);
            assert_eq!(f.p95_makespan, f.nominal_makespan);
            assert_eq!(f.mean_added_wait, 0.0);
        }
    }

    #[test]
    fn results_are_identical_for_a_fixed_seed_and_differ_across_seeds() {
        let (layout, plan) = example();
        let p = Perturbation { distribution: Distribution::Normal, amount: 0.1 };
        let a = figures(&layout, &plan, 1000.0, p, 3, 20).unwrap();
        let b = figures(&layout, &plan, 1000.0, p, 3, 20).unwrap();
        let c = figures(&layout, &plan, 1000.0, p, 4, 20).unwrap();
        assert_eq!(a, b);
        assert_ne!(a.mean_makespan, c.mean_makespan);
    }

    #[test]
    fn factors_stay_in_their_ranges() {
        let m = Motion {
            kind: crate::domain::motion::MotionKind::Weld,
            weld: 3,
            from: Default::default(),
            to: Default::default(),
            axis: Default::default(),
            duration: 1.0,
        };
        for s in 0..2000 {
            let u = factor(Perturbation { distribution: Distribution::Uniform, amount: 0.1 }, 1, s, 0, &m);
            assert!((0.9..=1.1).contains(&u));
            let n = factor(Perturbation { distribution: Distribution::Normal, amount: 0.5 }, 1, s, 0, &m);
            assert!((0.05..=2.5).contains(&n));
        }
    }

    /// R2 follows R1 down the same lane 5 s behind it: nominally it never
    /// waits, but a slower R1 or a faster R2 closes the gap.
    fn lane() -> (Layout, Plan) {
        let layout = Layout::from_value(&json!({
            "table": {"width": 3000, "height": 1000},
            "defaults": {"travel_speed": 100, "weld_speed": 10, "descend_time": 5, "sense_time": 0, "ascend_time": 0, "service_time": 0},
            "interference": {"delta_along": 100, "delta_across": 100},
            "robots": [
                {"id": "R1", "home": [600, 500], "reach": {"min": [0, 0], "max": [3000, 1000]}},
                {"id": "R2", "home": [0, 500], "reach": {"min": [0, 0], "max": [3000, 1000]}}
            ],
            "workpieces": [{"id": "P", "origin": [0, 0], "welds": [
                {"id": "W1", "start": [1000, 500], "end": [2000, 500], "robot": "R1"},
                {"id": "W2", "start": [300, 500], "end": [1200, 500], "robot": "R2"}
            ]}]
        }))
        .unwrap();
        (layout, Plan { sequences: vec![vec![0], vec![1]] })
    }

    #[test]
    fn more_perturbation_never_gives_fewer_expected_waits() {
        let (layout, plan) = lane();
        let mut last = f64::NEG_INFINITY;
        let mut added = Vec::new();
        for amount in [0.0, 0.05, 0.1, 0.2, 0.3, 0.4] {
            let p = Perturbation { distribution: Distribution::Uniform, amount };
            let f = figures(&layout, &plan, 1000.0, p, 11, 400).unwrap();
            added.push(f.mean_added_wait);
            assert!(f.mean_added_wait >= last - 1e-9, "waits fell at {amount}: {added:?}");
            last = f.mean_added_wait;
        }
        assert!(last > 0.0, "the case must show waits: {added:?}");
    }
}

//! Breeding: the per-offspring random streams, linear-ranking selection,
//! the child of two parents, and the initial plans of a run and of its
//! restarts.

use rand::{RngExt, SeedableRng};

use super::engine::Genome;
use super::local_search::LocalSearch;
use super::operators::{GaRng, mutate, order_crossover, random_plan};
use super::params::{Parameters, Strategy};
use super::proxy::Proxy;
use super::seeding::{greedy_balance, regret_insertion};
use crate::domain::layout::{Layout, WeldIndex};
use crate::domain::naive::naive_plan;
use crate::domain::plan::Plan;

/// Probability that an offspring comes from crossover rather than a copy.
const CROSSOVER_RATE: f64 = 0.9;
/// Probability of a mutation after crossover (a copy is always mutated).
const MUTATION_RATE: f64 = 0.4;
/// Selection pressure of linear ranking, in (1, 2].
const RANK_PRESSURE: f64 = 1.8;
/// Local-search passes per offspring.
pub(crate) const LS_PASSES: usize = 25;
/// Share of the initial population made of jittered heuristic seeds.
const SEED_SHARE: f64 = 0.25;

/// The members of a population of `n` that survive every generation of
/// ranked elitism, and every restart, best first: a tenth, at least one.
pub fn elites(n: usize) -> usize {
    (n / 10).max(1)
}

/// The per-offspring generator for generation `g`, offspring `i`.
pub(crate) fn stream(seed: u64, g: u64, i: u64) -> GaRng {
    let mut x = seed ^ 0x6a09_e667_f3bc_c908;
    for v in [g, i] {
        x = splitmix(x ^ splitmix(v.wrapping_add(0x9e37_79b9_7f4a_7c15)));
    }
    GaRng::seed_from_u64(x)
}

/// One SplitMix64 step.
fn splitmix(mut z: u64) -> u64 {
    z = z.wrapping_add(0x9e37_79b9_7f4a_7c15);
    z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
    z ^ (z >> 31)
}

/// Linear-ranking index in `0..n` (0 is best).
pub(crate) fn rank_pick(n: usize, rng: &mut GaRng) -> usize {
    if n <= 1 {
        return 0;
    }
    // Inverse of the linear-ranking CDF with pressure s: weight(i) ∝ s − 2(s−1)·i/(n−1).
    let s = RANK_PRESSURE;
    let u: f64 = rng.random();
    let a = s - 1.0;
    let x = if a.abs() < 1e-12 { u } else { (s - (s * s - 4.0 * a * u).max(0.0).sqrt()) / (2.0 * a) };
    ((x * n as f64) as usize).min(n - 1)
}

/// A child of `parents` (ranked best first): rank-based selection of one or
/// two parents, order crossover, then mutations. Returns the child and the
/// index of its first parent.
pub(crate) fn breed<T: Genome>(
    layout: &Layout,
    proxy: &Proxy,
    shared: &[WeldIndex],
    parents: &[T],
    rng: &mut GaRng,
) -> (Plan, usize) {
    let plan_of = |m: &T| Plan { sequences: m.sequences().to_vec() };
    let first = rank_pick(parents.len(), rng);
    let a = &parents[first];
    let crossed = rng.random_bool(CROSSOVER_RATE);
    let mut child = if crossed {
        let b = &parents[rank_pick(parents.len(), rng)];
        order_crossover(layout, shared, &plan_of(a), &plan_of(b), rng)
    } else {
        plan_of(a)
    };
    if !crossed || rng.random_bool(MUTATION_RATE) {
        mutate(layout, proxy, shared, &mut child, rng);
        while rng.random_bool(0.3) {
            mutate(layout, proxy, shared, &mut child, rng);
        }
    }
    (child, first)
}

/// The initial plans, in a fixed order: the warm start and the extra plans,
/// then (memetic) the naive plan, the regret and greedy seeds, jittered
/// variants and their local-search improvements, then random plans up to
/// the population size.
pub(crate) fn initial_plans(
    layout: &Layout,
    proxy: &Proxy,
    params: &Parameters,
    given: Vec<Plan>,
    master: &mut GaRng,
) -> Vec<Plan> {
    let mut plans: Vec<Plan> = Vec::with_capacity(params.population.max(given.len()));
    plans.extend(given);
    if params.strategy == Strategy::Memetic {
        plans.push(naive_plan(layout));
        plans.push(regret_insertion(layout, proxy, None, 0.0));
        plans.push(greedy_balance(layout, proxy, None, 0.0));
        let jittered = ((params.population as f64 * SEED_SHARE) as usize).max(1);
        for k in 0..jittered {
            let mut rng = stream(params.seed, u64::MAX, k as u64);
            plans.push(if k % 2 == 0 {
                regret_insertion(layout, proxy, Some(&mut rng), 0.15)
            } else {
                greedy_balance(layout, proxy, Some(&mut rng), 0.15)
            });
        }
        if params.local_search {
            let mut ls = LocalSearch::new(layout, proxy);
            let improved: Vec<Plan> = plans
                .iter()
                .map(|p| {
                    let mut q = p.clone();
                    ls.improve(&mut q, LS_PASSES);
                    q
                })
                .collect();
            plans.extend(improved);
        }
    }
    plans.truncate(params.population);
    while plans.len() < params.population {
        plans.push(random_plan(layout, master));
    }
    plans
}

/// `count` fresh plans for a restart of the population in generation `g`:
/// the initial plans of [`initial_plans`] with other jitters (their seed is
/// the run's mixed with `g`), then random plans from a stream of their own,
/// so that they depend only on the seed and `g`. The unjittered seeds and
/// their improvements come first and are the same at every restart (6 of
/// the 90 plans of a default population); that is the restart as measured.
pub(crate) fn restart_plans(layout: &Layout, proxy: &Proxy, params: &Parameters, g: u64, count: usize) -> Vec<Plan> {
    let fresh = Parameters { seed: params.seed ^ 0x9e37_79b9_7f4a_7c15_u64.wrapping_mul(g), ..params.clone() };
    let mut plans = initial_plans(layout, proxy, &fresh, Vec::new(), &mut stream(params.seed, g, u64::MAX));
    plans.truncate(count);
    plans
}

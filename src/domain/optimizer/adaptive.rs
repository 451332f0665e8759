//! Adaptive operator selection, ALNS style: each offspring's operator is
//! drawn by roulette on weights that follow the operators' recent success.
//!
//! The weights change only between generations, from the offspring's
//! outcomes collected in offspring order, and they are integers, so the
//! choice is the same whatever the thread count, and a checkpoint holds them
//! exactly.

use rand::RngExt;
use serde::{Deserialize, Serialize};

use super::operators::GaRng;

/// How an offspring is made.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Operator {
    /// Crossover of two ranked parents and mutation, then (sometimes) the
    /// proxy local search.
    Breed,
    /// Ruin and recreate of small strings around the bottleneck robot.
    RuinSmall,
    /// Ruin and recreate of large strings around the bottleneck robot.
    RuinLarge,
    /// Swaps of two late welds of the bottleneck robot, and transfers of
    /// one of them to another robot.
    TailMoves,
}

impl Operator {
    /// Every operator, in weight order.
    pub const ALL: [Operator; 4] = [Operator::Breed, Operator::RuinSmall, Operator::RuinLarge, Operator::TailMoves];

    fn index(self) -> usize {
        match self {
            Operator::Breed => 0,
            Operator::RuinSmall => 1,
            Operator::RuinLarge => 2,
            Operator::TailMoves => 3,
        }
    }
}

/// What an offspring achieved, for its operator's score.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord)]
pub enum Success {
    /// No better than its parent.
    None,
    /// Better than its parent.
    BeatParent,
    /// Better than the best of the population it came from.
    BeatBest,
}

impl Success {
    fn reward(self) -> u64 {
        match self {
            Success::None => 0,
            Success::BeatParent => 1,
            Success::BeatBest => 4,
        }
    }
}

/// Weight every operator starts with, and the largest a weight can reach.
const FULL: u32 = 1000;
/// Smallest weight, so no operator is ever abandoned.
const FLOOR: u32 = 60;
/// Share of a new weight that comes from the last generation, in tenths.
const REACTION: u32 = 3;

/// The operators' weights, part of a run's state.
#[derive(Debug, Clone, PartialEq, Eq, Serialize, Deserialize)]
pub struct OperatorWeights {
    /// One weight per operator of [`Operator::ALL`], in [`FLOOR`, `FULL`].
    pub weights: Vec<u32>,
}

impl Default for OperatorWeights {
    fn default() -> OperatorWeights {
        OperatorWeights { weights: vec![FULL; Operator::ALL.len()] }
    }
}

impl OperatorWeights {
    /// Whether the weights have the shape of this version (a checkpoint may hold others).
    pub fn is_valid(&self) -> bool {
        self.weights.len() == Operator::ALL.len() && self.weights.iter().all(|w| (FLOOR..=FULL).contains(w))
    }

    /// Gives weights written before the tail swaps (the first three
    /// operators only) the tail moves' start weight; others stay as they are.
    pub fn upgrade(&mut self) {
        if self.weights.len() == Operator::ALL.len() - 1 {
            self.weights.push(FULL);
        }
    }

    /// An operator by roulette among `allowed` (Breed when none is).
    pub fn pick(&self, allowed: impl Fn(Operator) -> bool, rng: &mut GaRng) -> Operator {
        let total: u64 =
            Operator::ALL.iter().filter(|&&o| allowed(o)).map(|&o| u64::from(self.weights[o.index()])).sum();
        if total == 0 {
            return Operator::Breed;
        }
        let mut x = rng.random_range(0..total);
        for o in Operator::ALL.into_iter().filter(|&o| allowed(o)) {
            let w = u64::from(self.weights[o.index()]);
            if x < w {
                return o;
            }
            x -= w;
        }
        Operator::Breed
    }

    /// Moves each used operator's weight towards its mean reward in the
    /// last generation, scaled so that beating the best every time is full.
    pub fn update(&mut self, outcomes: impl IntoIterator<Item = (Operator, Success)>) {
        let n = Operator::ALL.len();
        let (mut uses, mut score) = (vec![0u64; n], vec![0u64; n]);
        for (o, s) in outcomes {
            uses[o.index()] += 1;
            score[o.index()] += s.reward();
        }
        let top = Success::BeatBest.reward();
        for k in 0..n {
            if uses[k] == 0 {
                continue;
            }
            // A third of the top reward on average already earns the full weight.
            let perf = (u64::from(FULL) * score[k] * 3 / (top * uses[k])).min(u64::from(FULL)) as u32;
            let w = (self.weights[k] * (10 - REACTION) + perf * REACTION) / 10;
            self.weights[k] = w.clamp(FLOOR, FULL);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::SeedableRng;

    #[test]
    fn successful_operators_gain_weight_and_failing_ones_keep_a_floor() {
        let mut w = OperatorWeights::default();
        for _ in 0..30 {
            let mut outcomes = vec![(Operator::Breed, Success::None); 10];
            outcomes.extend(vec![(Operator::RuinSmall, Success::BeatParent); 10]);
            outcomes.push((Operator::RuinLarge, Success::BeatBest));
            w.update(outcomes);
        }
        assert_eq!(w.weights[0], FLOOR);
        assert_eq!(w.weights[1], FULL * 3 / 4);
        assert_eq!(w.weights[2], FULL);
        assert!(w.is_valid());
        // Roulette follows the weights, and only picks allowed operators.
        let mut rng = GaRng::seed_from_u64(5);
        let mut counts = [0usize; Operator::ALL.len()];
        for _ in 0..10_000 {
            counts[w.pick(|_| true, &mut rng).index()] += 1;
        }
        assert!(counts[0] < counts[1] && counts[1] < counts[2], "{counts:?}");
        for _ in 0..100 {
            assert_eq!(w.pick(|o| o == Operator::Breed, &mut rng), Operator::Breed);
        }
    }

    #[test]
    fn an_unused_operator_keeps_its_weight_and_bad_shapes_are_invalid() {
        let mut w = OperatorWeights::default();
        w.update([(Operator::Breed, Success::None)]);
        assert_eq!(w.weights, vec![FULL * 7 / 10, FULL, FULL, FULL]);
        assert!(!OperatorWeights { weights: vec![FULL; 2] }.is_valid());
        assert!(!OperatorWeights { weights: vec![FULL; 3] }.is_valid());
        // Weights from before the tail swaps get theirs; no other shape changes.
        let mut earlier = OperatorWeights { weights: vec![FLOOR, FULL, 500] };
        earlier.upgrade();
        assert_eq!(earlier.weights, vec![FLOOR, FULL, 500, FULL]);
        earlier.upgrade();
        assert_eq!(earlier.weights.len(), 4);
        let mut short = OperatorWeights { weights: vec![FULL; 2] };
        short.upgrade();
        assert!(!short.is_valid());
        assert!(!OperatorWeights { weights: vec![0, FULL, FULL, FULL] }.is_valid());
    }
}

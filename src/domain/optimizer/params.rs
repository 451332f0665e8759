//! The optimizer's parameters, their defaults and bounds.

use serde::{Deserialize, Serialize};

use crate::domain::simulator::DEFAULT_LAMBDA;

/// Which search runs.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[cfg_attr(feature = "openapi", derive(utoipa::ToSchema))]
#[serde(rename_all = "snake_case")]
pub enum Strategy {
    /// The paper's GA plus heuristic seeding and memetic local search.
    Memetic,
    /// The plain GA of the paper: random initial population, no seeding, no local search.
    Paper,
}

impl std::str::FromStr for Strategy {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, Self::Err> {
        match s {
            "memetic" => Ok(Strategy::Memetic),
            "paper" => Ok(Strategy::Paper),
            other => Err(format!("unknown strategy {other:?}: expected \"memetic\" or \"paper\"")),
        }
    }
}

/// What the run optimizes.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, Default)]
#[cfg_attr(feature = "openapi", derive(utoipa::ToSchema))]
#[serde(rename_all = "snake_case")]
pub enum Objective {
    /// J = makespan + λ·deadlocks, one objective.
    #[default]
    Makespan,
    /// The Pareto front of J against robustness.
    Robust,
}

/// The robustness measure of a robust run.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, Default)]
#[cfg_attr(feature = "openapi", derive(utoipa::ToSchema))]
#[serde(rename_all = "snake_case")]
pub enum Robustness {
    /// The smallest time gap between different robots on a boundary region (maximised).
    #[default]
    Slack,
    /// The 95th-percentile makespan plus λ × deadlock probability under perturbed durations (minimised).
    MonteCarlo,
    /// The 95th-percentile makespan of interlocked execution under perturbed durations (minimised):
    /// the plan run with its interlocks, so it cannot deadlock whatever the drift. A plan whose
    /// nominal simulation deadlocks has no interlocks; it scores J + λ.
    Interlocked,
}

/// How motion durations are perturbed.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, Default)]
#[cfg_attr(feature = "openapi", derive(utoipa::ToSchema))]
#[serde(rename_all = "snake_case")]
pub enum Distribution {
    /// Factor uniform in [1 − p, 1 + p].
    #[default]
    Uniform,
    /// Factor 1 + σ·z, z standard normal truncated to [−3, 3], at least 0.05.
    Normal,
}

impl std::str::FromStr for Objective {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, Self::Err> {
        match s {
            "makespan" => Ok(Objective::Makespan),
            "robust" => Ok(Objective::Robust),
            other => Err(format!("unknown objective {other:?}: expected \"makespan\" or \"robust\"")),
        }
    }
}

impl std::str::FromStr for Robustness {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, Self::Err> {
        match s {
            "slack" => Ok(Robustness::Slack),
            "monte_carlo" => Ok(Robustness::MonteCarlo),
            "interlocked" => Ok(Robustness::Interlocked),
            other => {
                Err(format!("unknown robustness {other:?}: expected \"slack\", \"monte_carlo\" or \"interlocked\""))
            }
        }
    }
}

impl std::str::FromStr for Distribution {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, Self::Err> {
        match s {
            "uniform" => Ok(Distribution::Uniform),
            "normal" => Ok(Distribution::Normal),
            other => Err(format!("unknown distribution {other:?}: expected \"uniform\" or \"normal\"")),
        }
    }
}

impl Distribution {
    /// The name used in JSON.
    pub fn as_str(self) -> &'static str {
        match self {
            Distribution::Uniform => "uniform",
            Distribution::Normal => "normal",
        }
    }
}

/// The robust-scheduling settings of a run.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct RobustSettings {
    /// The robustness measure.
    pub robustness: Robustness,
    /// Monte Carlo scenarios per individual during the search, >= 1.
    pub mc_samples: usize,
    /// Monte Carlo scenarios for the final front, >= 1.
    pub final_samples: usize,
    /// Perturbation amount: p for uniform, σ for normal, in [0, 1].
    pub perturbation: f64,
    /// Perturbation distribution.
    pub distribution: Distribution,
    /// Archive capacity, >= 1.
    pub archive_size: usize,
}

/// Default Monte Carlo scenarios per individual during the search.
pub const DEFAULT_MC_SAMPLES: usize = 30;
/// Default Monte Carlo scenarios for the final front.
pub const DEFAULT_FINAL_SAMPLES: usize = 500;
/// Default perturbation (±10 %).
pub const DEFAULT_PERTURBATION: f64 = 0.1;
/// Default archive capacity.
pub const DEFAULT_ARCHIVE: usize = 100;

/// Every parameter of a run, with the chosen seed filled in.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Parameters {
    /// Individuals per generation, in [2, 10 000].
    pub population: usize,
    /// Generation limit, in [1, 10⁷].
    pub generations: u64,
    /// Wall-time limit in seconds, > 0.
    pub time_limit_s: Option<f64>,
    /// Stop when the best has not improved for this many generations, >= 1.
    pub stagnation_generations: u64,
    /// Stop when the best objective reaches this value.
    pub target_objective: Option<f64>,
    /// Deadlock penalty λ, >= 0.
    pub lambda: f64,
    /// The seed of every random choice.
    pub seed: u64,
    /// Which search runs.
    pub strategy: Strategy,
    /// Whether memetic local search runs (only with the memetic strategy).
    pub local_search: bool,
    /// Threads used for fitness evaluation, >= 1.
    pub threads: usize,
    /// What the run optimizes.
    #[serde(default)]
    pub objective: Objective,
    /// Robust-scheduling settings (used when `objective` is `robust`).
    #[serde(default = "RobustSettings::defaults")]
    pub robust: RobustSettings,
}

impl RobustSettings {
    /// The defaults.
    pub fn defaults() -> RobustSettings {
        RobustSettings {
            robustness: Robustness::Slack,
            mc_samples: DEFAULT_MC_SAMPLES,
            final_samples: DEFAULT_FINAL_SAMPLES,
            perturbation: DEFAULT_PERTURBATION,
            distribution: Distribution::Uniform,
            archive_size: DEFAULT_ARCHIVE,
        }
    }
}

/// The parameters as a user gives them: every one optional. Integers may be
/// written with a zero fraction (`20.0`), as JSON Schema counts them.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
#[cfg_attr(feature = "openapi", derive(utoipa::ToSchema))]
#[cfg_attr(feature = "openapi", schema(as = JobParameters, example = json!({"population": 40, "generations": 300, "seed": 7})))]
pub struct ParameterRequest {
    /// Individuals per generation, in [2, 10000] (default 100).
    #[serde(default, deserialize_with = "crate::domain::integral::option")]
    #[cfg_attr(feature = "openapi", schema(minimum = 2, maximum = 10000))]
    pub population: Option<usize>,
    /// Generation limit, in [1, 10^7] (default 1000).
    #[serde(default, deserialize_with = "crate::domain::integral::option")]
    #[cfg_attr(feature = "openapi", schema(minimum = 1, maximum = 10000000))]
    pub generations: Option<u64>,
    /// Wall-time limit in seconds, > 0 (default none).
    #[cfg_attr(feature = "openapi", schema(exclusive_minimum = 0))]
    pub time_limit_s: Option<f64>,
    /// Stop after this many generations without improvement, >= 1 (default 200).
    #[serde(default, deserialize_with = "crate::domain::integral::option")]
    #[cfg_attr(feature = "openapi", schema(minimum = 1))]
    pub stagnation_generations: Option<u64>,
    /// Stop once the best objective reaches this value (default none).
    pub target_objective: Option<f64>,
    /// Deadlock penalty λ in seconds, >= 0 (default 1000).
    #[cfg_attr(feature = "openapi", schema(minimum = 0))]
    pub lambda: Option<f64>,
    /// Seed of every random choice (random when omitted; the job shows the chosen one).
    #[serde(default, deserialize_with = "crate::domain::integral::option")]
    pub seed: Option<u64>,
    /// Search strategy (default memetic).
    pub strategy: Option<Strategy>,
    /// Memetic local search on or off (default on).
    pub local_search: Option<bool>,
    /// Worker slots the job takes and threads it evaluates with, >= 1 (default 1). At most the
    /// service's worker slots (`--workers`), which depend on the machine.
    #[serde(default, deserialize_with = "crate::domain::integral::option")]
    #[cfg_attr(feature = "openapi", schema(minimum = 1))]
    pub threads: Option<usize>,
    /// `makespan` (default): the best plan; `robust`: the Pareto front of J against robustness.
    pub objective: Option<Objective>,
    /// Robust jobs: the second objective, `slack` (default), `monte_carlo` or `interlocked`.
    pub robustness: Option<Robustness>,
    /// Robust jobs: Monte Carlo scenarios per individual during the search, in [1, 100000] (default 30).
    #[serde(default, deserialize_with = "crate::domain::integral::option")]
    #[cfg_attr(feature = "openapi", schema(minimum = 1, maximum = 100000))]
    pub mc_samples: Option<usize>,
    /// Robust jobs: Monte Carlo scenarios for each point of the final front, in [1, 1000000] (default 500).
    #[serde(default, deserialize_with = "crate::domain::integral::option")]
    #[cfg_attr(feature = "openapi", schema(minimum = 1, maximum = 1000000))]
    pub final_samples: Option<usize>,
    /// Robust jobs: perturbation of motion durations as a fraction in [0, 1]: p for uniform, σ for normal (default 0.1).
    #[cfg_attr(feature = "openapi", schema(minimum = 0, maximum = 1))]
    pub perturbation: Option<f64>,
    /// Robust jobs: `uniform` (default) or `normal` perturbation factors.
    pub distribution: Option<Distribution>,
    /// Robust jobs: most schedules the Pareto archive keeps, in [1, 10000] (default 100).
    #[serde(default, deserialize_with = "crate::domain::integral::option")]
    #[cfg_attr(feature = "openapi", schema(minimum = 1, maximum = 10000))]
    pub archive_size: Option<usize>,
}

/// A parameter outside its bounds.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
#[error("{name}: {message}")]
pub struct ParameterError {
    /// The parameter's name.
    pub name: &'static str,
    /// What is wrong.
    pub message: String,
}

fn bad(name: &'static str, message: impl Into<String>) -> ParameterError {
    ParameterError { name, message: message.into() }
}

/// Defaults.
pub const DEFAULT_POPULATION: usize = 100;
/// Default generation limit.
pub const DEFAULT_GENERATIONS: u64 = 1000;
/// Default stagnation limit.
pub const DEFAULT_STAGNATION: u64 = 200;

impl ParameterRequest {
    /// Applies defaults and checks bounds, reporting every bad parameter.
    /// When no seed is given, the seed is drawn from `entropy` (any 64 random
    /// bits the caller got from the operating system) by [`seed_from_entropy`];
    /// `default_threads` is used when no thread count is.
    pub fn resolve(&self, entropy: u64, default_threads: usize) -> Result<Parameters, Vec<ParameterError>> {
        let mut errors = Vec::new();
        let population = self.population.unwrap_or(DEFAULT_POPULATION);
        if !(2..=10_000).contains(&population) {
            errors.push(bad("population", format!("must be in [2, 10000], got {population}")));
        }
        let generations = self.generations.unwrap_or(DEFAULT_GENERATIONS);
        if !(1..=10_000_000).contains(&generations) {
            errors.push(bad("generations", format!("must be in [1, 10000000], got {generations}")));
        }
        if let Some(t) = self.time_limit_s
            && !(t.is_finite() && t > 0.0)
        {
            errors.push(bad("time_limit_s", format!("must be a number > 0, got {t}")));
        }
        let stagnation_generations = self.stagnation_generations.unwrap_or(DEFAULT_STAGNATION);
        if stagnation_generations < 1 {
            errors.push(bad("stagnation_generations", "must be >= 1"));
        }
        if let Some(t) = self.target_objective
            && !t.is_finite()
        {
            errors.push(bad("target_objective", "must be a finite number"));
        }
        let lambda = self.lambda.unwrap_or(DEFAULT_LAMBDA);
        if !(lambda.is_finite() && lambda >= 0.0) {
            errors.push(bad("lambda", format!("must be a finite number >= 0, got {lambda}")));
        }
        let threads = self.threads.unwrap_or(default_threads.max(1));
        if threads < 1 {
            errors.push(bad("threads", "must be >= 1"));
        }
        let strategy = self.strategy.unwrap_or(Strategy::Memetic);
        let d = RobustSettings::defaults();
        let robust = RobustSettings {
            robustness: self.robustness.unwrap_or(d.robustness),
            mc_samples: self.mc_samples.unwrap_or(d.mc_samples),
            final_samples: self.final_samples.unwrap_or(d.final_samples),
            perturbation: self.perturbation.unwrap_or(d.perturbation),
            distribution: self.distribution.unwrap_or(d.distribution),
            archive_size: self.archive_size.unwrap_or(d.archive_size),
        };
        if !(1..=100_000).contains(&robust.mc_samples) {
            errors.push(bad("mc_samples", format!("must be in [1, 100000], got {}", robust.mc_samples)));
        }
        if !(1..=1_000_000).contains(&robust.final_samples) {
            errors.push(bad("final_samples", format!("must be in [1, 1000000], got {}", robust.final_samples)));
        }
        if !(robust.perturbation.is_finite() && (0.0..=1.0).contains(&robust.perturbation)) {
            errors.push(bad("perturbation", format!("must be in [0, 1], got {}", robust.perturbation)));
        }
        if !(1..=10_000).contains(&robust.archive_size) {
            errors.push(bad("archive_size", format!("must be in [1, 10000], got {}", robust.archive_size)));
        }
        if !errors.is_empty() {
            return Err(errors);
        }
        Ok(Parameters {
            population,
            generations,
            time_limit_s: self.time_limit_s,
            stagnation_generations,
            target_objective: self.target_objective,
            lambda,
            seed: self.seed.unwrap_or_else(|| seed_from_entropy(entropy)),
            strategy,
            local_search: self.local_search.unwrap_or(true),
            threads,
            objective: self.objective.unwrap_or_default(),
            robust,
        })
    }
}

/// A drawn seed keeps 53 of the 64 random bits, so it is exact in a JSON
/// number (an `f64`) wherever the job's parameters are shown or stored.
pub fn seed_from_entropy(entropy: u64) -> u64 {
    entropy >> 11
}

impl Parameters {
    /// The work the run may take, in simulations, and how it is counted:
    /// population × generations for makespan runs and robust `slack` runs (one
    /// simulation per individual); robust `monte_carlo` and `interlocked` runs
    /// multiply by the mc_samples + 2 evaluations of each individual. Robust
    /// runs add archive_size × final_samples for the final front's Monte Carlo
    /// figures. The service refuses jobs above its `--max-work`.
    pub fn work(&self) -> (u128, &'static str) {
        let searched = (self.population as u128) * u128::from(self.generations);
        let finals = (self.robust.archive_size as u128) * (self.robust.final_samples as u128);
        match (self.objective, self.robust.robustness) {
            (Objective::Makespan, _) => (searched, "population × generations"),
            (Objective::Robust, Robustness::Slack) => {
                (searched + finals, "population × generations + archive_size × final_samples")
            }
            (Objective::Robust, Robustness::MonteCarlo | Robustness::Interlocked) => (
                searched * (self.robust.mc_samples as u128 + 2) + finals,
                "population × generations × (mc_samples + 2) + archive_size × final_samples",
            ),
        }
    }

    /// Whether heuristic seeding runs.
    pub fn seeding(&self) -> bool {
        self.strategy == Strategy::Memetic
    }

    /// Whether memetic local search runs.
    pub fn memetic(&self) -> bool {
        self.strategy == Strategy::Memetic && self.local_search
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn drawn_seeds_are_exact_in_json_and_work_counts_every_simulation() {
        let p = ParameterRequest::default().resolve(u64::MAX, 1).unwrap();
        assert_eq!(p.seed, (1 << 53) - 1);
        assert_eq!(p.seed as f64 as u64, p.seed);
        assert_eq!(
            ParameterRequest { seed: Some(u64::MAX), ..Default::default() }.resolve(0, 1).unwrap().seed,
            u64::MAX
        );
        let robust = |robustness| {
            ParameterRequest {
                population: Some(10),
                generations: Some(20),
                objective: Some(Objective::Robust),
                robustness: Some(robustness),
                mc_samples: Some(30),
                final_samples: Some(500),
                archive_size: Some(100),
                ..Default::default()
            }
            .resolve(0, 1)
            .unwrap()
        };
        assert_eq!(p.work().0, 100 * 1000);
        assert_eq!(robust(Robustness::Slack).work().0, 200 + 100 * 500);
        assert_eq!(robust(Robustness::MonteCarlo).work().0, 200 * 32 + 100 * 500);
        assert_eq!(robust(Robustness::Interlocked).work().0, 200 * 32 + 100 * 500);
    }

    #[test]
    fn defaults_match_the_documented_table() {
        let p = ParameterRequest::default().resolve(42 << 11, 2).unwrap();
        assert_eq!(p.population, 100);
        assert_eq!(p.generations, 1000);
        assert_eq!(p.time_limit_s, None);
        assert_eq!(p.stagnation_generations, 200);
        assert_eq!(p.lambda, 1000.0);
        assert_eq!(p.seed, 42);
        assert_eq!(p.strategy, Strategy::Memetic);
        assert!(p.local_search);
        assert_eq!(p.threads, 2);
    }

    #[test]
    fn every_bad_parameter_is_reported() {
        let req = ParameterRequest {
            population: Some(1),
            generations: Some(0),
            time_limit_s: Some(-1.0),
            stagnation_generations: Some(0),
            lambda: Some(-5.0),
            threads: Some(0),
            ..Default::default()
        };
        let names: Vec<_> = req.resolve(1, 1).unwrap_err().into_iter().map(|e| e.name).collect();
        assert_eq!(names, ["population", "generations", "time_limit_s", "stagnation_generations", "lambda", "threads"]);
        assert!("genetic".parse::<Strategy>().is_err());
    }
}

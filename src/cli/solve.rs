//! `weldpath solve LAYOUT`: runs the optimizer and prints the result summary.

use clap::Args;
use indicatif::{ProgressBar, ProgressStyle};
use std::fs::File;
use std::io::{BufWriter, IsTerminal, Write};
use std::path::PathBuf;
use std::sync::Arc;
use std::sync::atomic::{AtomicBool, Ordering};
use std::time::{Duration, Instant};

use super::CliError;
use super::input::{print_json, read_layout, read_plan, write_json};
use super::recordings::RecordingsArgs;
use crate::domain::optimizer::engine::Observer;
use crate::domain::optimizer::params::{Distribution, Objective, ParameterRequest, Robustness, Strategy};
use crate::domain::optimizer::solver::{Elitism, GenerationRecord, Solver, SolverState};
use crate::domain::robust::solver::{Nsga2, RobustRecord, RobustSolver, RobustState};

/// Arguments of `weldpath solve`.
#[derive(Debug, Args)]
pub struct SolveArgs {
    /// The layout JSON file.
    pub layout: PathBuf,
    /// A plan to warm-start from; the result is reported against it. With
    /// `--from`, the current plan (full or of the remaining welds) whose
    /// greedy continuation is the warm start.
    #[arg(long, env = "WELDPATH_PLAN")]
    pub plan: Option<PathBuf>,
    /// Re-plan the remaining work from this start state (`weldpath state`).
    #[arg(long, env = "WELDPATH_FROM")]
    pub from: Option<PathBuf>,
    /// Seed of every random choice (random when omitted, and reported).
    #[arg(long, env = "WELDPATH_SEED")]
    pub seed: Option<u64>,
    /// Generation limit [1, 10^7] (default 1000).
    #[arg(long, env = "WELDPATH_GENERATIONS")]
    pub generations: Option<u64>,
    /// Individuals per generation [2, 10000] (default 100).
    #[arg(long, env = "WELDPATH_POPULATION")]
    pub population: Option<usize>,
    /// Wall-time limit in seconds (> 0).
    #[arg(long = "time-limit", allow_negative_numbers = true, env = "WELDPATH_TIME_LIMIT")]
    pub time_limit: Option<f64>,
    /// Stop after this many generations without improvement (default 200).
    #[arg(long, env = "WELDPATH_STAGNATION")]
    pub stagnation: Option<u64>,
    /// Stop once the best objective reaches this value.
    #[arg(long, allow_negative_numbers = true, env = "WELDPATH_TARGET")]
    pub target: Option<f64>,
    /// Deadlock penalty λ in seconds (default 1000).
    #[arg(long, allow_negative_numbers = true, env = "WELDPATH_LAMBDA")]
    pub lambda: Option<f64>,
    /// Search strategy: memetic (default) or paper.
    #[arg(long, value_parser = |s: &str| s.parse::<Strategy>(), env = "WELDPATH_STRATEGY")]
    pub strategy: Option<Strategy>,
    /// Switch off memetic local search.
    #[arg(long, env = "WELDPATH_NO_LOCAL_SEARCH")]
    pub no_local_search: bool,
    /// Threads for fitness evaluation (default: available cores).
    #[arg(long, env = "WELDPATH_THREADS")]
    pub threads: Option<usize>,
    #[command(flatten)]
    pub recordings: RecordingsArgs,
    /// Write the summary plus per-robot figures to this file.
    #[arg(long, env = "WELDPATH_OUT")]
    pub out: Option<PathBuf>,
    /// Write one CSV row per generation to this file.
    #[arg(long, env = "WELDPATH_HISTORY")]
    pub history: Option<PathBuf>,
    /// What to optimize: makespan (default) or robust (a Pareto front of J against robustness).
    #[arg(long, value_parser = |s: &str| s.parse::<Objective>(), env = "WELDPATH_OBJECTIVE")]
    pub objective: Option<Objective>,
    /// Robustness measure of a robust run: slack (default) or monte_carlo.
    #[arg(long, value_parser = |s: &str| s.parse::<Robustness>(), env = "WELDPATH_ROBUSTNESS")]
    pub robustness: Option<Robustness>,
    /// Monte Carlo scenarios per individual during a robust search (default 30).
    #[arg(long, env = "WELDPATH_MC_SAMPLES")]
    pub mc_samples: Option<usize>,
    /// Monte Carlo scenarios for the final front (default 500).
    #[arg(long, env = "WELDPATH_FINAL_SAMPLES")]
    pub final_samples: Option<usize>,
    /// Perturbation of a robust run as a percentage (default 10%).
    #[arg(long, value_parser = super::robustness::parse_percentage, env = "WELDPATH_PERTURBATION")]
    pub perturbation: Option<f64>,
    /// Perturbation distribution: uniform (default) or normal.
    #[arg(long, value_parser = |s: &str| s.parse::<Distribution>(), env = "WELDPATH_DISTRIBUTION")]
    pub distribution: Option<Distribution>,
}

/// 64 random bits for a drawn seed, for runs that did not give one. Only the
/// CLI and the service draw them; the domain turns them into a seed.
pub fn entropy() -> u64 {
    use std::hash::{BuildHasher, Hasher};
    let mut h = std::collections::hash_map::RandomState::new().build_hasher();
    h.write_u128(std::time::SystemTime::now().duration_since(std::time::UNIX_EPOCH).map_or(0, |d| d.as_nanos()));
    h.write_u32(std::process::id());
    h.finish()
}

/// A flag that the first Ctrl-C (or SIGTERM) sets, so the run stops at the
/// next generation and still reports its best plan; a second one exits.
pub fn cancel_on_interrupt() -> Arc<AtomicBool> {
    let flag = Arc::new(AtomicBool::new(false));
    let handler = flag.clone();
    let installed = ctrlc::set_handler(move || {
        if handler.swap(true, Ordering::SeqCst) {
            std::process::exit(130);
        }
        eprintln!("interrupted: stopping, the generation under way is discarded (press Ctrl-C again to quit now)");
    });
    if let Err(e) = installed {
        tracing::warn!(error = %e, "cannot install the interrupt handler");
    }
    flag
}

/// The number of cores, the default thread count.
pub fn available_cores() -> usize {
    std::thread::available_parallelism().map_or(1, |n| n.get())
}

/// Shows progress: a bar on a terminal, log lines otherwise; writes history rows.
struct Progress {
    bar: Option<ProgressBar>,
    history: Option<BufWriter<File>>,
    last_log: Instant,
    error: Option<std::io::Error>,
}

impl Observer<Elitism> for Progress {
    fn on_generation(&mut self, r: &GenerationRecord, _: &SolverState) {
        if let Some(bar) = &self.bar {
            bar.set_position(r.generation);
            bar.set_message(format!(
                "best J {:.1}  deadlocks {}  {:.1}s",
                r.best_objective, r.best_deadlocks, r.elapsed_s
            ));
        } else if self.last_log.elapsed() >= Duration::from_secs(2) || r.generation == 0 {
            self.last_log = Instant::now();
            tracing::info!(
                generation = r.generation,
                best_objective = r.best_objective,
                best_makespan = r.best_makespan,
                best_deadlocks = r.best_deadlocks,
                elapsed_s = r.elapsed_s,
                "progress"
            );
        }
        if let Some(w) = &mut self.history {
            let row = writeln!(
                w,
                "{},{},{},{},{},{},{},{}",
                r.generation,
                r.elapsed_s,
                r.evaluations,
                r.best_objective,
                r.best_makespan,
                r.best_deadlocks,
                r.mean_objective,
                r.worst_objective
            );
            if let Err(e) = row {
                self.error.get_or_insert(e);
            }
        }
    }
}

/// Runs `weldpath solve`.
pub fn run(args: SolveArgs) -> Result<(), CliError> {
    let request = ParameterRequest {
        population: args.population,
        generations: args.generations,
        time_limit_s: args.time_limit,
        stagnation_generations: args.stagnation,
        target_objective: args.target,
        lambda: args.lambda,
        seed: args.seed,
        strategy: args.strategy,
        local_search: args.no_local_search.then_some(false),
        threads: args.threads,
        objective: args.objective,
        robustness: args.robustness,
        mc_samples: args.mc_samples,
        final_samples: args.final_samples,
        perturbation: args.perturbation,
        distribution: args.distribution,
        archive_size: None,
    };
    let params = request.resolve(entropy(), available_cores()).map_err(|errors| {
        CliError::Invalid(errors.iter().map(|e| format!("--{}: {}", flag_name(e.name), e.message)).collect())
    })?;
    let layout = read_layout(&args.layout)?;
    let residual = args.from.as_ref().map(|p| super::state::read_residual(&layout, p)).transpose()?;
    if residual.is_some() && params.objective == Objective::Robust {
        return Err(CliError::Invalid(vec!["--from: re-planning optimises the makespan objective only".into()]));
    }
    let current = match &residual {
        Some(res) => Some(match &args.plan {
            Some(p) => super::state::read_plan_from(&layout, res, p)?,
            None => crate::domain::naive::naive_plan(&res.layout),
        }),
        None => None,
    };
    let warm = match &residual {
        Some(_) => None,
        None => args.plan.as_ref().map(|p| read_plan(&layout, p)).transpose()?,
    };
    let history = match &args.history {
        Some(path) => {
            let mut w = BufWriter::new(
                File::create(path)
                    .map_err(|e| CliError::Invalid(vec![format!("/: cannot write {}: {e}", path.display())]))?,
            );
            writeln!(w, "generation,elapsed_s,evaluations,best_objective,best_makespan,best_deadlocks,mean_objective,worst_objective")
                .map_err(|e| CliError::Internal(e.to_string()))?;
            Some(w)
        }
        None => None,
    };
    let bar = std::io::stderr().is_terminal().then(|| {
        let bar = ProgressBar::new(params.generations);
        bar.set_style(
            ProgressStyle::with_template("{spinner} gen {pos}/{len} {wide_bar} {msg}")
                .unwrap_or_else(|_| ProgressStyle::default_bar()),
        );
        bar
    });
    tracing::info!(seed = params.seed, population = params.population, threads = params.threads, "solving");
    let internal = |e: crate::domain::optimizer::solver::SolverError| CliError::Internal(e.to_string());
    let recordings = args.recordings.bytes();
    if params.objective == Objective::Robust {
        return run_robust(&layout, params, warm, bar, args.out.as_deref());
    }
    let mut progress = Progress { bar, history, last_log: Instant::now(), error: None };
    let cancel = cancel_on_interrupt();
    if let (Some(residual), Some(current)) = (&residual, &current) {
        let result = crate::domain::start_state::replan(residual, current, params, recordings, &mut progress, &cancel)
            .map_err(internal)?;
        finish_progress(&mut progress)?;
        let mut details = serde_json::to_value(&result).map_err(|e| CliError::Internal(e.to_string()))?;
        if let Some(path) = &args.out {
            write_json(path, &details)?;
        }
        // The printed summary leaves out the per-robot figures the file has.
        if let Some(o) = details.as_object_mut() {
            o.remove("robots");
        }
        return print_json(&details);
    }
    let mut solver = Solver::new(&layout, params, warm).map_err(internal)?;
    solver.limit_recordings(recordings);
    let reason = solver.run(&mut progress, &cancel).map_err(internal)?;
    finish_progress(&mut progress)?;
    let result = solver.result(reason).map_err(internal)?;
    tracing::info!(
        stop_reason = reason.as_str(),
        objective = result.objective,
        generations = result.generations,
        "done"
    );
    let mut details = serde_json::to_value(&result).map_err(|e| CliError::Internal(e.to_string()))?;
    if let Some(path) = &args.out {
        write_json(path, &details)?;
    }
    // The printed summary leaves out the per-robot figures the file has.
    if let Some(o) = details.as_object_mut() {
        o.remove("robots");
    }
    print_json(&details)
}

/// Clears the bar and flushes the history.
fn finish_progress(progress: &mut Progress) -> Result<(), CliError> {
    if let Some(bar) = &progress.bar {
        bar.finish_and_clear();
    }
    if let Some(mut w) = progress.history.take() {
        w.flush().map_err(|e| CliError::Internal(format!("cannot write history: {e}")))?;
    }
    if let Some(e) = progress.error.take() {
        return Err(CliError::Internal(format!("cannot write history: {e}")));
    }
    Ok(())
}

/// The command-line flag for a parameter name.
fn flag_name(name: &str) -> &str {
    match name {
        "time_limit_s" => "time-limit",
        "stagnation_generations" => "stagnation",
        "target_objective" => "target",
        other => other,
    }
}

/// Progress of a robust run: a bar on a terminal, log lines otherwise.
struct RobustProgress {
    bar: Option<ProgressBar>,
    last_log: Instant,
}

impl Observer<Nsga2> for RobustProgress {
    fn on_generation(&mut self, r: &RobustRecord, _: &RobustState) {
        if let Some(bar) = &self.bar {
            bar.set_position(r.generation);
            bar.set_message(format!("front {}  hypervolume {:.4e}  {:.1}s", r.front.len(), r.hypervolume, r.elapsed_s));
        } else if self.last_log.elapsed() >= Duration::from_secs(2) || r.generation == 0 {
            self.last_log = Instant::now();
            tracing::info!(
                generation = r.generation,
                front_size = r.front.len(),
                hypervolume = r.hypervolume,
                best_makespan = r.best_makespan,
                elapsed_s = r.elapsed_s,
                "progress"
            );
        }
    }
}

/// Runs a robust (two-objective) solve and prints its summary.
fn run_robust(
    layout: &crate::domain::layout::Layout,
    params: crate::domain::optimizer::params::Parameters,
    warm: Option<crate::domain::plan::Plan>,
    bar: Option<ProgressBar>,
    out: Option<&std::path::Path>,
) -> Result<(), CliError> {
    let internal = |e: crate::domain::optimizer::solver::SolverError| CliError::Internal(e.to_string());
    let mut solver = RobustSolver::new(layout, params, warm).map_err(internal)?;
    let mut progress = RobustProgress { bar, last_log: Instant::now() };
    let result = solver.complete(&mut progress, &cancel_on_interrupt()).map_err(internal)?;
    if let Some(bar) = &progress.bar {
        bar.finish_and_clear();
    }
    let summary = serde_json::to_value(&result).map_err(|e| CliError::Internal(e.to_string()))?;
    if let Some(path) = out {
        write_json(path, &summary)?;
    }
    print_json(&summary)
}

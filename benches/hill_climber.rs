//! Runs the order-only hill climber peer on one layout and prints its best J
//! at 30, 60 and 120 s (those within the limit):
//!
//! ```sh
//! cargo bench --bench hill_climber -- examples/trans-panel-C10R4.json --time-limit 60 --seed 1
//! ```

#[path = "peers/hill_climber.rs"]
mod hill_climber;

use std::process::ExitCode;

use weldpath::domain::layout::Layout;

fn main() -> ExitCode {
    // `cargo bench` appends `--bench`; every other argument is ours.
    let args: Vec<String> = std::env::args().skip(1).filter(|a| a != "--bench").collect();
    let (mut path, mut limit, mut seed) = (None, 60.0, 1);
    let mut it = args.iter();
    while let Some(a) = it.next() {
        let value = |v: Option<&String>| v.and_then(|v| v.parse::<f64>().ok());
        match a.as_str() {
            "--time-limit" => match value(it.next()) {
                Some(v) if v > 0.0 => limit = v,
                _ => return usage("--time-limit needs a positive number of seconds"),
            },
            "--seed" => match it.next().and_then(|v| v.parse().ok()) {
                Some(v) => seed = v,
                None => return usage("--seed needs an integer"),
            },
            p if path.is_none() && !p.starts_with("--") => path = Some(p.to_string()),
            other => return usage(&format!("unexpected argument {other}")),
        }
    }
    let Some(path) = path else {
        // `cargo bench` without arguments runs every bench: nothing to do here.
        eprintln!("hill_climber: no layout given, nothing to run");
        return ExitCode::SUCCESS;
    };
    let layout = match std::fs::read_to_string(&path)
        .map_err(|e| e.to_string())
        .and_then(|t| Layout::from_json_str(&t).map_err(|p| format!("invalid layout: {p:?}")))
    {
        Ok(l) => l,
        Err(e) => return usage(&format!("{path}: {e}")),
    };
    let reports: Vec<f64> = [30.0, 60.0, 120.0].into_iter().filter(|&t| t < limit).collect();
    match hill_climber::climb(&layout, seed, limit, &reports) {
        Ok((_, checkpoints)) => {
            println!("elapsed_s,steps,objective,makespan,deadlocks");
            for c in checkpoints {
                println!(
                    "{:.1},{},{},{},{}",
                    c.elapsed_s, c.steps, c.best.objective, c.best.makespan, c.best.deadlocks
                );
            }
            ExitCode::SUCCESS
        }
        Err(e) => {
            eprintln!("hill_climber: {e}");
            ExitCode::FAILURE
        }
    }
}

fn usage(message: &str) -> ExitCode {
    eprintln!("hill_climber: {message}\nusage: cargo bench --bench hill_climber -- LAYOUT [--time-limit S] [--seed N]");
    ExitCode::from(2)
}

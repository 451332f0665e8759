//! The scaling benchmark's program part (issue 13): `solve`'s time to quality
//! on the scaled trans-panel cells, beside the order-only hill climber, and a
//! fixed number of simulations of one cell for instruction counting, and how
//! far the bottleneck search's losing candidates spread before they give up.
//!
//! ```sh
//! cargo build --release --bin weldpath --example scaling
//! # time to quality: one `weldpath solve` per cell, read from --history at each time
//! target/release/examples/scaling solve --at 30,60,120 --seed 1 --peer
//! # instruction counts per simulation: the difference between two repeat counts
//! valgrind --tool=callgrind target/release/examples/scaling simulate trans-panel-C15R4 --repeat 101
//! # which robots a losing candidate's run changes before it is abandoned
//! target/release/examples/scaling reach trans-panel --candidates 2000
//! ```
//!
//! `solve` runs `weldpath solve CELL --time-limit T --generations 10000000
//! --stagnation 10000000 --seed S --history CSV`, where T is the last of
//! `--at`, with the `weldpath` binary next to this program's directory, and
//! then (with `--peer`) the hill climber of `benches/peers/hill_climber.rs` on
//! one thread for the same time. A cell with a committed reference plan
//! (`CELL.best.plan.json`) also gets its J and the gap to it at the end.

#[path = "../benches/peers/hill_climber.rs"]
mod hill_climber;

use std::path::{Path, PathBuf};
use std::process::{Command, ExitCode};

use rand::{RngExt, SeedableRng};
use rand_xoshiro::Xoshiro256PlusPlus;
use serde_json::Value;
use weldpath::domain::layout::Layout;
use weldpath::domain::optimizer::focus::{SCREEN, bottleneck, screened_out};
use weldpath::domain::optimizer::operators::{GaRng, assignment};
use weldpath::domain::optimizer::proxy::Proxy;
use weldpath::domain::optimizer::ruin::{Recreation, Ruin};
use weldpath::domain::plan::Plan;
use weldpath::domain::simulator::{DEFAULT_LAMBDA, Simulator, SimulatorOptions, Snapshots, Span};
use weldpath::domain::start_queue::QueueKind;

const USAGE: &str = "\
usage: scaling simulate CELL [--repeat N] [--queue scan|heap] [--children full|incremental]
       scaling solve [--cells A,B,…] [--at 30,60,120] [--seed N] [--threads T] [--peer]
       scaling reach CELL [--candidates N] [--average W] [--seed N]

CELL is a name under examples/ without .json (trans-panel-C10R4); its naive
plan is CELL.plan.json, its reference plan (if any) CELL.best.plan.json. The default cells are C10R2, C10R4 and C15R4.
--children simulates N children of the naive plan (a swap, move or reversal
in one random robot's sequence each) instead of the naive plan N times:
each in full, or resumed from the naive plan's recorded run.
reach builds N candidates from the cell's reference plan (its naive plan
without one) as the bottleneck search does (of three ruins of about W welds,
5 unless given, around a weld of the bottleneck robot, each with regret
reinsertion, the one the proxy picks, if it passes the screen), simulates
each from the plan's recorded run with the plan's J as bound, and for those
abandoned compares their motions with the plan's up to the abandoning attempt.";

const DEFAULT_CELLS: [&str; 3] = ["trans-panel-C10R2", "trans-panel-C10R4", "trans-panel-C15R4"];

fn main() -> ExitCode {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let result = match args.first().map(String::as_str) {
        Some("simulate") => simulate(&args[1..]),
        Some("solve") => solve(&args[1..]),
        Some("reach") => reach(&args[1..]),
        _ => Err(USAGE.to_string()),
    };
    match result {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("{e}");
            ExitCode::from(2)
        }
    }
}

fn examples_dir() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("examples")
}

fn load(cell: &str) -> Result<(Layout, Plan), String> {
    let dir = examples_dir();
    let read = |p: PathBuf| std::fs::read_to_string(&p).map_err(|e| format!("{}: {e}", p.display()));
    let layout =
        Layout::from_json_str(&read(dir.join(format!("{cell}.json")))?).map_err(|p| format!("{cell}: {p:?}"))?;
    let plan = Plan::from_json_str(&layout, &read(dir.join(format!("{cell}.plan.json")))?)
        .map_err(|p| format!("{cell} plan: {p:?}"))?;
    Ok((layout, plan))
}

/// J of the cell's committed reference plan, `CELL.best.plan.json`, if it has one.
fn reference(layout: &Layout, cell: &str) -> Result<Option<f64>, String> {
    let path = examples_dir().join(format!("{cell}.best.plan.json"));
    let Ok(text) = std::fs::read_to_string(&path) else { return Ok(None) };
    let plan = Plan::from_json_str(layout, &text).map_err(|p| format!("{}: {p:?}", path.display()))?;
    let outcome = Simulator::new(layout, DEFAULT_LAMBDA).evaluate(&plan).map_err(|e| e.to_string())?;
    Ok(Some(outcome.objective))
}

/// Simulates one cell's naive plan `--repeat` times and prints its figures.
fn simulate(args: &[String]) -> Result<(), String> {
    let cell = args.first().ok_or(USAGE)?;
    let (mut repeat, mut options, mut children) = (1u64, SimulatorOptions::default(), None);
    let mut it = args[1..].iter();
    while let Some(a) = it.next() {
        match (a.as_str(), it.next().map(String::as_str)) {
            ("--repeat", Some(n)) => repeat = n.parse().map_err(|_| USAGE.to_string())?,
            ("--queue", Some("scan")) => options.queue = QueueKind::Scan,
            ("--queue", Some("heap")) => options.queue = QueueKind::Heap,
            ("--children", Some(mode @ ("full" | "incremental"))) => children = Some(mode == "incremental"),
            _ => return Err(USAGE.to_string()),
        }
    }
    let (layout, plan) = load(cell)?;
    let mut sim = Simulator::with_options(&layout, DEFAULT_LAMBDA, options);
    if let Some(incremental) = children {
        return simulate_children(cell, &mut sim, &plan, repeat, incremental);
    }
    let mut out = None;
    for _ in 0..repeat {
        out = Some(sim.evaluate(&plan).map_err(|e| e.to_string())?);
    }
    if let Some(out) = out {
        println!(
            "{cell}: {} robots, {} welds, {} queue events, makespan {}, {} deadlocks, {} simulations",
            layout.robots.len(),
            layout.welds.len(),
            sim.last_events(),
            out.makespan,
            out.deadlocks,
            repeat
        );
    }
    Ok(())
}

/// Simulates `repeat` children of `plan`, each from `plan`'s recorded run or in full.
fn simulate_children(
    cell: &str,
    sim: &mut Simulator,
    plan: &Plan,
    repeat: u64,
    incremental: bool,
) -> Result<(), String> {
    let mut rng = Xoshiro256PlusPlus::seed_from_u64(1);
    let mut snapshots = Snapshots::new();
    sim.evaluate_recording(plan, &mut snapshots).map_err(|e| e.to_string())?;
    let movable: Vec<usize> = (0..plan.sequences.len()).filter(|&r| plan.sequences[r].len() >= 2).collect();
    if movable.is_empty() {
        return Err(format!("{cell}: no robot has two welds"));
    }
    let (mut events, mut skipped, mut objective) = (0u64, 0u64, 0.0);
    let mut child = plan.clone();
    for _ in 0..repeat {
        let r = movable[rng.random_range(0..movable.len())];
        let n = plan.sequences[r].len();
        let (i, j) = (rng.random_range(0..n), rng.random_range(0..n));
        child.sequences[r].clone_from(&plan.sequences[r]);
        match rng.random_range(0..3u8) {
            0 => child.sequences[r].swap(i, j),
            1 => {
                let w = child.sequences[r].remove(i);
                child.sequences[r].insert(j, w);
            }
            _ => child.sequences[r][i.min(j)..=i.max(j)].reverse(),
        }
        let out = if incremental { sim.evaluate_from(&child, &snapshots) } else { sim.evaluate(&child) };
        objective += out.map_err(|e| e.to_string())?.objective;
        events += sim.last_events();
        skipped += if incremental { sim.last_resumed_at() } else { 0 };
        child.sequences[r].clone_from(&plan.sequences[r]);
    }
    println!(
        "{cell}: {repeat} children ({}), {events} events, {skipped} taken from snapshots ({:.1} %), mean J {:.3}",
        if incremental { "incremental" } else { "full" },
        100.0 * skipped as f64 / events.max(1) as f64,
        objective / repeat.max(1) as f64
    );
    Ok(())
}

/// A robot's motions as (start, end, target) that began before `before`.
fn motions_before(spans: &[Span], robot: usize, before: f64) -> Vec<(f64, f64, f64, f64)> {
    spans.iter().filter(|s| s.robot == robot && s.start < before).map(|s| (s.start, s.end, s.to.x, s.to.y)).collect()
}

/// Which robots the bottleneck search's losing candidates change before
/// their runs give up, and how many of the motions started meanwhile are
/// theirs: what an evaluation that simulated only the robots a change
/// reaches would have left to simulate.
fn reach(args: &[String]) -> Result<(), String> {
    let cell = args.first().ok_or(USAGE)?;
    let (mut candidates, mut seed, mut average) = (2000u64, 1u64, 5usize);
    let mut it = args[1..].iter();
    while let Some(a) = it.next() {
        let value = it.next().and_then(|v| v.parse::<u64>().ok()).ok_or(USAGE.to_string())?;
        match a.as_str() {
            "--candidates" => candidates = value,
            "--seed" => seed = value,
            "--average" => average = value as usize,
            _ => return Err(USAGE.to_string()),
        }
    }
    let (layout, naive) = load(cell)?;
    let best = examples_dir().join(format!("{cell}.best.plan.json"));
    let plan = match std::fs::read_to_string(&best) {
        Ok(text) => Plan::from_json_str(&layout, &text).map_err(|p| format!("{}: {p:?}", best.display()))?,
        Err(_) => naive,
    };
    let (proxy, ruin) = (Proxy::new(&layout), Ruin::new(&layout));
    let mut sim = Simulator::new(&layout, DEFAULT_LAMBDA);
    let mut recorded = Snapshots::new();
    let bound = sim.evaluate_recording(&plan, &mut recorded).map_err(|e| e.to_string())?.objective;
    let neck = bottleneck(sim.robot_outcomes());
    if plan.sequences[neck].is_empty() {
        return Err(format!("{cell}: the plan has no welds"));
    }
    let owner = assignment(&plan, layout.welds.len());
    let (mut parent_spans, mut child_spans) = (Vec::new(), Vec::new());
    sim.timeline(&plan, &mut parent_spans).map_err(|e| e.to_string())?;
    let mut rng = GaRng::seed_from_u64(seed);
    let (mut removed, mut touched, mut work) = (Vec::new(), Vec::new(), Recreation::default());
    let n = layout.robots.len();
    // Sums over the abandoned candidates.
    let (mut built, mut abandoned, mut resumed, mut simulated) = (0u64, 0u64, 0u64, 0u64);
    let (mut changed, mut reached, mut window, mut theirs) = (0u64, 0u64, 0u64, 0u64);
    // The same for the robots whose motions differ and their neighbours,
    // whose attempts check a robot whose motions differ.
    let (mut near, mut theirs_near) = (0u64, 0u64);
    // The longest proxy route of the touched robots in `p`.
    let longest =
        |p: &Plan, touched: &[usize]| touched.iter().map(|&r| proxy.route_time(r, &p.sequences[r])).fold(0.0, f64::max);
    // Rounds whose pick the screen refused count too, so that a plan whose
    // every candidate is screened out ends.
    let mut rounds = 0u64;
    while built < candidates && rounds < candidates.saturating_mul(100) {
        rounds += 1;
        // Of SCREEN candidates, the one whose touched robots' longest proxy
        // route grew least, if it did not grow (as the search picks).
        let mut pick: Option<(f64, f64, Plan)> = None;
        for _ in 0..SCREEN {
            let mut child = plan.clone();
            let seq = &plan.sequences[neck];
            let w = seq[rng.random_range(0..seq.len())];
            ruin.ruin(&mut child, &owner, w, average, &mut removed, &mut touched, &mut rng);
            ruin.recreate(&layout, &proxy, &mut child, &mut removed, &mut touched, &mut work, &mut rng);
            let (after, before) = (longest(&child, &touched), longest(&plan, &touched));
            if pick.as_ref().is_none_or(|&(a, b, _)| after / before < a / b) {
                pick = Some((after, before, child));
            }
        }
        let Some((after, before, child)) = pick else { continue };
        if screened_out(after, before) || child == plan {
            continue;
        }
        built += 1;
        let run = sim.evaluate_from_within(&child, &recorded, bound).map_err(|e| e.to_string())?;
        if run.is_some() {
            continue;
        }
        abandoned += 1;
        resumed += sim.last_resumed_at();
        simulated += sim.last_events() - sim.last_resumed_at();
        let until = sim.last_abandoned_at();
        changed += (0..n).filter(|&r| child.sequences[r] != plan.sequences[r]).count() as u64;
        sim.timeline(&child, &mut child_spans).map_err(|e| e.to_string())?;
        // The robots whose motions before the abandoning attempt differ,
        // and when the first of them differs.
        let mut first_difference = f64::INFINITY;
        let mut differs = vec![false; n];
        for (r, d) in differs.iter_mut().enumerate() {
            let (a, b) = (motions_before(&parent_spans, r, until), motions_before(&child_spans, r, until));
            let same = a.iter().zip(&b).take_while(|(x, y)| x == y).count();
            if same < a.len() || same < b.len() {
                *d = true;
                let at = |m: &[(f64, f64, f64, f64)]| m.get(same).map_or(f64::INFINITY, |x| x.0);
                first_difference = first_difference.min(at(&a)).min(at(&b));
            }
        }
        reached += differs.iter().filter(|&&d| d).count() as u64;
        let mut beside = differs.clone();
        for r in (0..n).filter(|&r| differs[r]) {
            sim.neighbours().of(r).for_each(|m| beside[m] = true);
        }
        near += beside.iter().filter(|&&d| d).count() as u64;
        let meanwhile = child_spans.iter().filter(|s| s.start >= first_difference && s.start < until);
        for s in meanwhile {
            window += 1;
            theirs += u64::from(differs[s.robot]);
            theirs_near += u64::from(beside[s.robot]);
        }
    }
    let per = |x: u64| x as f64 / abandoned.max(1) as f64;
    println!(
        "{cell}: {built} candidates ({} more screened out or unchanged), {abandoned} abandoned ({:.1} %); per abandoned run: \
         {:.1} robots changed, \
         {:.2} of {n} robots whose motions differ before it gives up, {:.1} events resumed from the recording \
         and {:.1} simulated, {:.1} motions started from the first difference on, {:.1} of them ({:.1} %) by \
         robots whose motions differ; with their neighbours {:.2} robots, {:.1} motions ({:.1} %)",
        rounds - built,
        100.0 * abandoned as f64 / built.max(1) as f64,
        per(changed),
        per(reached),
        per(resumed),
        per(simulated),
        per(window),
        per(theirs),
        100.0 * theirs as f64 / window.max(1) as f64,
        per(near),
        per(theirs_near),
        100.0 * theirs_near as f64 / window.max(1) as f64
    );
    Ok(())
}

/// One `solve` history row: (elapsed s, best makespan, best J, generation).
type Row = (f64, f64, f64, u64);

fn solve(args: &[String]) -> Result<(), String> {
    let mut cells: Vec<String> = DEFAULT_CELLS.iter().map(|c| c.to_string()).collect();
    let mut at = vec![30.0, 60.0, 120.0];
    let (mut seed, mut threads, mut peer) = (1u64, None, false);
    let mut it = args.iter();
    while let Some(a) = it.next() {
        let mut value = || it.next().cloned().ok_or(USAGE.to_string());
        match a.as_str() {
            "--cells" => cells = value()?.split(',').map(str::to_string).collect(),
            "--at" => {
                at = value()?
                    .split(',')
                    .map(|t| t.parse::<f64>().map_err(|_| USAGE.to_string()))
                    .collect::<Result<_, _>>()?;
            }
            "--seed" => seed = value()?.parse().map_err(|_| USAGE.to_string())?,
            "--threads" => threads = Some(value()?),
            "--peer" => peer = true,
            _ => return Err(USAGE.to_string()),
        }
    }
    if at.is_empty() || at.windows(2).any(|w| w[0] >= w[1]) || at[0] <= 0.0 {
        return Err("--at needs ascending positive times".to_string());
    }
    let limit = at[at.len() - 1];
    let exe = std::env::current_exe().map_err(|e| e.to_string())?;
    let weldpath = exe.parent().and_then(Path::parent).map(|d| d.join("weldpath")).ok_or("no weldpath binary")?;
    let scratch = std::env::temp_dir();
    let mut header = "| cell | robots | welds | lower bound s |".to_string();
    for t in &at {
        header += &format!(" makespan at {t} s | gap |");
    }
    header += " generations/s | reference s | gap to it at the end |";
    if peer {
        for t in &at {
            header += &format!(" hill climber at {t} s |");
        }
        header += " ratio at the end |";
    }
    let columns = header.matches('|').count() - 1;
    let mut lines = vec![header, format!("|{}", " --- |".repeat(columns))];
    for cell in &cells {
        let (layout, _) = load(cell)?;
        let history = scratch.join(format!("weldpath-scaling-{cell}-{seed}.csv"));
        let mut cmd = Command::new(&weldpath);
        cmd.arg("solve").arg(examples_dir().join(format!("{cell}.json")));
        cmd.args(["--time-limit", &limit.to_string(), "--generations", "10000000", "--stagnation", "10000000"]);
        cmd.args(["--seed", &seed.to_string(), "--log-format", "json"]).arg("--history").arg(&history);
        if let Some(t) = &threads {
            cmd.args(["--threads", t]);
        }
        eprintln!("{cell}: solving for {limit} s");
        let output = cmd.output().map_err(|e| format!("{}: {e}", weldpath.display()))?;
        if !output.status.success() {
            return Err(format!("solve {cell} failed: {}", String::from_utf8_lossy(&output.stderr)));
        }
        let result: Value = serde_json::from_slice(&output.stdout).map_err(|e| e.to_string())?;
        let number = |k: &str| result[k].as_f64().ok_or(format!("{cell}: no {k} in the result"));
        let (bound, elapsed) = (number("lower_bound")?, number("elapsed_s")?);
        let generations = number("generations")?;
        let rows = read_history(&history)?;
        let mut line = format!("| {cell} | {} | {} | {bound:.1} |", layout.robots.len(), layout.welds.len());
        let mut last = f64::NAN;
        for &t in &at {
            let row = rows.iter().take_while(|r| r.0 <= t).last().ok_or(format!("{cell}: no history by {t} s"))?;
            let gap = 100.0 * (row.1 - bound) / bound;
            line += &format!(" {:.1} (J {:.1}, gen {}) | {gap:.2} % |", row.1, row.2, row.3);
            last = row.2;
        }
        line += &format!(" {:.1} |", generations / elapsed);
        match reference(&layout, cell)? {
            Some(r) => line += &format!(" {r:.1} | {:.2} % |", 100.0 * (last - r) / r),
            None => line += " – | – |",
        }
        if peer {
            eprintln!("{cell}: hill climber for {limit} s");
            let (_, checkpoints) = hill_climber::climb(&layout, seed, limit, &at).map_err(|e| e.to_string())?;
            for c in checkpoints.iter().take(at.len()) {
                let (m, j, steps, s) = (c.best.makespan, c.best.objective, c.steps, c.elapsed_s);
                line += &format!(" {m:.1} (J {j:.1}, {steps} steps in {s:.0} s) |");
            }
            let end = checkpoints.last().map_or(f64::NAN, |c| c.best.objective);
            line += &format!(" {:.3} |", last / end);
        }
        println!("{line}");
        lines.push(line);
    }
    println!("\n{}", lines.join("\n"));
    Ok(())
}

/// The rows of a `solve --history` file.
fn read_history(path: &Path) -> Result<Vec<Row>, String> {
    let text = std::fs::read_to_string(path).map_err(|e| format!("{}: {e}", path.display()))?;
    let mut rows = Vec::new();
    for line in text.lines().skip(1) {
        let f: Vec<&str> = line.split(',').collect();
        let parse = |i: usize| f.get(i).and_then(|v| v.parse::<f64>().ok()).ok_or(format!("bad history row {line}"));
        rows.push((parse(1)?, parse(4)?, parse(3)?, parse(0)? as u64));
    }
    Ok(rows)
}

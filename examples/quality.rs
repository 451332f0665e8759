//! The optimizer's quality benchmark: weldpath against published references
//! and against OR-Tools on TSP and min-max multiple-TSP instances.
//!
//! With interference disabled, zero static times, zero-length welds at the
//! cities, travel speed 1 and every robot homed at the depot (node 1) with
//! `return_home`, weldpath's problem is exactly the TSP (one robot) or the
//! min-max multiple TSP (several robots, free assignment, minimise the longest
//! closed tour), with unrounded Euclidean distances.
//!
//! For every row of `benches/data/references.csv` (published references) and
//! of `benches/data/own/references.csv` (weldpath's own instances, whose
//! reference is the best of OR-Tools and weldpath given 300 s each; see
//! `benches/data/PROVENANCE.md`) this program builds that
//! layout, solves it under a wall-time limit, re-measures the best plan's
//! longest tour independently (exiting with code 1 if it differs from the
//! reported makespan), then runs the OR-Tools peer
//! `benches/peers/ortools_minmax.py` with the same time limit, one solver at
//! a time, and prints a comparison table.
//!
//! ```sh
//! cargo run --release --example quality -- --time-limit 30
//! cargo run --release --example quality -- --only mtsp51 --no-peer --markdown
//! ```

use std::path::{Path, PathBuf};
use std::process::{Command, ExitCode};
use std::sync::atomic::AtomicBool;
use std::time::Instant;

use serde_json::{Value, json};
use weldpath::domain::layout::Layout;
use weldpath::domain::optimizer::params::ParameterRequest;
use weldpath::domain::optimizer::solver::{NoObserver, Solver};

/// The usage text printed by `--help` and after a bad option.
const USAGE: &str = "\
usage: cargo run --release --example quality -- [options]

options:
  --time-limit S   wall-time limit per solver run, seconds (default 30)
  --seed N         weldpath seed (default 1)
  --threads T      weldpath evaluation threads (default 2)
  --only NAME      run only the rows whose instance is NAME
  --no-peer        skip the OR-Tools peer
  --python PATH    Python for the peer (default /tmp/ortools-venv/bin/python
                   if it exists, else python3)
  --markdown       print the table as a Markdown table
  --help           print this text";

/// The Python of the peer's virtual environment, used when it exists.
const VENV_PYTHON: &str = "/tmp/ortools-venv/bin/python";

/// Largest relative difference allowed between the reported makespan and
/// the independently re-measured longest tour.
const SANITY_TOLERANCE: f64 = 1e-6;

/// The command-line options.
#[derive(Debug, Clone)]
struct Options {
    /// Wall-time limit of each solver run, s.
    time_limit_s: f64,
    /// weldpath's seed.
    seed: u64,
    /// weldpath's evaluation threads.
    threads: usize,
    /// Only rows whose instance equals this name.
    only: Option<String>,
    /// Whether the OR-Tools peer runs.
    peer: bool,
    /// The Python interpreter that runs the peer.
    python: PathBuf,
    /// Whether the table is printed as Markdown.
    markdown: bool,
}

/// What the command line asks for.
enum Action {
    /// Run the benchmark with these options.
    Run(Options),
    /// Print the usage text and stop.
    Help,
}

/// Parses the value following option `name`.
fn option_value<T: std::str::FromStr>(name: &str, args: &mut impl Iterator<Item = String>) -> Result<T, String> {
    let raw = args.next().ok_or_else(|| format!("{name} needs a value"))?;
    raw.parse().map_err(|_| format!("{name}: cannot parse {raw:?}"))
}

/// Parses the command line (without the program name).
fn parse_options(args: impl IntoIterator<Item = String>) -> Result<Action, String> {
    let mut args = args.into_iter();
    let mut options = Options {
        time_limit_s: 30.0,
        seed: 1,
        threads: 2,
        only: None,
        peer: true,
        python: if Path::new(VENV_PYTHON).exists() { PathBuf::from(VENV_PYTHON) } else { PathBuf::from("python3") },
        markdown: false,
    };
    while let Some(arg) = args.next() {
        match arg.as_str() {
            "--time-limit" => options.time_limit_s = option_value(&arg, &mut args)?,
            "--seed" => options.seed = option_value(&arg, &mut args)?,
            "--threads" => options.threads = option_value(&arg, &mut args)?,
            "--only" => options.only = Some(option_value(&arg, &mut args)?),
            "--python" => options.python = option_value(&arg, &mut args)?,
            "--no-peer" => options.peer = false,
            "--markdown" => options.markdown = true,
            "--help" | "-h" => return Ok(Action::Help),
            other => return Err(format!("unknown option {other:?}")),
        }
    }
    if !(options.time_limit_s.is_finite() && options.time_limit_s > 0.0) {
        return Err(format!("--time-limit must be a number > 0, got {}", options.time_limit_s));
    }
    if options.threads == 0 {
        return Err("--threads must be >= 1".into());
    }
    Ok(Action::Run(options))
}

/// One row of `references.csv`.
#[derive(Debug, Clone)]
struct Reference {
    /// Instance name.
    instance: String,
    /// The `.tsp` file, relative to `benches/data`.
    file: String,
    /// Number of robots (salesmen).
    robots: usize,
    /// The reference value: the best known longest closed tour.
    value: f64,
}

/// Reads `references.csv` (header
/// `instance,file,robots,objective,reference,status,source`).
fn read_references(path: &Path) -> Result<Vec<Reference>, String> {
    let text = std::fs::read_to_string(path).map_err(|e| format!("{}: {e}", path.display()))?;
    let mut lines = text.lines().enumerate();
    let header = lines.next().map(|(_, h)| h.trim()).unwrap_or_default();
    let columns: Vec<&str> = header.split(',').collect();
    let column = |name: &str| {
        columns.iter().position(|c| *c == name).ok_or_else(|| format!("{}: no column {name:?}", path.display()))
    };
    let (instance, file, robots, reference) =
        (column("instance")?, column("file")?, column("robots")?, column("reference")?);
    let mut rows = Vec::new();
    for (n, line) in lines {
        if line.trim().is_empty() {
            continue;
        }
        // The last column (source) is free text and may hold commas.
        let fields: Vec<&str> = line.splitn(columns.len(), ',').map(str::trim).collect();
        let at =
            |i: usize| fields.get(i).copied().ok_or_else(|| format!("{}:{}: too few columns", path.display(), n + 1));
        let robots_field = at(robots)?;
        let reference_field = at(reference)?;
        let row = Reference {
            instance: at(instance)?.to_string(),
            file: at(file)?.to_string(),
            robots: robots_field
                .parse()
                .map_err(|_| format!("{}:{}: bad robots {robots_field:?}", path.display(), n + 1))?,
            value: reference_field
                .parse()
                .map_err(|_| format!("{}:{}: bad reference {reference_field:?}", path.display(), n + 1))?,
        };
        if row.robots == 0 {
            return Err(format!("{}:{}: robots must be >= 1", path.display(), n + 1));
        }
        rows.push(row);
    }
    Ok(rows)
}

/// Reads the node coordinates of a TSPLIB `EUC_2D` file, in node order
/// (node 1, the depot, first).
fn read_tsp(path: &Path) -> Result<Vec<[f64; 2]>, String> {
    let text = std::fs::read_to_string(path).map_err(|e| format!("{}: {e}", path.display()))?;
    let at_line = |n: usize| format!("{}:{}", path.display(), n + 1);
    let mut dimension: Option<usize> = None;
    let mut in_coords = false;
    let mut nodes: Vec<[f64; 2]> = Vec::new();
    for (n, line) in text.lines().enumerate() {
        let line = line.trim();
        if line.is_empty() {
            continue;
        }
        if line == "EOF" {
            break;
        }
        if !in_coords {
            if line.starts_with("NODE_COORD_SECTION") {
                in_coords = true;
            } else if let Some((key, value)) = line.split_once(':') {
                match (key.trim(), value.trim()) {
                    ("DIMENSION", v) => {
                        dimension = Some(v.parse().map_err(|_| format!("{}: bad DIMENSION {v:?}", at_line(n)))?);
                    }
                    ("EDGE_WEIGHT_TYPE", v) if v != "EUC_2D" => {
                        return Err(format!("{}: EDGE_WEIGHT_TYPE {v} is not EUC_2D", at_line(n)));
                    }
                    _ => {}
                }
            }
            continue;
        }
        let fields: Vec<&str> = line.split_whitespace().collect();
        let [index, x, y] = fields[..] else {
            return Err(format!("{}: expected `index x y`, got {line:?}", at_line(n)));
        };
        let index: usize = index.parse().map_err(|_| format!("{}: bad node index {index:?}", at_line(n)))?;
        if index != nodes.len() + 1 {
            return Err(format!("{}: node {index} out of order (expected {})", at_line(n), nodes.len() + 1));
        }
        let coordinate = |s: &str| -> Result<f64, String> {
            s.parse::<f64>()
                .ok()
                .filter(|v| v.is_finite())
                .ok_or_else(|| format!("{}: bad coordinate {s:?}", at_line(n)))
        };
        nodes.push([coordinate(x)?, coordinate(y)?]);
    }
    if !in_coords {
        return Err(format!("{}: no NODE_COORD_SECTION", path.display()));
    }
    if let Some(d) = dimension
        && d != nodes.len()
    {
        return Err(format!("{}: DIMENSION is {d} but {} nodes are listed", path.display(), nodes.len()));
    }
    if nodes.len() < 2 {
        return Err(format!("{}: fewer than two nodes", path.display()));
    }
    Ok(nodes)
}

/// Unrounded Euclidean distance.
fn dist(a: [f64; 2], b: [f64; 2]) -> f64 {
    (a[0] - b[0]).hypot(a[1] - b[1])
}

/// The layout document whose optimum is the instance's (min-max) TSP optimum:
/// node 1 is every robot's home, nodes 2..=n are zero-length welds, nothing
/// takes time but travel at speed 1, and robots do not interfere.
fn layout_document(name: &str, nodes: &[[f64; 2]], robots: usize) -> Value {
    // Translate so every coordinate is >= 0 (distances are unchanged).
    let min = |k: usize| nodes.iter().map(|p| p[k]).fold(f64::INFINITY, f64::min);
    let shift = [min(0).min(0.0), min(1).min(0.0)];
    let points: Vec<[f64; 2]> = nodes.iter().map(|p| [p[0] - shift[0], p[1] - shift[1]]).collect();
    let max = |k: usize| points.iter().map(|p| p[k]).fold(0.0, f64::max);
    let (width, height) = (max(0) + 1.0, max(1) + 1.0);
    let depot = points[0];
    let robots: Vec<Value> = (1..=robots)
        .map(|r| {
            json!({
                "id": format!("R{r}"),
                "home": depot,
                "reach": {"min": [0.0, 0.0], "max": [width, height]},
                "return_home": true,
            })
        })
        .collect();
    let welds: Vec<Value> = points
        .iter()
        .enumerate()
        .skip(1)
        .map(|(i, p)| json!({"id": format!("C{}", i + 1), "start": p, "end": p}))
        .collect();
    json!({
        "name": name,
        "table": {"width": width, "height": height},
        "defaults": {
            "travel_speed": 1,
            "weld_speed": 1,
            "descend_time": 0,
            "sense_time": 0,
            "ascend_time": 0,
            "service_time": 0,
        },
        "interference": {"enabled": false},
        "robots": robots,
        "workpieces": [{"id": "cities", "origin": [0, 0], "welds": welds}],
    })
}

/// The closed tour length depot → nodes → depot, nodes given 1-based.
fn tour_length(nodes: &[[f64; 2]], tour: &[usize]) -> f64 {
    let depot = nodes[0];
    let mut at = depot;
    let mut length = 0.0;
    for &node in tour {
        let p = nodes[node - 1];
        length += dist(at, p);
        at = p;
    }
    length + dist(at, depot)
}

/// The longest closed tour of `tours` (1-based node ids, depot excluded),
/// after checking that every city 2..=n is visited exactly once.
fn longest_tour(nodes: &[[f64; 2]], tours: &[Vec<usize>]) -> Result<f64, String> {
    let mut visits = vec![0usize; nodes.len() + 1];
    for &node in tours.iter().flatten() {
        if !(2..=nodes.len()).contains(&node) {
            return Err(format!("node {node} is not a city"));
        }
        visits[node] += 1;
    }
    if let Some(node) = (2..=nodes.len()).find(|&c| visits[c] != 1) {
        return Err(format!("city {node} is visited {} times", visits[node]));
    }
    Ok(tours.iter().map(|t| tour_length(nodes, t)).fold(0.0, f64::max))
}

/// What one solver run produced.
#[derive(Debug, Clone, Copy)]
struct Outcome {
    /// The longest closed tour.
    value: f64,
    /// Wall time, s.
    time_s: f64,
}

/// Solves one row with weldpath and checks the result independently: the
/// plan must visit every city once, have no deadlock, and its longest tour,
/// re-measured here, must equal the reported makespan.
fn run_weldpath(row: &Reference, nodes: &[[f64; 2]], options: &Options) -> Result<Outcome, String> {
    let name = format!("{}-{}", row.instance, row.robots);
    let doc = layout_document(&name, nodes, row.robots);
    let layout = Layout::from_value(&doc).map_err(|p| format!("{name}: layout rejected: {p}"))?;
    let params = ParameterRequest {
        time_limit_s: Some(options.time_limit_s),
        generations: Some(10_000_000),
        stagnation_generations: Some(10_000_000),
        seed: Some(options.seed),
        threads: Some(options.threads),
        ..Default::default()
    }
    .resolve(options.seed, options.threads)
    .map_err(|errors| {
        let text: Vec<String> = errors.iter().map(ToString::to_string).collect();
        format!("{name}: bad parameters: {}", text.join("; "))
    })?;
    let mut solver = Solver::new(&layout, params, None).map_err(|e| format!("{name}: cannot start: {e}"))?;
    let reason =
        solver.run(&mut NoObserver, &AtomicBool::new(false)).map_err(|e| format!("{name}: run failed: {e}"))?;
    let result = solver.result(reason).map_err(|e| format!("{name}: no result: {e}"))?;
    eprintln!(
        "  weldpath: makespan {:.4}, {} generations, {} evaluations, {:.2} s, stopped by {}",
        result.makespan,
        result.generations,
        result.evaluations,
        result.elapsed_s,
        reason.as_str()
    );

    // Weld index i is city node i + 2.
    let plan = result.plan.plan(&layout).map_err(|e| format!("{name}: bad result plan: {e}"))?;
    let tours: Vec<Vec<usize>> = plan.sequences.iter().map(|s| s.iter().map(|&w| w + 2).collect()).collect();
    let check = longest_tour(nodes, &tours).and_then(|longest| {
        let diff = (longest - result.makespan).abs();
        if result.deadlocks != 0 {
            Err(format!("{} deadlocks with interference disabled", result.deadlocks))
        } else if diff > SANITY_TOLERANCE * result.makespan.abs().max(f64::MIN_POSITIVE) {
            Err(format!(
                "makespan {} but the plan's longest tour measures {longest} (difference {diff:e})",
                result.makespan
            ))
        } else {
            Ok(Outcome { value: result.makespan, time_s: result.elapsed_s })
        }
    });
    check.map_err(|e| format!("{name}: sanity check failed: {e}"))
}

/// Runs the OR-Tools peer on one row and re-measures its routes.
fn run_peer(row: &Reference, tsp: &Path, nodes: &[[f64; 2]], options: &Options) -> Result<Outcome, String> {
    let script = Path::new(env!("CARGO_MANIFEST_DIR")).join("benches/peers/ortools_minmax.py");
    let started = Instant::now();
    let output = Command::new(&options.python)
        .arg(&script)
        .arg(tsp)
        .arg("--robots")
        .arg(row.robots.to_string())
        .arg("--time-limit")
        .arg(options.time_limit_s.to_string())
        .output()
        .map_err(|e| format!("cannot run {}: {e}", options.python.display()))?;
    let wall_s = started.elapsed().as_secs_f64();
    if !output.status.success() {
        let stderr = String::from_utf8_lossy(&output.stderr);
        let last = stderr.lines().rev().find(|l| !l.trim().is_empty()).unwrap_or("");
        return Err(format!("peer exited with {}: {}", output.status, last.trim()));
    }
    let stdout = String::from_utf8_lossy(&output.stdout);
    let line = stdout.lines().rev().find(|l| !l.trim().is_empty()).ok_or("peer printed nothing")?;
    let report: Value = serde_json::from_str(line).map_err(|e| format!("peer output is not JSON ({e}): {line}"))?;
    let value = report["value"].as_f64().ok_or_else(|| format!("peer output has no numeric value: {line}"))?;
    let time_s = report["time_s"].as_f64().unwrap_or(wall_s);
    let status = report["status"].as_str().unwrap_or("?");
    eprintln!("  OR-Tools: value {value:.4}, {time_s:.2} s, status {status}");

    // Re-measure the peer's routes too; a mismatch is only reported.
    let routes: Option<Vec<Vec<usize>>> = report["routes"].as_array().and_then(|routes| {
        routes
            .iter()
            .map(|r| r.as_array()?.iter().map(|n| n.as_u64().and_then(|n| usize::try_from(n).ok())).collect())
            .collect()
    });
    match routes.map(|r| longest_tour(nodes, &r)) {
        Some(Ok(longest)) if (longest - value).abs() <= SANITY_TOLERANCE * value.abs() => {}
        Some(Ok(longest)) => {
            eprintln!("  note: OR-Tools reports {value} but its routes measure {longest}");
        }
        Some(Err(e)) => eprintln!("  note: OR-Tools routes are not a valid solution: {e}"),
        None => eprintln!("  note: OR-Tools output has no readable routes"),
    }
    Ok(Outcome { value, time_s })
}

/// One line of the result table.
struct TableRow {
    /// Instance name.
    instance: String,
    /// Number of robots.
    robots: usize,
    /// The reference value.
    reference: f64,
    /// weldpath's result.
    weldpath: Outcome,
    /// OR-Tools' result, if the peer ran and succeeded.
    peer: Option<Outcome>,
}

/// 100·(value − reference)/reference, signed, three decimals.
fn gap_percent(value: f64, reference: f64) -> String {
    format!("{:+.3}", 100.0 * (value - reference) / reference)
}

/// The cells of one table line, in column order.
fn cells(row: &TableRow) -> Vec<String> {
    let na = || "n/a".to_string();
    let mut cells = vec![
        row.instance.clone(),
        row.robots.to_string(),
        format!("{:.4}", row.reference),
        format!("{:.4}", row.weldpath.value),
        gap_percent(row.weldpath.value, row.reference),
        format!("{:.2}", row.weldpath.time_s),
    ];
    match row.peer {
        Some(p) => {
            cells.extend([format!("{:.4}", p.value), gap_percent(p.value, row.reference), format!("{:.2}", p.time_s)])
        }
        None => cells.extend([na(), na(), na()]),
    }
    cells
}

/// The column headers.
const HEADERS: [&str; 9] =
    ["instance", "robots", "reference", "weldpath", "gap %", "time s", "OR-Tools", "gap %", "time s"];

/// Renders the table, as Markdown or as aligned plain text. Every column but
/// the first is right-aligned.
fn render(rows: &[TableRow], markdown: bool) -> String {
    let body: Vec<Vec<String>> = rows.iter().map(cells).collect();
    let mut out = String::new();
    if markdown {
        out.push_str(&format!("| {} |\n", HEADERS.join(" | ")));
        let rule: Vec<&str> = (0..HEADERS.len()).map(|i| if i == 0 { "---" } else { "---:" }).collect();
        out.push_str(&format!("| {} |\n", rule.join(" | ")));
        for line in &body {
            out.push_str(&format!("| {} |\n", line.join(" | ")));
        }
        return out;
    }
    let widths: Vec<usize> = (0..HEADERS.len())
        .map(|i| body.iter().map(|l| l[i].chars().count()).chain([HEADERS[i].len()]).max().unwrap_or(0))
        .collect();
    let line = |cells: &[&str]| {
        let padded: Vec<String> = cells
            .iter()
            .zip(&widths)
            .enumerate()
            .map(|(i, (c, &w))| if i == 0 { format!("{c:<w$}") } else { format!("{c:>w$}") })
            .collect();
        format!("{}\n", padded.join("  ").trim_end())
    };
    out.push_str(&line(&HEADERS));
    let rule: Vec<String> = widths.iter().map(|&w| "-".repeat(w)).collect();
    out.push_str(&line(&rule.iter().map(String::as_str).collect::<Vec<_>>()));
    for cells in &body {
        out.push_str(&line(&cells.iter().map(String::as_str).collect::<Vec<_>>()));
    }
    out
}

/// Runs the benchmark: 0 on success, 1 on a failed run or sanity check,
/// 2 on bad usage.
fn main() -> ExitCode {
    let options = match parse_options(std::env::args().skip(1)) {
        Ok(Action::Run(options)) => options,
        Ok(Action::Help) => {
            println!("{USAGE}");
            return ExitCode::SUCCESS;
        }
        Err(e) => {
            eprintln!("quality: {e}\n\n{USAGE}");
            return ExitCode::from(2);
        }
    };
    match run(&options) {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("quality: error: {e}");
            ExitCode::FAILURE
        }
    }
}

/// Runs every selected row and prints the table.
fn run(options: &Options) -> Result<(), String> {
    let data = Path::new(env!("CARGO_MANIFEST_DIR")).join("benches/data");
    let mut references = read_references(&data.join("references.csv"))?;
    references.extend(read_references(&data.join("own/references.csv"))?);
    let selected: Vec<&Reference> =
        references.iter().filter(|r| options.only.as_ref().is_none_or(|o| *o == r.instance)).collect();
    if selected.is_empty() {
        return Err(match &options.only {
            Some(o) => format!("no row of the reference files has instance {o:?}"),
            None => "the reference files have no rows".into(),
        });
    }
    let cores = std::thread::available_parallelism().map_or(1, |n| n.get());

    let mut rows = Vec::with_capacity(selected.len());
    for reference in selected {
        eprintln!("{} with {} robot(s):", reference.instance, reference.robots);
        let tsp = data.join(&reference.file);
        let nodes = read_tsp(&tsp)?;
        // weldpath first, then the peer: never both at once.
        let weldpath = run_weldpath(reference, &nodes, options)?;
        let peer = if options.peer {
            match run_peer(reference, &tsp, &nodes, options) {
                Ok(p) => Some(p),
                Err(e) => {
                    eprintln!("  note: OR-Tools peer unavailable, printing n/a: {e}");
                    None
                }
            }
        } else {
            None
        };
        rows.push(TableRow {
            instance: reference.instance.clone(),
            robots: reference.robots,
            reference: reference.value,
            weldpath,
            peer,
        });
    }

    let peer_note = if options.peer {
        format!("OR-Tools via {}", options.python.display())
    } else {
        "OR-Tools skipped".to_string()
    };
    println!(
        "weldpath quality benchmark: {cores} available core(s), time limit {} s per run, \
         seed {}, {} thread(s), {peer_note}",
        options.time_limit_s, options.seed, options.threads
    );
    print!("{}", render(&rows, options.markdown));
    Ok(())
}

//! `weldpath solve`, run as the real binary.

use serde_json::Value;
use std::process::{Command, Output};

fn weldpath(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_weldpath")).args(args).output().expect("the binary runs")
}

fn example(name: &str) -> String {
    format!("{}/examples/{name}", env!("CARGO_MANIFEST_DIR"))
}

#[test]
fn solve_prints_the_documented_summary_and_writes_out_and_history() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("result.json");
    let history = dir.path().join("history.csv");
    let o = weldpath(&[
        "solve",
        &example("trans-panel.json"),
        "--seed",
        "3",
        "--generations",
        "4",
        "--population",
        "10",
        "--threads",
        "1",
        "--out",
        out.to_str().unwrap(),
        "--history",
        history.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let v: Value = serde_json::from_slice(&o.stdout).expect("stdout is only the JSON summary");
    let keys: Vec<&str> = v.as_object().unwrap().keys().map(String::as_str).collect();
    assert_eq!(
        keys,
        [
            "objective",
            "makespan",
            "deadlocks",
            "lower_bound",
            "gap",
            "baseline",
            "improvement",
            "generations",
            "evaluations",
            "incremental_evaluations",
            "abandoned_evaluations",
            "screened_candidates",
            "restarts",
            "elapsed_s",
            "seed",
            "stop_reason",
            "plan"
        ]
    );
    assert_eq!(v["seed"], 3);
    assert_eq!(v["generations"], 4);
    assert_eq!(v["stop_reason"], "generations");
    assert_eq!(v["baseline"]["source"], "naive");
    let improvement = v["improvement"].as_f64().unwrap();
    let expected = 1.0 - v["makespan"].as_f64().unwrap() / v["baseline"]["makespan"].as_f64().unwrap();
    assert!((improvement - expected).abs() < 1e-12);

    let details: Value = serde_json::from_str(&std::fs::read_to_string(&out).unwrap()).unwrap();
    let robots = details["robots"].as_array().unwrap();
    assert_eq!(robots.len(), 10);
    for key in ["id", "completion_time", "wait_time", "welds", "travel_distance"] {
        assert!(robots[0].get(key).is_some(), "robot lacks {key}");
    }
    let csv = std::fs::read_to_string(&history).unwrap();
    let lines: Vec<&str> = csv.lines().collect();
    assert_eq!(
        lines[0],
        "generation,elapsed_s,evaluations,best_objective,best_makespan,best_deadlocks,mean_objective,worst_objective"
    );
    assert_eq!(lines.len(), 1 + 5, "generation 0 plus four");

    // The result file is accepted by `weldpath simulate` as it is, and agrees.
    let sim = weldpath(&["simulate", &example("trans-panel.json"), out.to_str().unwrap()]);
    assert!(sim.status.success(), "{}", String::from_utf8_lossy(&sim.stderr));
    let s: Value = serde_json::from_slice(&sim.stdout).unwrap();
    assert_eq!(s["objective"], v["objective"]);
}

#[test]
fn a_warm_start_becomes_the_baseline() {
    let o = weldpath(&[
        "solve",
        &example("trans-panel.json"),
        "--plan",
        &example("trans-panel.plan.json"),
        "--generations",
        "1",
        "--population",
        "4",
        "--seed",
        "1",
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let v: Value = serde_json::from_slice(&o.stdout).unwrap();
    assert_eq!(v["baseline"]["source"], "warm_start");
    assert!(v["objective"].as_f64().unwrap() <= v["baseline"]["objective"].as_f64().unwrap());
}

#[test]
fn bad_parameters_exit_2_with_a_clear_message() {
    let layout = example("trans-panel.json");
    for (args, needle) in [
        (vec!["--population", "0"], "--population"),
        (vec!["--time-limit", "-5"], "--time-limit"),
        (vec!["--strategy", "genetic"], "unknown strategy"),
        (vec!["--threads", "0"], "--threads"),
        (vec!["--generations", "0"], "--generations"),
        (vec!["--lambda", "-1"], "--lambda"),
        (vec!["--plan", "/nonexistent/plan.json"], "cannot read"),
        (vec!["--recordings-mib", "-1"], "--recordings-mib"),
        (vec!["--recordings-mib", "lots"], "--recordings-mib"),
        (vec!["--recordings-mib", "2000000"], "--recordings-mib"),
    ] {
        let mut all = vec!["solve", layout.as_str()];
        all.extend(args.iter().copied());
        let o = weldpath(&all);
        assert_eq!(o.status.code(), Some(2), "{args:?}");
        let err = String::from_utf8_lossy(&o.stderr);
        assert!(err.contains(needle), "{args:?}: {err}");
        assert!(o.stdout.is_empty(), "{args:?}");
    }
    let o = weldpath(&["solve", "/nonexistent/layout.json"]);
    assert_eq!(o.status.code(), Some(2));
}

/// The bound on recorded runs changes the speed and memory of a solve, never
/// its result.
#[test]
fn a_solve_without_recorded_runs_ends_where_one_with_them_does() {
    let layout = example("trans-panel.json");
    let run = |extra: &[&str]| {
        let mut args =
            vec!["solve", &layout, "--seed", "5", "--generations", "6", "--population", "8", "--threads", "1"];
        args.extend_from_slice(extra);
        let o = weldpath(&args);
        assert!(o.status.success(), "{extra:?}: {}", String::from_utf8_lossy(&o.stderr));
        let mut v: Value = serde_json::from_slice(&o.stdout).unwrap();
        v.as_object_mut().unwrap().remove("elapsed_s");
        v
    };
    let default = run(&[]);
    assert_eq!(run(&["--recordings-mib", "0"]), default);
    assert_eq!(run(&["--recordings-mib", "1"]), default);
}

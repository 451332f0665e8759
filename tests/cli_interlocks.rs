//! The `weldpath interlocks` command and `weldpath robustness --execution`, run as the real binary.

use serde_json::Value;
use std::process::{Command, Output};

fn weldpath(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_weldpath")).args(args).output().expect("the binary runs")
}

fn example(name: &str) -> String {
    format!("{}/examples/{name}", env!("CARGO_MANIFEST_DIR"))
}

fn stderr(o: &Output) -> String {
    String::from_utf8_lossy(&o.stderr).into_owned()
}

fn json(o: &Output) -> Value {
    assert!(o.status.success(), "{}", stderr(o));
    serde_json::from_slice(&o.stdout).expect("JSON on stdout")
}

#[test]
fn the_program_lists_the_trace_motions_as_steps_with_their_nominal_starts() {
    let dir = tempfile::tempdir().unwrap();
    let trace_path = dir.path().join("trace.json");
    let (layout, plan) = (example("trans-panel.json"), example("trans-panel.best.plan.json"));
    let o = weldpath(&["simulate", &layout, &plan, "--trace", trace_path.to_str().unwrap()]);
    assert!(o.status.success(), "{}", stderr(&o));
    let trace: Value = serde_json::from_str(&std::fs::read_to_string(&trace_path).unwrap()).unwrap();
    let program = json(&weldpath(&["interlocks", &layout, &plan]));
    assert_eq!(program["format"], "weldpath-interlocks");
    assert_eq!(program["version"], 1);
    let cell: Value = serde_json::from_str(&std::fs::read_to_string(&layout).unwrap()).unwrap();
    assert_eq!(program["layout"], cell["name"]);
    assert!(program["layout"].is_string());
    assert_eq!(program["nominal_makespan"], trace["summary"]["makespan"]);
    let robots = program["robots"].as_array().unwrap();
    assert_eq!(robots.len(), 10);
    let mut dependencies = 0;
    for robot in robots {
        let motions: Vec<&Value> =
            trace["motions"].as_array().unwrap().iter().filter(|m| m["robot"] == robot["id"]).collect();
        let steps = robot["steps"].as_array().unwrap();
        assert_eq!(steps.len(), motions.len(), "{}", robot["id"]);
        for (i, (s, m)) in steps.iter().zip(&motions).enumerate() {
            assert_eq!(s["step"], i);
            for key in ["kind", "weld", "from", "to"] {
                assert_eq!(s[key], m[key], "{} step {i} {key}", robot["id"]);
            }
            assert_eq!(s["nominal_start"], m["start"]);
            for w in s["wait_for"].as_array().unwrap() {
                assert_ne!(w["robot"], robot["id"]);
                let p = w["progress"].as_f64().unwrap();
                assert!((0.0..=1.0).contains(&p));
                dependencies += 1;
            }
        }
    }
    assert_eq!(program["dependencies"], dependencies);
    assert!(program["dependencies_before_reduction"].as_u64().unwrap() > dependencies);
}

#[test]
fn the_csv_has_one_row_per_dependency_and_out_writes_a_file() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("interlocks.csv");
    let (layout, plan) = (example("trans-panel.json"), example("trans-panel.best.plan.json"));
    let o = weldpath(&["interlocks", &layout, &plan, "--format", "csv", "--out", out.to_str().unwrap()]);
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(o.stdout.is_empty());
    let csv = std::fs::read_to_string(&out).unwrap();
    let mut lines = csv.lines();
    assert_eq!(lines.next(), Some("robot,step,kind,weld,waits_for_robot,waits_for_step,progress,nominal_wait"));
    let rows: Vec<Vec<&str>> = lines.map(|l| l.split(',').collect()).collect();
    let program = json(&weldpath(&["interlocks", &layout, &plan]));
    assert_eq!(rows.len() as u64, program["dependencies"].as_u64().unwrap());
    for row in &rows {
        assert_eq!(row.len(), 8);
        let progress: f64 = row[6].parse().unwrap();
        let wait: f64 = row[7].parse().unwrap();
        assert!((0.0..=1.0).contains(&progress) && wait >= 0.0, "{row:?}");
    }
    // The tiny cell's one interlock: R2 waits until R1 is half-way, 5 s in.
    let o = weldpath(&["interlocks", &example("tiny-wait.json"), &example("tiny-wait.plan.json"), "--format", "csv"]);
    let text = String::from_utf8(o.stdout).unwrap();
    let row: Vec<&str> = text.lines().nth(1).unwrap().split(',').collect();
    assert_eq!(&row[..6], ["R2", "0", "approach", "W2", "R1", "0"]);
    assert!((row[6].parse::<f64>().unwrap() - 0.5).abs() < 1e-8);
    assert!((row[7].parse::<f64>().unwrap() - 5.0).abs() < 1e-7);
}

#[test]
fn a_plan_that_deadlocks_exits_2_naming_the_first_deadlock() {
    let o = weldpath(&["interlocks", &example("tiny-deadlock.json"), &example("tiny-deadlock.plan.json")]);
    assert_eq!(o.status.code(), Some(2));
    let err = stderr(&o);
    assert!(err.contains("deadlocks in its nominal simulation"), "{err}");
    assert!(err.contains("t = 0 s, robot R2 blocked by R1"), "{err}");
    let o = weldpath(&[
        "robustness",
        &example("trans-panel.json"),
        &example("trans-panel.plan.json"),
        "--samples",
        "5",
        "--execution",
        "interlocked",
    ]);
    assert_eq!(o.status.code(), Some(2));
    assert!(stderr(&o).contains("deadlocks in its nominal simulation"));
    assert!(stderr(&o).contains("--execution free"));
    let o = weldpath(&["interlocks", &example("tiny-wait.json"), &example("tiny-wait.plan.json"), "--format", "xml"]);
    assert_eq!(o.status.code(), Some(2));
}

#[test]
fn robustness_measures_free_and_interlocked_execution_on_the_same_scenarios() {
    let (layout, plan) = (example("trans-panel.json"), example("trans-panel.best.plan.json"));
    let both = json(&weldpath(&["robustness", &layout, &plan, "--samples", "40", "--perturbation", "30%"]));
    let free = &both["free"];
    let locked = &both["interlocked"];
    assert_eq!(locked["deadlock_probability"], 0.0);
    assert_eq!(locked["checked_scenarios"], 40);
    assert_eq!(locked["violations"], 0);
    assert!(free["deadlock_probability"].as_f64().unwrap() > 0.0, "{free}");
    for f in [free, locked] {
        let (p50, p95) = (f["p50_makespan"].as_f64().unwrap(), f["p95_makespan"].as_f64().unwrap());
        assert!(p50 <= p95 && p50 > 0.0);
    }
    let only_free = json(&weldpath(&[
        "robustness",
        &layout,
        &plan,
        "--samples",
        "40",
        "--perturbation",
        "30%",
        "--execution",
        "free",
    ]));
    assert_eq!(only_free["free"], *free);
    assert!(only_free.get("interlocked").is_none());
    let only_locked = json(&weldpath(&[
        "robustness",
        &layout,
        &plan,
        "--samples",
        "40",
        "--perturbation",
        "30%",
        "--execution",
        "interlocked",
    ]));
    assert_eq!(only_locked["interlocked"], *locked);
    assert!(only_locked.get("free").is_none());
    // A plan with deadlocks can still be measured free-running.
    let naive = json(&weldpath(&[
        "robustness",
        &layout,
        &example("trans-panel.plan.json"),
        "--samples",
        "5",
        "--execution",
        "free",
    ]));
    assert_eq!(naive["nominal_deadlocks"], 3);
}

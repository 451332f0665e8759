//! `weldpath state`, `simulate --from`, `solve --from` and `interlocks --from`,
//! run as the real binary.

use serde_json::{Value, json};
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

fn json_of(o: &Output) -> Value {
    assert!(o.status.success(), "{}", stderr(o));
    serde_json::from_slice(&o.stdout).unwrap()
}

fn state(dir: &tempfile::TempDir, name: &str, extra: &[&str]) -> String {
    let path = dir.path().join(name).display().to_string();
    let layout = example("trans-panel.json");
    let best = example("trans-panel.best.plan.json");
    let mut args = vec!["state", &layout, &best, "--out", &path];
    args.extend_from_slice(extra);
    let o = weldpath(&args);
    assert!(o.status.success(), "{}", stderr(&o));
    path
}

#[test]
fn a_state_and_the_rest_of_the_plan_simulate_to_the_original_makespan() {
    let dir = tempfile::tempdir().unwrap();
    let s = state(&dir, "s.json", &["--at", "1500"]);
    let doc: Value = serde_json::from_str(&std::fs::read_to_string(&s).unwrap()).unwrap();
    assert_eq!(doc["t0"], 1500.0);
    assert_eq!(doc["robots"].as_array().unwrap().len(), 10);
    for key in ["id", "position", "heading", "in_progress", "pending", "available_from", "when_down"] {
        assert!(doc["robots"][0].get(key).is_some(), "{key}");
    }
    let original =
        json_of(&weldpath(&["simulate", &example("trans-panel.json"), &example("trans-panel.best.plan.json")]));
    // A full plan is accepted: its done welds are skipped.
    let from = json_of(&weldpath(&[
        "simulate",
        &example("trans-panel.json"),
        &example("trans-panel.best.plan.json"),
        "--from",
        &s,
    ]));
    assert!((from["makespan"].as_f64().unwrap() - original["makespan"].as_f64().unwrap()).abs() < 1e-9);
    assert_eq!(from["deadlocks"], 0);
    assert_eq!(from["t0"], 1500.0);
    let remaining = from["remaining_makespan"].as_f64().unwrap();
    assert!((remaining - (original["makespan"].as_f64().unwrap() - 1500.0)).abs() < 1e-9);
}

#[test]
fn re_planning_with_a_robot_down_is_never_worse_than_the_continuation() {
    let dir = tempfile::tempdir().unwrap();
    let s = state(&dir, "down.json", &["--at", "1200", "--down", "R5:1800"]);
    let doc: Value = serde_json::from_str(&std::fs::read_to_string(&s).unwrap()).unwrap();
    let r5 = doc["robots"].as_array().unwrap().iter().find(|r| r["id"] == "R5").unwrap();
    assert_eq!(r5["available_from"], 1800.0);
    let out = json_of(&weldpath(&[
        "solve",
        &example("trans-panel.json"),
        "--from",
        &s,
        "--plan",
        &example("trans-panel.best.plan.json"),
        "--generations",
        "4",
        "--population",
        "12",
        "--seed",
        "3",
        "--threads",
        "1",
    ]));
    let r = &out["replan"];
    let cont = r["continuation"]["objective"].as_f64().unwrap();
    let new = r["replanned"]["objective"].as_f64().unwrap();
    assert!(new <= cont + 1e-9, "{new} > {cont}");
    let lb = r["lower_bound"].as_f64().unwrap();
    assert!(lb > 0.0 && lb <= r["replanned"]["makespan"].as_f64().unwrap() + 1e-9);
    let diff = r["difference"].as_f64().unwrap();
    let expected = r["continuation"]["makespan"].as_f64().unwrap() - r["replanned"]["makespan"].as_f64().unwrap();
    assert!((diff - expected).abs() < 1e-9);
    assert_eq!(r["t0"], 1200.0);
    // The plan sequences only the remaining welds.
    let welds: usize =
        out["plan"]["sequences"].as_object().unwrap().values().map(|s| s.as_array().unwrap().len()).sum();
    assert_eq!(welds, 182 - doc["done"].as_array().unwrap().len());
}

#[test]
fn the_interlock_program_from_a_state_numbers_its_steps_from_zero() {
    let dir = tempfile::tempdir().unwrap();
    let s = state(&dir, "s.json", &["--at", "1500"]);
    let o =
        weldpath(&["interlocks", &example("trans-panel.json"), &example("trans-panel.best.plan.json"), "--from", &s]);
    let program = json_of(&o);
    let full =
        json_of(&weldpath(&["interlocks", &example("trans-panel.json"), &example("trans-panel.best.plan.json")]));
    let steps = |p: &Value| -> usize {
        p["robots"].as_array().unwrap().iter().map(|r| r["steps"].as_array().unwrap().len()).sum()
    };
    assert!(steps(&program) < steps(&full) && steps(&program) > 0);
    for robot in program["robots"].as_array().unwrap() {
        for (i, step) in robot["steps"].as_array().unwrap().iter().enumerate() {
            assert_eq!(step["step"], i);
            assert!(step["nominal_start"].as_f64().unwrap() >= 1500.0);
        }
    }
}

#[test]
fn every_bad_state_is_exit_2_with_its_pointer() {
    let dir = tempfile::tempdir().unwrap();
    let s = state(&dir, "s.json", &["--at", "1500"]);
    let good: Value = serde_json::from_str(&std::fs::read_to_string(&s).unwrap()).unwrap();
    let mut cases: Vec<(Value, &str)> = Vec::new();
    let mut unknown = good.clone();
    unknown["done"].as_array_mut().unwrap().push(json!("W-none"));
    cases.push((unknown, "/done/"));
    let mut twice = good.clone();
    let first = twice["done"][0].clone();
    twice["done"].as_array_mut().unwrap().push(first);
    cases.push((twice, "done twice"));
    let mut outside = good.clone();
    outside["robots"][0]["position"] = json!([15000, 7000]);
    cases.push((outside, "/robots/0/position: "));
    let mut never = good.clone();
    never["robots"][4]["available_from"] = json!("never");
    cases.push((never, "/robots/4/available_from: weld"));
    let mut typo = good.clone();
    typo["robots"][1]["when_down"] = json!("sideways");
    cases.push((typo, "/robots/1/when_down: "));
    for (i, (doc, expect)) in cases.iter().enumerate() {
        let path = dir.path().join(format!("bad{i}.json"));
        std::fs::write(&path, doc.to_string()).unwrap();
        let p = path.display().to_string();
        for cmd in [
            vec!["simulate", &example("trans-panel.json"), &example("trans-panel.best.plan.json"), "--from", &p],
            vec!["solve", &example("trans-panel.json"), "--from", &p, "--generations", "1"],
        ] {
            let cmd: Vec<&str> = cmd.iter().map(|s| s.as_ref()).collect();
            let o = weldpath(&cmd);
            assert_eq!(o.status.code(), Some(2), "{cmd:?}: {}", stderr(&o));
            assert!(stderr(&o).contains(expect), "{expect:?} not in {}", stderr(&o));
        }
    }
    // R5 down for good strands every weld only it reaches: each one is listed.
    let o = weldpath(&[
        "state",
        &example("trans-panel.json"),
        &example("trans-panel.best.plan.json"),
        "--at",
        "1200",
        "--down",
        "R5",
        "--out",
        &dir.path().join("never.json").display().to_string(),
    ]);
    assert!(o.status.success());
    let o = weldpath(&[
        "simulate",
        &example("trans-panel.json"),
        &example("trans-panel.best.plan.json"),
        "--from",
        &dir.path().join("never.json").display().to_string(),
    ]);
    assert_eq!(o.status.code(), Some(2));
    assert!(stderr(&o).lines().filter(|l| l.contains("no available robot can reach it")).count() > 1);
    // A bad flag.
    let o = weldpath(&[
        "state",
        &example("trans-panel.json"),
        &example("trans-panel.best.plan.json"),
        "--at",
        "1",
        "--down",
        "R99",
    ]);
    assert_eq!(o.status.code(), Some(2));
    assert!(stderr(&o).contains("unknown robot \"R99\""));
}

//! The `weldpath simulate` and `weldpath naive` commands, run as the real binary.

use serde_json::Value;
use std::path::PathBuf;
use std::process::{Command, Output};

fn weldpath(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_weldpath")).args(args).output().expect("the binary runs")
}

fn example(name: &str) -> String {
    format!("{}/examples/{name}", env!("CARGO_MANIFEST_DIR"))
}

fn temp_file(dir: &tempfile::TempDir, name: &str, text: &str) -> String {
    let p: PathBuf = dir.path().join(name);
    std::fs::write(&p, text).unwrap();
    p.display().to_string()
}

fn stderr(o: &Output) -> String {
    String::from_utf8_lossy(&o.stderr).into_owned()
}

#[test]
fn simulate_prints_the_summary_with_every_robot_in_layout_order() {
    let o = weldpath(&["simulate", &example("trans-panel.json"), &example("trans-panel.plan.json")]);
    assert!(o.status.success(), "{}", stderr(&o));
    let v: Value = serde_json::from_slice(&o.stdout).unwrap();
    for key in ["makespan", "deadlocks", "objective", "total_wait", "robots"] {
        assert!(v.get(key).is_some(), "missing {key}");
    }
    let robots = v["robots"].as_array().unwrap();
    assert_eq!(robots.len(), 10);
    assert_eq!(robots[0]["id"], "R1");
    let welds: u64 = robots.iter().map(|r| r["welds"].as_u64().unwrap()).sum();
    assert!(welds >= 160);
    let objective = v["objective"].as_f64().unwrap();
    let expected = v["makespan"].as_f64().unwrap() + 1000.0 * v["deadlocks"].as_f64().unwrap();
    assert_eq!(objective, expected);
}

#[test]
fn simulate_writes_a_trace_and_repeat_gives_the_same_summary() {
    let dir = tempfile::tempdir().unwrap();
    let trace = dir.path().join("trace.json");
    let once = weldpath(&["simulate", &example("trans-panel.json"), &example("trans-panel.plan.json")]);
    let o = weldpath(&[
        "simulate",
        &example("trans-panel.json"),
        &example("trans-panel.plan.json"),
        "--repeat",
        "50",
        "--trace",
        trace.to_str().unwrap(),
        "--lambda",
        "1000",
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    assert_eq!(once.stdout, o.stdout);
    let t: Value = serde_json::from_str(&std::fs::read_to_string(&trace).unwrap()).unwrap();
    let summary: Value = serde_json::from_slice(&o.stdout).unwrap();
    assert_eq!(t["summary"], summary);
    assert_eq!(t["deadlocks"].as_array().unwrap().len() as u64, summary["deadlocks"].as_u64().unwrap());
    let motions = t["motions"].as_array().unwrap();
    assert!(motions.len() > 1000);
    let m = &motions[0];
    for key in ["robot", "weld", "kind", "start", "end", "from", "to", "wait_before", "waited_for", "deadlock"] {
        assert!(m.get(key).is_some(), "motion lacks {key}");
    }
}

#[test]
fn a_solve_result_is_accepted_as_a_plan() {
    let dir = tempfile::tempdir().unwrap();
    let plan: Value =
        serde_json::from_str(&std::fs::read_to_string(example("trans-panel.plan.json")).unwrap()).unwrap();
    let wrapped = serde_json::json!({"objective": 1.0, "plan": plan});
    let p = temp_file(&dir, "result.json", &wrapped.to_string());
    let o = weldpath(&["simulate", &example("trans-panel.json"), &p]);
    assert!(o.status.success(), "{}", stderr(&o));
}

#[test]
fn invalid_input_exits_2_with_one_path_message_line_per_problem() {
    let dir = tempfile::tempdir().unwrap();
    let bad_layout = temp_file(
        &dir,
        "bad.json",
        r#"{"table": {"width": -1, "height": 5}, "defaults": {}, "interference": {"delta_along": 1, "delta_across": 1},
            "robots": [], "workpieces": [], "colour": "red"}"#,
    );
    let o = weldpath(&["simulate", &bad_layout, &example("trans-panel.plan.json")]);
    assert_eq!(o.status.code(), Some(2));
    let err = stderr(&o);
    let lines: Vec<&str> = err.lines().collect();
    // width, six defaults keys, robots empty, unknown field.
    assert_eq!(lines.len(), 9, "{err}");
    assert!(lines.iter().all(|l| l.starts_with('/') && l.contains(": ")), "{err}");
    assert!(err.contains("/table/width: "));
    assert!(err.contains("/colour: unknown field"));

    let malformed = temp_file(&dir, "malformed.json", "{\"table\": ");
    let o = weldpath(&["simulate", &malformed, &example("trans-panel.plan.json")]);
    assert_eq!(o.status.code(), Some(2));
    assert!(stderr(&o).contains("malformed JSON"));

    let o = weldpath(&["simulate", "/nonexistent/layout.json", &example("trans-panel.plan.json")]);
    assert_eq!(o.status.code(), Some(2));
    assert!(stderr(&o).contains("cannot read"));

    let bad_plan = temp_file(&dir, "plan.json", r#"{"sequences": {"R1": ["NOPE"], "R99": []}}"#);
    let o = weldpath(&["simulate", &example("trans-panel.json"), &bad_plan]);
    assert_eq!(o.status.code(), Some(2));
    let err = stderr(&o);
    assert!(err.contains("/sequences/R1/0: unknown weld"), "{err}");
    assert!(err.contains("/sequences/R99: unknown robot"), "{err}");

    let o = weldpath(&["simulate", &example("trans-panel.json"), &example("trans-panel.plan.json"), "--lambda", "-1"]);
    assert_eq!(o.status.code(), Some(2));
    let o = weldpath(&["simulate", &example("trans-panel.json"), &example("trans-panel.plan.json"), "--repeat", "0"]);
    assert_eq!(o.status.code(), Some(2));
}

#[test]
fn naive_reproduces_the_bundled_plan() {
    let o = weldpath(&["naive", &example("trans-panel.json")]);
    assert!(o.status.success(), "{}", stderr(&o));
    let got: Value = serde_json::from_slice(&o.stdout).unwrap();
    let bundled: Value =
        serde_json::from_str(&std::fs::read_to_string(example("trans-panel.plan.json")).unwrap()).unwrap();
    assert_eq!(got, bundled);
}

#[test]
fn every_trace_format_is_written() {
    let dir = tempfile::tempdir().unwrap();
    for (format, check) in
        [("json", "\"occupancy\""), ("chrome", "\"traceEvents\""), ("csv", "robot,weld,kind,start,end")]
    {
        let path = dir.path().join(format!("t.{format}"));
        let o = weldpath(&[
            "simulate",
            &example("tiny-wait.json"),
            &example("tiny-wait.plan.json"),
            "--trace",
            path.to_str().unwrap(),
            "--trace-format",
            format,
        ]);
        assert!(o.status.success(), "{}", stderr(&o));
        let text = std::fs::read_to_string(&path).unwrap();
        assert!(text.contains(check), "{format}: {text}");
    }
    let o =
        weldpath(&["simulate", &example("tiny-wait.json"), &example("tiny-wait.plan.json"), "--trace-format", "xml"]);
    assert_eq!(o.status.code(), Some(2));
}

#[test]
fn a_reader_that_closes_the_pipe_early_ends_the_output_quietly() {
    // `weldpath openapi | head -1`: the document is larger than a pipe's buffer,
    // so writing it meets a closed pipe.
    let mut child = std::process::Command::new(env!("CARGO_BIN_EXE_weldpath"))
        .arg("openapi")
        .stdout(std::process::Stdio::piped())
        .stderr(std::process::Stdio::piped())
        .spawn()
        .unwrap();
    drop(child.stdout.take());
    let out = child.wait_with_output().unwrap();
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(!stderr.contains("panicked"), "{stderr}");
    assert_eq!(out.status.code(), Some(0), "{stderr}");
}

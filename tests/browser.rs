//! The viewer in real headless Chromium. Ignored by plain `cargo test`
//! (it needs Debian's chromium and `npm ci` in tests/browser); `.ci/run`
//! installs both and runs it with `--ignored`, so CI fails when Chromium is
//! missing.
//!
//! It starts the real service on port 0, runs a small job on
//! `examples/trans-panel.json`, then runs `tests/browser/viewer.test.mjs`
//! against it: the table is drawn, the slider moves the robots, the Gantt has
//! one bar per occupancy interval, the console stays clean, screenshots and
//! frame times land in `target/browser/`.

mod app;

use app::{example_json, spawn_app};
use serde_json::json;
use std::path::PathBuf;
use std::process::Command;

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
#[ignore = "needs chromium and tests/browser/node_modules; run by .ci/run"]
async fn the_viewer_works_in_headless_chromium() {
    let root = PathBuf::from(env!("CARGO_MANIFEST_DIR"));
    let harness = root.join("tests/browser");
    assert!(
        harness.join("node_modules/playwright-core").exists(),
        "run `npm ci` in tests/browser first (.ci/run does)"
    );
    assert!(PathBuf::from("/usr/bin/chromium").exists(), "install Debian's chromium (.ci/run does)");

    let app = spawn_app().await;
    // A stored layout, so the compare page gets its figures from POST /v1/simulate/compare.
    let layout_id = app.store_layout(&example_json("trans-panel.json")).await;
    let job = app
        .submit(&json!({
            "layout_id": layout_id,
            "parameters": {"population": 16, "generations": 5, "seed": 1}
        }))
        .await;
    let id = job["id"].as_str().expect("a job id").to_string();
    let done = app.wait_finished(&id).await;
    assert_eq!(done["status"], "succeeded", "{done}");

    let screenshots = root.join("target/browser");
    std::fs::create_dir_all(&screenshots).expect("target/browser");
    // The self-contained viewer, opened through file:// by the harness.
    let standalone = screenshots.join("weldpath-viewer.html");
    let written = Command::new(env!("CARGO_BIN_EXE_weldpath"))
        .args(["viewer", "--out"])
        .arg(&standalone)
        .status()
        .expect("weldpath viewer runs");
    assert!(written.success(), "weldpath viewer --out failed");
    let (base, dir) = (app.base.clone(), harness.clone());
    let output = tokio::task::spawn_blocking(move || {
        Command::new("npm")
            .arg("test")
            .current_dir(dir)
            .env("WELDPATH_URL", base)
            .env("WELDPATH_JOB_ID", id)
            .env("SCREENSHOT_DIR", screenshots)
            .env("WELDPATH_STANDALONE", standalone)
            .output()
    })
    .await
    .expect("the harness thread")
    .expect("npm runs");
    let stdout = String::from_utf8_lossy(&output.stdout);
    let stderr = String::from_utf8_lossy(&output.stderr);
    println!("{stdout}");
    eprintln!("{stderr}");
    assert!(output.status.success(), "the browser test failed:\n{stdout}\n{stderr}");
    app.stop().await;
}

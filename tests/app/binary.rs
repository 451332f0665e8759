//! The real `weldpath` binary as a server process.

use std::io::{BufRead, BufReader};
use std::path::Path;
use std::process::{Child, Command, Stdio};
use std::sync::{Arc, Mutex};
use std::time::{Duration, Instant};

/// The binary serving on a free port; killed when dropped.
pub struct Server {
    /// The process.
    pub child: Child,
    /// `http://127.0.0.1:PORT`.
    pub base: String,
    /// Every line it logged so far.
    pub log: Arc<Mutex<Vec<String>>>,
}

/// `weldpath serve` with one worker on `db` and `args`, its output piped.
pub fn serve_command(db: &Path, args: &[&str]) -> Command {
    let mut c = Command::new(env!("CARGO_BIN_EXE_weldpath"));
    c.args(["serve", "--addr", "127.0.0.1:0", "--workers", "1", "--db"]).arg(db).args(args);
    c
}

impl Server {
    /// Starts `weldpath serve` with one worker on `db`, with extra environment variables.
    pub fn start(db: &Path, env: &[(&str, &str)]) -> Server {
        Server::spawn(serve_command(db, &[]), env)
    }

    /// Starts a prepared `weldpath serve` command (possibly behind a wrapper
    /// such as `unshare`) and waits for it to listen.
    pub fn spawn(mut command: Command, env: &[(&str, &str)]) -> Server {
        let mut child = command
            .env("RUST_LOG", "info")
            .env_remove("WELDPATH_API_TOKEN")
            .env_remove("WELDPATH_DEMO")
            .envs(env.iter().copied())
            .stdout(Stdio::null())
            .stderr(Stdio::piped())
            .spawn()
            .expect("the binary starts");
        let stderr = child.stderr.take().unwrap();
        let (tx, rx) = std::sync::mpsc::channel();
        let log = Arc::new(Mutex::new(Vec::new()));
        let lines = log.clone();
        std::thread::spawn(move || {
            for line in BufReader::new(stderr).lines().map_while(Result::ok) {
                if let Some(addr) = line.split("addr=").nth(1).filter(|_| line.contains("listening")) {
                    let _ = tx.send(addr.trim().to_string());
                }
                lines.lock().unwrap().push(line);
            }
        });
        let addr = rx.recv_timeout(Duration::from_secs(30)).expect("the server logs its address");
        Server { child, base: format!("http://{addr}"), log }
    }

    /// How many logged lines contain every one of `parts`.
    pub fn log_count(&self, parts: &[&str]) -> usize {
        self.log.lock().unwrap().iter().filter(|l| parts.iter().all(|p| l.contains(p))).count()
    }

    /// SIGKILL, and wait for the process.
    pub fn kill(&mut self) {
        self.child.kill().expect("SIGKILL");
        self.child.wait().expect("reaped");
    }

    /// SIGTERM, and wait for a successful exit.
    pub fn terminate(&mut self) {
        let status = Command::new("kill").args(["-TERM", &self.child.id().to_string()]).status().expect("kill runs");
        assert!(status.success());
        let started = Instant::now();
        loop {
            if let Some(code) = self.child.try_wait().expect("waitable") {
                assert!(code.success(), "graceful exit, got {code}");
                return;
            }
            assert!(started.elapsed() < Duration::from_secs(20), "no exit after SIGTERM");
            std::thread::sleep(Duration::from_millis(20));
        }
    }
}

impl Drop for Server {
    fn drop(&mut self) {
        let _ = self.child.kill();
        let _ = self.child.wait();
    }
}

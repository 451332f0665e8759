//! `weldpath serve`: runs the HTTP service until SIGINT or SIGTERM.

use clap::Args;
use clap::builder::TypedValueParser;
use std::time::Duration;

use super::CliError;
use super::recordings::RecordingsArgs;
use super::solve::available_cores;
use crate::db::{LeaseSettings, Location};
use crate::domain::layout::LayoutLimits;
use crate::http::Limits;
use crate::service::{Config, NodeConfig, Service};

/// Arguments of `weldpath serve`; each can also be set through the environment.
#[derive(Debug, Args)]
pub struct ServeArgs {
    /// Address to listen on.
    #[arg(long, env = "WELDPATH_ADDR", default_value = "127.0.0.1:8080")]
    pub addr: String,
    /// The job store: a SQLite database file, created on first start, or a
    /// `postgres://user:password@host:port/database` URL shared by any number of nodes.
    #[arg(long, env = "WELDPATH_DB", default_value = "weldpath.db")]
    pub db: String,
    /// This node's id, shown on the jobs it runs and in metrics (default: a fresh UUID per process).
    #[arg(long, env = "WELDPATH_NODE_ID")]
    pub node_id: Option<String>,
    /// PostgreSQL: seconds a job's lease lasts without renewal, on the database's clock.
    #[arg(long, env = "WELDPATH_LEASE_TTL", default_value_t = 30.0, value_parser = seconds)]
    pub lease_ttl: f64,
    /// PostgreSQL: seconds between renewals of this node's leases; less than --lease-ttl.
    #[arg(long, env = "WELDPATH_LEASE_RENEW", default_value_t = 5.0, value_parser = seconds)]
    pub lease_renew: f64,
    /// Worker slots: the service's total CPU parallelism (default: available cores).
    #[arg(long, env = "WELDPATH_WORKERS", value_parser = clap::value_parser!(u64).range(1..=1024))]
    pub workers: Option<u64>,
    #[command(flatten)]
    pub recordings: RecordingsArgs,
    /// Most queued jobs; further submissions get 429.
    #[arg(long, env = "WELDPATH_MAX_QUEUED", default_value_t = 1000)]
    pub max_queued: u64,
    /// Largest request body in bytes; larger ones get 413.
    #[arg(long, env = "WELDPATH_MAX_BODY_BYTES", default_value_t = 10_485_760)]
    pub max_body_bytes: usize,
    /// Most robots in a layout. Memory and time of a simulation grow with it.
    #[arg(long, env = "WELDPATH_MAX_ROBOTS", default_value_t = LayoutLimits::DEFAULT.max_robots,
        value_parser = clap::value_parser!(u64).range(1..=100_000).map(|n| n as usize))]
    pub max_robots: usize,
    /// Most welds in a layout, over all workpieces.
    #[arg(long, env = "WELDPATH_MAX_WELDS", default_value_t = LayoutLimits::DEFAULT.max_welds,
        value_parser = clap::value_parser!(u64).range(1..=1_000_000).map(|n| n as usize))]
    pub max_welds: usize,
    /// Most workpieces in a layout.
    #[arg(long, env = "WELDPATH_MAX_WORKPIECES", default_value_t = LayoutLimits::DEFAULT.max_workpieces,
        value_parser = clap::value_parser!(u64).range(1..=1_000_000).map(|n| n as usize))]
    pub max_workpieces: usize,
    /// Largest work of a job in simulations (default 10^8): population × generations, for robust
    /// monte_carlo jobs × (mc_samples + 2), for robust jobs plus archive_size × final_samples.
    #[arg(long, env = "WELDPATH_MAX_WORK", default_value_t = 100_000_000)]
    pub max_work: u64,
    /// Store examples/trans-panel.json (compiled in) and start a job on it.
    #[arg(long, env = "WELDPATH_DEMO")]
    pub demo: bool,
    /// Open a database that fails `PRAGMA quick_check` anyway, to read what is left.
    #[arg(long, env = "WELDPATH_ALLOW_CORRUPT")]
    pub allow_corrupt: bool,
}

/// A positive, finite number of seconds (at most a day).
fn seconds(text: &str) -> Result<f64, String> {
    match text.parse::<f64>() {
        Ok(s) if s > 0.0 && s <= 86_400.0 => Ok(s),
        _ => Err(format!("{text:?} is not a number of seconds between 0 (exclusive) and 86400")),
    }
}

/// Runs `weldpath serve`.
pub fn run(args: ServeArgs) -> Result<(), CliError> {
    if args.lease_renew >= args.lease_ttl {
        return Err(CliError::Invalid(vec![format!(
            "--lease-renew: {} s must be less than --lease-ttl ({} s), or leases expire between renewals",
            args.lease_renew, args.lease_ttl
        )]));
    }
    let node = NodeConfig {
        id: args.node_id.filter(|id| !id.trim().is_empty()).unwrap_or_else(|| uuid::Uuid::new_v4().to_string()),
        lease: LeaseSettings {
            ttl: Duration::from_secs_f64(args.lease_ttl),
            renew: Duration::from_secs_f64(args.lease_renew),
        },
    };
    let token = std::env::var("WELDPATH_API_TOKEN").ok().filter(|t| !t.is_empty());
    let config = Config {
        addr: args.addr,
        db: Location::parse(&args.db),
        workers: args.workers.map_or_else(available_cores, |w| w as usize),
        recordings: args.recordings.bytes(),
        limits: Limits {
            max_body_bytes: args.max_body_bytes,
            layout: LayoutLimits {
                max_robots: args.max_robots,
                max_welds: args.max_welds,
                max_workpieces: args.max_workpieces,
            },
            max_work: args.max_work,
            max_queued: args.max_queued,
        },
        token,
        demo: args.demo,
        allow_corrupt: args.allow_corrupt,
        node,
    };
    let runtime = tokio::runtime::Builder::new_multi_thread()
        .enable_all()
        .thread_name("weldpath-http")
        .build()
        .map_err(|e| CliError::Internal(format!("cannot start the async runtime: {e}")))?;
    runtime.block_on(async move {
        if config.token.is_some() {
            tracing::info!("bearer-token auth is on");
        }
        // The handlers are installed before the service binds: a SIGTERM that
        // arrives as soon as it answers is a graceful shutdown, never the
        // default action that kills the process mid-write.
        let signals = ShutdownSignals::install().map_err(|e| CliError::Internal(e.to_string()))?;
        let service = Service::start(config).await.map_err(|e| CliError::Internal(e.to_string()))?;
        let stop = service.stopper();
        tokio::spawn(async move {
            signals.received().await;
            stop.send_replace(true);
        });
        service.wait().await;
        Ok(())
    })
}

/// SIGINT and SIGTERM handlers, installed when made.
struct ShutdownSignals {
    #[cfg(unix)]
    interrupt: tokio::signal::unix::Signal,
    #[cfg(unix)]
    terminate: tokio::signal::unix::Signal,
}

impl ShutdownSignals {
    /// Installs the handlers now (from here on the signals no longer kill the process).
    fn install() -> std::io::Result<ShutdownSignals> {
        #[cfg(unix)]
        {
            use tokio::signal::unix::{SignalKind, signal};
            Ok(ShutdownSignals {
                interrupt: signal(SignalKind::interrupt())?,
                terminate: signal(SignalKind::terminate())?,
            })
        }
        #[cfg(not(unix))]
        Ok(ShutdownSignals {})
    }

    /// Resolves on SIGINT or SIGTERM.
    async fn received(self) {
        #[cfg(unix)]
        {
            let ShutdownSignals { mut interrupt, mut terminate } = self;
            tokio::select! {
                _ = interrupt.recv() => tracing::info!("SIGINT received"),
                _ = terminate.recv() => tracing::info!("SIGTERM received"),
            }
        }
        #[cfg(not(unix))]
        {
            if tokio::signal::ctrl_c().await.is_ok() {
                tracing::info!("SIGINT received");
            } else {
                std::future::pending::<()>().await;
            }
        }
    }
}

//! The assembled service: opens the job store, starts the worker pool,
//! serves the HTTP API, and shuts it all down gracefully. Used by
//! `weldpath serve` and by the integration tests.

use std::net::SocketAddr;
use std::sync::Arc;

use tokio::net::TcpListener;
use tokio::sync::watch;

use crate::db::jobs::{NewJob, Submitted};
use crate::db::layouts::NewLayout;
use crate::db::{Db, DbError, LeaseSettings, Location, OpenOptions};
use crate::domain::layout::Layout;
use crate::domain::optimizer::params::ParameterRequest;
use crate::http::live::LiveProgress;
use crate::http::metrics::RequestMetrics;
use crate::http::{AppState, Limits, new_id, router};
use crate::jobs::{JobPool, PoolError};

/// The demo layout, compiled in.
pub const DEMO_LAYOUT: &str = include_str!("../examples/trans-panel.json");

/// How the service runs.
#[derive(Debug, Clone)]
pub struct Config {
    /// Address to listen on; port 0 picks a free one.
    pub addr: String,
    /// The job store: a SQLite file (created if missing) or a PostgreSQL URL.
    pub db: Location,
    /// Worker slots (threads).
    pub workers: usize,
    /// Bytes of recorded runs each running job's bottleneck search may keep
    /// (`Engine::limit_recordings`).
    pub recordings: usize,
    /// The API's limits.
    pub limits: Limits,
    /// Bearer token; auth is off without one.
    pub token: Option<String>,
    /// Store the demo layout and start a job on it.
    pub demo: bool,
    /// Open a database that fails its integrity check anyway.
    pub allow_corrupt: bool,
    /// This node's identity and leases.
    pub node: NodeConfig,
}

/// A node's identity and lease timing.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct NodeConfig {
    /// The node id, shown on the jobs it claims and in metrics.
    pub id: String,
    /// Lease timing (PostgreSQL).
    pub lease: LeaseSettings,
}

impl Default for NodeConfig {
    /// A fresh UUID and the default leases.
    fn default() -> NodeConfig {
        NodeConfig { id: uuid::Uuid::new_v4().to_string(), lease: LeaseSettings::default() }
    }
}

/// Why the service could not start.
#[derive(Debug, thiserror::Error)]
pub enum StartError {
    /// The database could not be opened or migrated.
    #[error(transparent)]
    Db(#[from] DbError),
    /// The worker pool could not start.
    #[error(transparent)]
    Pool(#[from] PoolError),
    /// The address could not be bound.
    #[error("cannot listen on {addr}: {source}")]
    Bind {
        /// The address.
        addr: String,
        /// The cause.
        source: std::io::Error,
    },
    /// The demo could not be set up.
    #[error("cannot start the demo: {0}")]
    Demo(String),
}

/// A running service.
pub struct Service {
    /// The address it listens on.
    addr: SocketAddr,
    /// Turns true to stop it.
    stop: watch::Sender<bool>,
    /// Ends when the service has stopped.
    done: tokio::task::JoinHandle<()>,
}

impl Service {
    /// Opens the database, recovers and starts the worker pool, binds and serves.
    pub async fn start(config: Config) -> Result<Service, StartError> {
        let options =
            OpenOptions { allow_corrupt: config.allow_corrupt, node: config.node.id.clone(), lease: config.node.lease };
        let db = Db::open(&config.db, &options).await?;
        tracing::info!(node = %options.node, db = %db.location(), "job store open");
        let pool = JobPool::start(db.clone(), config.workers, config.limits.layout, config.recordings).await?;
        if config.demo {
            let id = start_demo(&db, &pool).await?;
            tracing::info!(job = %id, "demo job submitted: follow it at /v1/jobs/{id}/events");
        }
        let listener = TcpListener::bind(&config.addr)
            .await
            .map_err(|source| StartError::Bind { addr: config.addr.clone(), source })?;
        let addr = listener.local_addr().map_err(|source| StartError::Bind { addr: config.addr.clone(), source })?;
        let state = AppState {
            db: db.clone(),
            pool: pool.clone(),
            limits: Arc::new(config.limits.clone()),
            metrics: Arc::new(RequestMetrics::default()),
            live: Arc::new(LiveProgress::default()),
            token: config.token.as_deref().map(Arc::from),
        };
        let (stop, mut stopped) = watch::channel(false);
        let mut server_stop = stop.subscribe();
        let app = router(state);
        let server = tokio::spawn(async move {
            let serve = axum::serve(listener, app)
                .with_graceful_shutdown(async move {
                    let _ = server_stop.wait_for(|s| *s).await;
                })
                .await;
            if let Err(e) = serve {
                tracing::error!(error = %e, "the server failed");
            }
        });
        let done = tokio::spawn(async move {
            let _ = stopped.wait_for(|s| *s).await;
            tracing::info!("shutting down: no new connections, running jobs checkpoint and go back to the queue");
            pool.shutdown().await;
            if server.await.is_err() {
                tracing::error!("the server task failed");
            }
            db.close().await;
            tracing::info!("stopped");
        });
        tracing::info!(%addr, "listening");
        Ok(Service { addr, stop, done })
    }

    /// The address the service listens on.
    pub fn addr(&self) -> SocketAddr {
        self.addr
    }

    /// A handle that stops the service when sent `true`.
    pub fn stopper(&self) -> watch::Sender<bool> {
        self.stop.clone()
    }

    /// Stops gracefully and waits until everything is stored.
    pub async fn stop(self) {
        self.stop.send_replace(true);
        self.wait().await;
    }

    /// Waits until the service has stopped.
    pub async fn wait(self) {
        if self.done.await.is_err() {
            tracing::error!("the shutdown task failed");
        }
    }
}

/// Stores the demo layout and queues a job on it; returns the job id.
async fn start_demo(db: &Db, pool: &JobPool) -> Result<String, StartError> {
    let layout = Layout::from_json_str(DEMO_LAYOUT).map_err(|p| StartError::Demo(p.to_string()))?;
    let layout_id = new_id();
    db.insert_layout(NewLayout {
        id: &layout_id,
        name: layout.name.as_deref(),
        document: layout.document(),
        welds: layout.welds.len(),
        robots: layout.robots.len(),
    })
    .await?;
    let params = ParameterRequest { threads: Some(1), ..Default::default() }
        .resolve(uuid::Uuid::new_v4().as_u64_pair().0 >> 11, 1)
        .map_err(|e| StartError::Demo(format!("{e:?}")))?;
    let id = new_id();
    let job = NewJob {
        id: &id,
        layout_id: Some(&layout_id),
        layout: layout.document(),
        parameters: &params,
        warm_start_plan: None,
        start_state: None,
        idempotency: None,
    };
    match db.submit_job(job, u64::MAX).await? {
        Submitted::Created(_) => {
            pool.submitted();
            Ok(id)
        }
        other => Err(StartError::Demo(format!("unexpected submission outcome {other:?}"))),
    }
}

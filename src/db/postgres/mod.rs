//! The PostgreSQL backend: the job store shared by any number of nodes.
//!
//! - Claims are `SELECT … FOR UPDATE SKIP LOCKED` of the oldest queued job
//!   in one transaction; a job that does not fit is left, and nothing is
//!   claimed, so the queue stays in submission order.
//! - A claim takes a lease: `lease_owner` (this node), `lease_epoch` (+1 per
//!   claim) and `lease_expires`, timed on the database's clock. The node
//!   renews its leases; any node re-queues the jobs whose lease expired.
//! - Every write of a job is conditional on this node's `lease_owner` and
//!   `lease_epoch`: a node that lost a lease cannot write for that job.
//! - Submissions take a transaction-level advisory lock, so the idempotency
//!   check and the cluster-wide queue limit cannot race.
//! - JSON is stored as `text`, so documents round-trip byte for byte.

mod generations;
mod jobs;
#[cfg(test)]
pub(crate) use jobs::SUBMIT_LOCK;
mod layouts;
mod leases;
mod results;
mod writes;

use std::collections::{HashMap, HashSet};
use std::str::FromStr;
use std::sync::{Arc, Mutex, PoisonError};
use std::time::{Duration, Instant};

use sqlx::PgPool;
use sqlx::postgres::{PgConnectOptions, PgPoolOptions};

use super::{DbError, LeaseSettings, OpenOptions, now};

/// How long start-up waits for the server before it gives up.
const CONNECT_TIMEOUT: Duration = Duration::from_secs(5);
/// Connections per node.
const CONNECTIONS: u32 = 10;

/// The leases this node holds, by job id: the epoch of each claim.
#[derive(Debug, Default)]
struct Leases {
    /// Held leases.
    held: HashMap<String, i64>,
    /// Jobs whose writes were refused for a lost lease, reported by the next tick.
    lost: HashSet<String>,
    /// When the leases were last renewed (and expired ones re-queued).
    renewed: Option<Instant>,
}

/// The PostgreSQL job store.
#[derive(Debug, Clone)]
pub struct PgStore {
    /// The connections.
    pool: PgPool,
    /// The URL without its password.
    location: String,
    /// This node's id: the `lease_owner` of its claims.
    node: String,
    /// Lease timing.
    lease: LeaseSettings,
    /// The leases this node holds.
    leases: Arc<Mutex<Leases>>,
    /// Held by a batch of writes and by a renewal, so that a renewal never
    /// sees a job this node just finished as a lease it lost.
    writing: Arc<tokio::sync::Mutex<()>>,
}

/// The URL with the password of its user info replaced by `***`.
pub fn redact(url: &str) -> String {
    let Some((scheme, rest)) = url.split_once("://") else { return url.to_string() };
    let authority_end = rest.find(['/', '?']).unwrap_or(rest.len());
    let (authority, tail) = rest.split_at(authority_end);
    match authority.rsplit_once('@') {
        Some((user_info, host)) => {
            let user = user_info.split_once(':').map_or(user_info, |(user, _)| user);
            let hidden = if user_info.contains(':') { ":***" } else { "" };
            format!("{scheme}://{user}{hidden}@{host}{tail}")
        }
        None => url.to_string(),
    }
}

impl PgStore {
    /// Connects (failing within [`CONNECT_TIMEOUT`] when the server does not
    /// answer) and applies the migrations, which sqlx serialises across
    /// nodes with an advisory lock.
    pub async fn open(url: &str, open: &OpenOptions) -> Result<PgStore, DbError> {
        let location = redact(url);
        let fail = |cause: String| DbError::Open { location: location.clone(), cause };
        let options =
            PgConnectOptions::from_str(url).map_err(|e| fail(format!("it is not a valid PostgreSQL URL: {e}")))?;
        // A node frozen inside a transaction (a stopped process, a suspended VM) must not hold
        // its rows for longer than half a lease: the server ends such a session.
        let idle = (open.lease.ttl / 2).max(Duration::from_millis(500));
        let options = options.options([("idle_in_transaction_session_timeout", format!("{}ms", idle.as_millis()))]);
        let pool = PgPoolOptions::new()
            .max_connections(CONNECTIONS)
            .acquire_timeout(CONNECT_TIMEOUT)
            .connect_with(options)
            .await
            .map_err(|e| fail(format!("cannot connect: {e}")))?;
        sqlx::migrate!("./migrations/postgres").run(&pool).await.map_err(|e| match e {
            sqlx::migrate::MigrateError::VersionMissing(v) => fail(format!(
                "its schema is newer than this weldpath (migration {v} is unknown here); run the weldpath version that wrote it"
            )),
            other => fail(format!("migration failed: {other}")),
        })?;
        Ok(PgStore {
            pool,
            location,
            node: open.node.clone(),
            lease: open.lease,
            leases: Arc::new(Mutex::new(Leases::default())),
            writing: Arc::new(tokio::sync::Mutex::new(())),
        })
    }

    /// The URL without its password.
    pub fn location(&self) -> &str {
        &self.location
    }

    /// This node's id.
    pub fn node(&self) -> &str {
        &self.node
    }

    /// The connections.
    pub(crate) fn pool(&self) -> &PgPool {
        &self.pool
    }

    /// The lease time-to-live in seconds, as bound into SQL.
    fn ttl_s(&self) -> f64 {
        self.lease.ttl.as_secs_f64()
    }

    /// The held leases.
    fn leases(&self) -> std::sync::MutexGuard<'_, Leases> {
        self.leases.lock().unwrap_or_else(PoisonError::into_inner)
    }

    /// The readiness probe: one row written and committed.
    pub async fn probe_write(&self) -> Result<(), DbError> {
        sqlx::query("INSERT INTO probe (id, at) VALUES (1, $1) ON CONFLICT (id) DO UPDATE SET at = excluded.at")
            .bind(now())
            .execute(self.pool())
            .await?;
        Ok(())
    }

    /// Closes every connection.
    pub async fn close(&self) {
        self.pool.close().await;
    }
}

#[cfg(test)]
mod tests {
    use super::redact;

    #[test]
    fn urls_lose_their_password_only() {
        assert_eq!(redact("postgres://weld:secret@db:5432/weldpath"), "postgres://weld:***@db:5432/weldpath");
        assert_eq!(
            redact("postgres://weld@db/weldpath?sslmode=disable"),
            "postgres://weld@db/weldpath?sslmode=disable"
        );
        assert_eq!(redact("postgresql://db/weldpath"), "postgresql://db/weldpath");
        assert_eq!(redact("postgres://a:b@c@host/x"), "postgres://a:***@host/x");
    }
}

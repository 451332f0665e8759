//! The SQLite backend: one file, one node. Writes go through a single
//! writer connection, so write transactions never fight over the database
//! lock; reads use a separate pool of connections that WAL mode lets run
//! concurrently with the writer. Claims are `BEGIN IMMEDIATE` transactions;
//! a job found `running` at start-up was left by a crash of this node.

mod checkpoints;
mod generations;
mod jobs;
mod layouts;
mod results;
mod writes;

use sqlx::SqlitePool;

use super::{DbError, OpenOptions, now};
use sqlx::sqlite::{SqliteConnectOptions, SqliteJournalMode, SqlitePoolOptions, SqliteSynchronous};
use std::path::{Path, PathBuf};
use std::time::Duration;

/// How long a connection waits for a lock before failing.
const BUSY_TIMEOUT: Duration = Duration::from_secs(10);
/// Reader connections.
const READERS: u32 = 4;

/// The SQLite job store: one writer connection and a pool of readers.
#[derive(Debug, Clone)]
pub struct SqliteStore {
    /// The single connection every write goes through.
    writer: SqlitePool,
    /// Connections for reads.
    reader: SqlitePool,
    /// The database file.
    path: PathBuf,
    /// The file's identity when it was opened, to notice it being deleted or replaced.
    identity: Option<FileIdentity>,
    /// This process's node id, recorded on the jobs it claims.
    node: String,
}

/// A file's device and inode.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct FileIdentity {
    /// Device.
    dev: u64,
    /// Inode.
    ino: u64,
}

impl FileIdentity {
    /// The identity of the file at `path`, if it exists.
    fn of(path: &Path) -> Option<FileIdentity> {
        #[cfg(unix)]
        {
            use std::os::unix::fs::MetadataExt;
            std::fs::metadata(path).ok().map(|m| FileIdentity { dev: m.dev(), ino: m.ino() })
        }
        #[cfg(not(unix))]
        {
            std::fs::metadata(path).ok().map(|_| FileIdentity { dev: 0, ino: 0 })
        }
    }
}

/// Checks, before SQLite sees the path, the causes SQLite reports only as
/// "unable to open database file".
fn check_path(path: &Path) -> Result<(), String> {
    let parent = match path.parent() {
        Some(p) if !p.as_os_str().is_empty() => p.to_path_buf(),
        _ => PathBuf::from("."),
    };
    match std::fs::metadata(&parent) {
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => {
            return Err(format!("the directory {} does not exist", parent.display()));
        }
        Err(e) => return Err(format!("cannot read the directory {}: {e}", parent.display())),
        Ok(m) if !m.is_dir() => return Err(format!("{} is not a directory", parent.display())),
        Ok(_) => {}
    }
    match std::fs::metadata(path) {
        Ok(m) if m.is_dir() => return Err("it is a directory, not a file".into()),
        Ok(m) if !m.is_file() => return Err("it is not a regular file".into()),
        _ => {}
    }
    // Opening for writing tells a read-only mount or a missing permission apart.
    let exists = path.exists();
    let opened = std::fs::OpenOptions::new().read(true).write(true).create(!exists).truncate(false).open(path);
    let result = match opened {
        Ok(_) => Ok(()),
        Err(e) if e.raw_os_error() == Some(30) => Err("the file system is read-only".to_string()),
        Err(e) if e.kind() == std::io::ErrorKind::PermissionDenied => Err(format!("permission denied ({e})")),
        Err(e) => Err(e.to_string()),
    };
    if !exists && result.is_err() {
        let _ = std::fs::remove_file(path);
    }
    result
}

impl SqliteStore {
    /// Opens (creating if missing) the database file, checks its integrity
    /// with `PRAGMA quick_check` and applies migrations. Every failure names
    /// the file and the cause.
    pub async fn open(path: &Path, open: &OpenOptions) -> Result<SqliteStore, DbError> {
        let fail = |cause: String| DbError::Open { location: path.display().to_string(), cause };
        check_path(path).map_err(fail)?;
        let options = SqliteConnectOptions::new()
            .filename(path)
            .create_if_missing(true)
            .journal_mode(SqliteJournalMode::Wal)
            .synchronous(SqliteSynchronous::Normal)
            .foreign_keys(true)
            .busy_timeout(BUSY_TIMEOUT);
        let writer = SqlitePoolOptions::new()
            .max_connections(1)
            .min_connections(1)
            .acquire_timeout(Duration::from_secs(30))
            .connect_with(options.clone())
            .await
            .map_err(|e| fail(describe(&DbError::Sqlx(e))))?;
        let checked: Result<Vec<(String,)>, DbError> =
            sqlx::query_as("PRAGMA quick_check").fetch_all(&writer).await.map_err(DbError::from);
        let problem = match checked {
            Ok(rows) if rows.first().map(|(s,)| s.as_str()) == Some("ok") => None,
            Ok(rows) => Some(rows.first().map_or("no answer".to_string(), |(s,)| s.clone())),
            // SQLite may refuse to read a damaged page at all.
            Err(e) if e.is_corrupt() => Some(e.to_string()),
            Err(e) => return Err(fail(describe(&e))),
        };
        if let Some(first) = problem.as_deref() {
            if open.allow_corrupt {
                tracing::error!(path = %path.display(), problem = first, "the database fails its integrity check; opened anyway (--allow-corrupt)");
            } else {
                return Err(fail(format!(
                    "the file is corrupt (PRAGMA quick_check: {first}); restore a backup, or start with --allow-corrupt to read what is left"
                )));
            }
        }
        sqlx::migrate!("./migrations/sqlite").run(&writer).await.map_err(|e| match e {
            sqlx::migrate::MigrateError::VersionMissing(v) => fail(format!(
                "its schema is newer than this weldpath (migration {v} is unknown here); run the weldpath version that wrote it"
            )),
            other => fail(format!("migration failed: {other}")),
        })?;
        let reader = SqlitePoolOptions::new()
            .max_connections(READERS)
            .acquire_timeout(Duration::from_secs(30))
            .connect_with(options)
            .await
            .map_err(|e| fail(describe(&DbError::Sqlx(e))))?;
        Ok(SqliteStore {
            writer,
            reader,
            path: path.to_path_buf(),
            identity: FileIdentity::of(path),
            node: open.node.clone(),
        })
    }

    /// The database file.
    pub fn path(&self) -> &Path {
        &self.path
    }

    /// Whether the file at the database's path is still the one opened.
    pub fn is_same_file(&self) -> bool {
        self.identity.is_some() && FileIdentity::of(&self.path) == self.identity
    }

    /// The writer connection's pool.
    pub(crate) fn writer(&self) -> &SqlitePool {
        &self.writer
    }

    /// The readers' pool.
    pub(crate) fn reader(&self) -> &SqlitePool {
        &self.reader
    }

    /// The readiness probe: one row written and committed through the writer.
    pub async fn probe_write(&self) -> Result<(), DbError> {
        sqlx::query("INSERT INTO probe (id, at) VALUES (1, ?) ON CONFLICT (id) DO UPDATE SET at = excluded.at")
            .bind(now())
            .execute(self.writer())
            .await?;
        Ok(())
    }

    /// This node's id.
    pub fn node(&self) -> &str {
        &self.node
    }

    /// Closes every connection, flushing the WAL.
    pub async fn close(&self) {
        self.reader.close().await;
        self.writer.close().await;
    }
}

/// A database error in plain words: the causes SQLite names by code.
fn describe(e: &DbError) -> String {
    if e.is_corrupt() {
        return format!("it is not a weldpath database or it is corrupt ({e})");
    }
    e.to_string()
}

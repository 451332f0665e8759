//! The `layouts` table: stored, validated layout documents.

use serde_json::Value;
use sqlx::FromRow;

/// A stored layout without its document.
#[derive(Debug, Clone, PartialEq, FromRow)]
pub struct LayoutRecord {
    /// Insertion order, the pagination cursor.
    pub seq: i64,
    /// Opaque id.
    pub id: String,
    /// The layout's display name.
    pub name: Option<String>,
    /// Number of welds.
    pub welds: i64,
    /// Number of robots.
    pub robots: i64,
    /// When it was stored, RFC 3339.
    pub created_at: String,
}

/// A new layout to store.
#[derive(Debug, Clone)]
pub struct NewLayout<'a> {
    /// Opaque id.
    pub id: &'a str,
    /// The layout's display name.
    pub name: Option<&'a str>,
    /// The validated document.
    pub document: &'a Value,
    /// Number of welds.
    pub welds: usize,
    /// Number of robots.
    pub robots: usize,
}

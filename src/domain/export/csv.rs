//! One CSV row per executed motion, for spreadsheets.

use crate::domain::trace::MotionRecord;

/// The header line.
pub const HEADER: &str = "robot,weld,kind,start,end,from_x,from_y,to_x,to_y,wait_before,waited_for,deadlock";

/// Quotes a field when it holds a comma, a quote or a line break (RFC 4180).
pub fn field(s: &str) -> String {
    if s.contains([',', '"', '\n', '\r']) { format!("\"{}\"", s.replace('"', "\"\"")) } else { s.to_string() }
}

/// The motions as CSV: the header, then one row per motion. `waited_for`
/// lists robot ids separated by `;`; `weld` is empty for `return`.
pub fn motions_csv(motions: &[MotionRecord]) -> String {
    let mut out = String::with_capacity(64 * (motions.len() + 1));
    out.push_str(HEADER);
    out.push('\n');
    for m in motions {
        let row = [
            field(&m.robot),
            field(m.weld.as_deref().unwrap_or("")),
            m.kind.as_str().to_string(),
            m.start.to_string(),
            m.end.to_string(),
            m.from.x.to_string(),
            m.from.y.to_string(),
            m.to.x.to_string(),
            m.to.y.to_string(),
            m.wait_before.to_string(),
            field(&m.waited_for.join(";")),
            m.deadlock.to_string(),
        ];
        out.push_str(&row.join(","));
        out.push('\n');
    }
    out
}

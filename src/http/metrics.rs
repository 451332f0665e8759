//! Request latency histograms and the Prometheus text exposition.

use std::collections::BTreeMap;
use std::fmt::Write;
use std::sync::{Mutex, PoisonError};
use std::time::Instant;

use axum::extract::{MatchedPath, Request, State};
use axum::middleware::Next;
use axum::response::Response;

use super::AppState;

/// Histogram bucket bounds, s.
const BUCKETS: [f64; 12] = [0.0005, 0.001, 0.0025, 0.005, 0.01, 0.025, 0.05, 0.1, 0.25, 0.5, 1.0, 5.0];

/// One route's latency histogram.
#[derive(Debug, Clone, Default)]
struct Histogram {
    /// Counts per bucket of [`BUCKETS`] (not cumulative).
    counts: [u64; BUCKETS.len()],
    /// Requests over the last bucket.
    over: u64,
    /// Sum of latencies, s.
    sum: f64,
}

/// Request latencies by method, route and status class.
#[derive(Debug, Default)]
pub struct RequestMetrics {
    /// Histograms by (method, route, status class).
    by_route: Mutex<BTreeMap<(String, String, String), Histogram>>,
}

impl RequestMetrics {
    /// Records one request.
    pub fn record(&self, method: &str, route: &str, status: u16, seconds: f64) {
        let key = (method.to_string(), route.to_string(), format!("{}xx", status / 100));
        let mut map = self.by_route.lock().unwrap_or_else(PoisonError::into_inner);
        let h = map.entry(key).or_default();
        match BUCKETS.iter().position(|&b| seconds <= b) {
            Some(i) => h.counts[i] += 1,
            None => h.over += 1,
        }
        h.sum += seconds;
    }

    /// Writes the histograms in Prometheus text format.
    pub fn render(&self, out: &mut String) {
        let _ = writeln!(out, "# HELP weldpath_http_request_duration_seconds HTTP request latency.");
        let _ = writeln!(out, "# TYPE weldpath_http_request_duration_seconds histogram");
        let map = self.by_route.lock().unwrap_or_else(PoisonError::into_inner);
        for ((method, route, status), h) in map.iter() {
            let labels = format!("method=\"{method}\",route=\"{}\",status=\"{status}\"", route.replace('"', "'"));
            let mut cumulative = 0;
            for (bound, count) in BUCKETS.iter().zip(h.counts) {
                cumulative += count;
                let _ = writeln!(
                    out,
                    "weldpath_http_request_duration_seconds_bucket{{{labels},le=\"{bound}\"}} {cumulative}"
                );
            }
            cumulative += h.over;
            let _ = writeln!(out, "weldpath_http_request_duration_seconds_bucket{{{labels},le=\"+Inf\"}} {cumulative}");
            let _ = writeln!(out, "weldpath_http_request_duration_seconds_sum{{{labels}}} {}", h.sum);
            let _ = writeln!(out, "weldpath_http_request_duration_seconds_count{{{labels}}} {cumulative}");
        }
    }
}

/// Middleware: times every request by its matched route.
pub async fn track_latency(State(state): State<AppState>, request: Request, next: Next) -> Response {
    let started = Instant::now();
    let method = request.method().to_string();
    let route = request.extensions().get::<MatchedPath>().map_or("unmatched", |p| p.as_str()).to_string();
    let response = next.run(request).await;
    state.metrics.record(&method, &route, response.status().as_u16(), started.elapsed().as_secs_f64());
    response
}

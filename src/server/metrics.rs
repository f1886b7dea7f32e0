//! Prometheus metrics, hand-rolled: request counts and latency histograms per route and status, plus
//! the solve pool's gauges. Rendered in the text exposition format (version 0.0.4), sorted, so the
//! output is deterministic for a given history.

use super::pool::SolvePool;
use std::collections::BTreeMap;
use std::fmt::Write;
use std::sync::Mutex;
use std::time::Duration;

/// Upper bounds (seconds) of the latency histogram buckets.
pub const BUCKETS_SECS: [f64; 12] = [
    0.001, 0.0025, 0.005, 0.01, 0.025, 0.05, 0.1, 0.25, 0.5, 1.0, 5.0, 30.0,
];

#[derive(Debug, Default, Clone)]
struct Series {
    buckets: [u64; BUCKETS_SECS.len()],
    count: u64,
    sum_secs: f64,
}

/// Request statistics keyed by (method, route template, status).
#[derive(Debug, Default)]
pub struct Metrics {
    series: Mutex<BTreeMap<(String, String, u16), Series>>,
}

impl Metrics {
    /// Record one finished request.
    pub fn observe(&self, method: &str, route: &str, status: u16, latency: Duration) {
        let secs = latency.as_secs_f64();
        let mut map = self
            .series
            .lock()
            .unwrap_or_else(|poisoned| poisoned.into_inner());
        let s = map
            .entry((method.to_owned(), route.to_owned(), status))
            .or_default();
        s.count += 1;
        s.sum_secs += secs;
        for (bucket, le) in s.buckets.iter_mut().zip(BUCKETS_SECS) {
            if secs <= le {
                *bucket += 1;
            }
        }
    }

    /// The exposition text, including the pool's current gauges.
    pub fn render(&self, pool: &SolvePool) -> String {
        let map = self
            .series
            .lock()
            .unwrap_or_else(|poisoned| poisoned.into_inner())
            .clone();
        let mut out = String::new();
        out.push_str("# HELP multibody_http_requests_total HTTP requests answered, by method, route and status.\n");
        out.push_str("# TYPE multibody_http_requests_total counter\n");
        for ((method, route, status), s) in &map {
            let _ = writeln!(
                out,
                "multibody_http_requests_total{{{}}} {}",
                labels(method, route, *status),
                s.count
            );
        }
        out.push_str("# HELP multibody_http_request_duration_seconds Time to answer, by method, route and status.\n");
        out.push_str("# TYPE multibody_http_request_duration_seconds histogram\n");
        for ((method, route, status), s) in &map {
            write_histogram(&mut out, &labels(method, route, *status), s);
        }
        out.push_str("# HELP multibody_solves_in_flight Solves running now.\n");
        out.push_str("# TYPE multibody_solves_in_flight gauge\n");
        let _ = writeln!(out, "multibody_solves_in_flight {}", pool.running());
        out.push_str("# HELP multibody_solve_queue_depth Admitted solves waiting for a worker.\n");
        out.push_str("# TYPE multibody_solve_queue_depth gauge\n");
        let _ = writeln!(out, "multibody_solve_queue_depth {}", pool.waiting());
        out
    }
}

fn labels(method: &str, route: &str, status: u16) -> String {
    format!(
        "method=\"{}\",route=\"{}\",status=\"{status}\"",
        escape(method),
        escape(route)
    )
}

fn escape(value: &str) -> String {
    value
        .replace('\\', "\\\\")
        .replace('"', "\\\"")
        .replace('\n', "\\n")
}

fn write_histogram(out: &mut String, labels: &str, s: &Series) {
    let name = "multibody_http_request_duration_seconds";
    for (count, le) in s.buckets.iter().zip(BUCKETS_SECS) {
        let _ = writeln!(out, "{name}_bucket{{{labels},le=\"{le}\"}} {count}");
    }
    let _ = writeln!(out, "{name}_bucket{{{labels},le=\"+Inf\"}} {}", s.count);
    let _ = writeln!(out, "{name}_sum{{{labels}}} {}", s.sum_secs);
    let _ = writeln!(out, "{name}_count{{{labels}}} {}", s.count);
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn histogram_buckets_are_cumulative_and_counts_add_up() {
        let m = Metrics::default();
        m.observe("POST", "/v1/two-view", 200, Duration::from_millis(3));
        m.observe("POST", "/v1/two-view", 200, Duration::from_millis(40));
        let text = m.render(&SolvePool::new(1, 0, 1));
        assert!(text.contains("multibody_http_requests_total{method=\"POST\",route=\"/v1/two-view\",status=\"200\"} 2\n"));
        let bucket = |le: &str| {
            format!("_bucket{{method=\"POST\",route=\"/v1/two-view\",status=\"200\",le=\"{le}\"}} ")
        };
        assert!(text.contains(&format!("{}0\n", bucket("0.0025"))));
        assert!(text.contains(&format!("{}1\n", bucket("0.005"))));
        assert!(text.contains(&format!("{}2\n", bucket("0.05"))));
        assert!(text.contains(&format!("{}2\n", bucket("+Inf"))));
        assert!(text.contains("multibody_solves_in_flight 0\n"));
    }

    #[test]
    fn label_values_are_escaped() {
        assert_eq!(escape("a\"b\\c\nd"), "a\\\"b\\\\c\\nd");
    }
}

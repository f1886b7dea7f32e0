//! Shared state of the running service.

use super::bodies::BodyBytes;
use super::config::Config;
use super::metrics::Metrics;
use super::pool::SolvePool;
use crate::api::Limits;
use std::sync::Arc;
use std::time::Duration;

/// What every handler can see; cheap to clone.
#[derive(Debug, Clone)]
pub struct AppState(Arc<Inner>);

#[derive(Debug)]
struct Inner {
    limits: Limits,
    deadline: Duration,
    pool: SolvePool,
    bodies: Arc<BodyBytes>,
    metrics: Metrics,
}

impl AppState {
    /// The state for a configuration.
    pub fn new(config: &Config) -> Self {
        Self(Arc::new(Inner {
            limits: config.limits(),
            deadline: config.deadline(),
            pool: SolvePool::new(
                config.worker_count(),
                config.queue,
                config.threads_per_solve,
            ),
            bodies: BodyBytes::new(config.max_held_body_bytes()),
            metrics: Metrics::default(),
        }))
    }

    /// Validation limits.
    pub fn limits(&self) -> &Limits {
        &self.0.limits
    }

    /// Compute budget of one request.
    pub fn deadline(&self) -> Duration {
        self.0.deadline
    }

    /// The solve pool.
    pub fn pool(&self) -> &SolvePool {
        &self.0.pool
    }

    /// The bytes of bodies held by admitted solves.
    pub fn bodies(&self) -> &Arc<BodyBytes> {
        &self.0.bodies
    }

    /// Request metrics.
    pub fn metrics(&self) -> &Metrics {
        &self.0.metrics
    }
}

//! A cooperative compute deadline: solvers call [`Deadline::check`] inside their iterations.

use std::time::{Duration, Instant};

/// The instant by which a solve must finish, if any.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct Deadline(Option<Instant>);

/// The deadline passed before the solve finished.
#[derive(Debug, Clone, Copy, PartialEq, Eq, thiserror::Error)]
#[error("the compute deadline passed before the solve finished")]
pub struct DeadlineExceeded;

impl Deadline {
    /// No deadline: [`Deadline::check`] always succeeds.
    pub fn none() -> Self {
        Self(None)
    }

    /// A deadline `budget` from now.
    pub fn after(budget: Duration) -> Self {
        Self(Instant::now().checked_add(budget))
    }

    /// Err once the deadline has passed.
    pub fn check(&self) -> Result<(), DeadlineExceeded> {
        match self.0 {
            Some(at) if Instant::now() >= at => Err(DeadlineExceeded),
            _ => Ok(()),
        }
    }
}

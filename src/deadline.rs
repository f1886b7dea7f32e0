//! A cooperative compute deadline: solvers call [`Deadline::check`] inside their iterations.

use std::time::{Duration, Instant};

/// The instant by which a solve must finish, if any.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct Deadline(Option<Instant>);

/// Least slack a solve past its deadline is allowed before it must have stopped.
pub const MIN_SLACK: Duration = Duration::from_millis(200);

/// How long after its deadline a solve of compute budget `budget` may take to stop and be answered:
/// a tenth of the budget, at least [`MIN_SLACK`].
pub fn slack(budget: Duration) -> Duration {
    (budget / 10).max(MIN_SLACK)
}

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

    /// The instant, if any.
    pub fn instant(&self) -> Option<Instant> {
        self.0
    }

    /// Err once the deadline has passed.
    pub fn check(&self) -> Result<(), DeadlineExceeded> {
        match self.0 {
            Some(at) if Instant::now() >= at => Err(DeadlineExceeded),
            _ => Ok(()),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn slack_is_a_tenth_of_the_budget_but_at_least_200_ms() {
        assert_eq!(slack(Duration::from_secs(30)), Duration::from_secs(3));
        assert_eq!(slack(Duration::from_secs(1)), MIN_SLACK);
        assert!(Deadline::none().instant().is_none());
        assert!(Deadline::after(Duration::ZERO).check().is_err());
    }
}

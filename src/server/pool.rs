//! The bounded solve queue: at most `workers` solves run at once on tokio's blocking pool, at most
//! `queue` more wait for a worker, and any request beyond that is refused at once (503 `overloaded`).

use std::sync::atomic::{AtomicUsize, Ordering};
use std::sync::Arc;
use tokio::sync::Semaphore;

/// Admission control and concurrency limit for CPU-bound solves.
#[derive(Debug)]
pub struct SolvePool {
    workers: Arc<Semaphore>,
    capacity: usize,
    admitted: Arc<AtomicUsize>,
    running: Arc<AtomicUsize>,
}

/// A place in the pool (waiting or running), released when dropped.
#[derive(Debug)]
pub struct Admission {
    admitted: Arc<AtomicUsize>,
}

impl Drop for Admission {
    fn drop(&mut self) {
        self.admitted.fetch_sub(1, Ordering::AcqRel);
    }
}

struct Running(Arc<AtomicUsize>);

impl Drop for Running {
    fn drop(&mut self) {
        self.0.fetch_sub(1, Ordering::AcqRel);
    }
}

/// Why a job did not produce its value.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum PoolError {
    /// The job panicked or the pool was shut down (a bug).
    Failed,
}

impl SolvePool {
    /// A pool running `workers` (at least 1) jobs at once with `queue` more waiting.
    pub fn new(workers: usize, queue: usize) -> Self {
        let workers = workers.max(1);
        Self {
            workers: Arc::new(Semaphore::new(workers)),
            capacity: workers.saturating_add(queue),
            admitted: Arc::new(AtomicUsize::new(0)),
            running: Arc::new(AtomicUsize::new(0)),
        }
    }

    /// Take a place if one is free (None: the pool is full).
    pub fn try_admit(&self) -> Option<Admission> {
        self.admitted
            .fetch_update(Ordering::AcqRel, Ordering::Acquire, |n| (n < self.capacity).then_some(n + 1))
            .ok()
            .map(|_| Admission { admitted: Arc::clone(&self.admitted) })
    }

    /// True when [`SolvePool::try_admit`] would currently succeed.
    pub fn has_room(&self) -> bool {
        self.admitted.load(Ordering::Acquire) < self.capacity
    }

    /// Solves running now.
    pub fn running(&self) -> usize {
        self.running.load(Ordering::Acquire)
    }

    /// Admitted solves waiting for a worker.
    pub fn waiting(&self) -> usize {
        self.admitted.load(Ordering::Acquire).saturating_sub(self.running())
    }

    /// Wait for a worker, then run `job` on the blocking pool. The admission (and the worker) are held
    /// until the job returns, even if the caller stops waiting, so the limits stay true.
    pub async fn run<R, F>(&self, admission: Admission, job: F) -> Result<R, PoolError>
    where
        F: FnOnce() -> R + Send + 'static,
        R: Send + 'static,
    {
        let permit = Arc::clone(&self.workers).acquire_owned().await.map_err(|_| PoolError::Failed)?;
        let running = Arc::clone(&self.running);
        running.fetch_add(1, Ordering::AcqRel);
        let guard = Running(running);
        tokio::task::spawn_blocking(move || {
            let _held = (admission, permit, guard);
            job()
        })
        .await
        .map_err(|_| PoolError::Failed)
    }
}

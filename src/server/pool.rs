//! The bounded solve queue: `workers` dedicated threads run the solves, at most `queue` more wait for
//! one, and any request beyond that is refused at once (503 `overloaded`). A worker that finishes a
//! solve takes the next waiting one itself; handing each solve to tokio's blocking pool instead (a
//! semaphore permit, then `spawn_blocking`) left the cores idle about a fifth of the time under load,
//! while the next solve waited for an async task to be woken and polled. Each worker has its own
//! thread pool of `threads_per_solve` threads, on which its solve's independent pieces run
//! (`--threads-per-solve`); the answers are the same whatever that number.

use std::panic::{catch_unwind, AssertUnwindSafe};
use std::sync::atomic::{AtomicUsize, Ordering};
use std::sync::{mpsc, Arc, Mutex};
use tokio::sync::oneshot;

/// A solve waiting for a worker, with what it sends back.
type Job = Box<dyn FnOnce() + Send>;

/// Admission control and concurrency limit for CPU-bound solves.
#[derive(Debug)]
pub struct SolvePool {
    /// Jobs for the workers; dropping the pool closes it, and each worker exits after its job.
    jobs: mpsc::Sender<Job>,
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
    /// A pool running `workers` (at least 1) jobs at once with `queue` more waiting, each job on a
    /// thread pool of its worker's own with `threads_per_solve` (at least 1) threads. Panics only if
    /// the operating system refuses to start a thread (at server start, not per request).
    pub fn new(workers: usize, queue: usize, threads_per_solve: usize) -> Self {
        let workers = workers.max(1);
        let (jobs, waiting) = mpsc::channel::<Job>();
        let waiting = Arc::new(Mutex::new(waiting));
        for i in 0..workers {
            let waiting = Arc::clone(&waiting);
            let threads = rayon::ThreadPoolBuilder::new()
                .num_threads(threads_per_solve.max(1))
                .thread_name(move |t| format!("solve-{i}-{t}"))
                .build()
                .expect("start the threads of a solve worker");
            std::thread::Builder::new()
                .name(format!("solve-{i}"))
                .spawn(move || work(&waiting, &threads))
                .expect("start a solve worker thread");
        }
        Self {
            jobs,
            capacity: workers.saturating_add(queue),
            admitted: Arc::new(AtomicUsize::new(0)),
            running: Arc::new(AtomicUsize::new(0)),
        }
    }

    /// Take a place if one is free (None: the pool is full).
    pub fn try_admit(&self) -> Option<Admission> {
        self.admitted
            .fetch_update(Ordering::AcqRel, Ordering::Acquire, |n| {
                (n < self.capacity).then_some(n + 1)
            })
            .ok()
            .map(|_| Admission {
                admitted: Arc::clone(&self.admitted),
            })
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
        self.admitted
            .load(Ordering::Acquire)
            .saturating_sub(self.running())
    }

    /// Queue `job` for a worker and wait for its value. The admission is held until the job returns,
    /// even if the caller stops waiting, so the limits stay true.
    pub async fn run<R, F>(&self, admission: Admission, job: F) -> Result<R, PoolError>
    where
        F: FnOnce() -> R + Send + 'static,
        R: Send + 'static,
    {
        let (done, result) = oneshot::channel();
        let running = Arc::clone(&self.running);
        let task: Job = Box::new(move || {
            running.fetch_add(1, Ordering::AcqRel);
            let held = (admission, Running(running));
            // A panicking solve is reported as Failed; the worker lives on.
            let outcome = catch_unwind(AssertUnwindSafe(job));
            // Release the place before answering, so that a caller who has its value sees the pool
            // as it will be. The caller may be gone.
            drop(held);
            let _ = done.send(outcome);
        });
        self.jobs.send(task).map_err(|_| PoolError::Failed)?;
        match result.await {
            Ok(Ok(value)) => Ok(value),
            _ => Err(PoolError::Failed),
        }
    }
}

/// A worker: run queued jobs one after another, each on `threads`, until the pool is dropped.
fn work(waiting: &Mutex<mpsc::Receiver<Job>>, threads: &rayon::ThreadPool) {
    loop {
        // The lock is held only while taking a job; a poisoned lock cannot happen (jobs never run
        // under it), but is handled as a closed queue.
        let job = match waiting.lock() {
            Ok(receiver) => receiver.recv(),
            Err(_) => return,
        };
        match job {
            Ok(job) => threads.install(job),
            Err(_) => return,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[tokio::test]
    async fn one_worker_runs_every_admitted_job_and_refuses_beyond_the_queue() {
        let pool = SolvePool::new(1, 2, 1);
        let places: Vec<Admission> = (0..3).map(|_| pool.try_admit().expect("a place")).collect();
        assert!(
            pool.try_admit().is_none() && !pool.has_room(),
            "1 worker + 2 waiting is full"
        );
        let order = Arc::new(Mutex::new(Vec::new()));
        let job = |i: usize| {
            let order = Arc::clone(&order);
            move || {
                order.lock().expect("lock").push(i);
                i * 10
            }
        };
        let mut places = places.into_iter();
        let mut place = || places.next().expect("a place");
        // Polled together: all three are queued at once and the one worker runs them in turn.
        let values = tokio::join!(
            pool.run(place(), job(0)),
            pool.run(place(), job(1)),
            pool.run(place(), job(2))
        );
        assert_eq!(values, (Ok(0), Ok(10), Ok(20)));
        assert_eq!(order.lock().expect("lock").len(), 3);
        assert!(pool.has_room() && pool.running() == 0 && pool.waiting() == 0);
        let place = pool.try_admit().expect("room again");
        assert_eq!(
            pool.run(place, || -> usize { panic!("a bug") }).await,
            Err(PoolError::Failed)
        );
        let place = pool.try_admit().expect("the panic released its place");
        assert_eq!(
            pool.run(place, || 7).await,
            Ok(7),
            "the worker survived the panic"
        );
    }
}

//! The thread pool that one solve's independent pieces run on (frame pairs, hypotheses, per-point
//! and per-motion work): rayon's current pool, which is the global one (one thread per core, or the
//! CLI's `--threads`) unless the caller runs the solve inside a pool of its own, as the service's
//! workers do (`--threads-per-solve`). Every piece computes exactly what it computes alone and is
//! collected in item order, and no sum depends on how the work was split, so answers are bit for bit
//! the same whatever the number of threads.

use rayon::prelude::*;

/// `f` of every item, on the current thread pool, in item order; the first error in item order
/// (as a sequential loop would return it, the later items having run too).
pub fn try_map<T, R, E, F>(items: &[T], f: F) -> Result<Vec<R>, E>
where
    T: Sync,
    R: Send,
    E: Send,
    F: Fn(&T) -> Result<R, E> + Sync + Send,
{
    map(items, f).into_iter().collect()
}

/// `f` of every item, on the current thread pool, in item order.
pub fn map<T, R, F>(items: &[T], f: F) -> Vec<R>
where
    T: Sync,
    R: Send,
    F: Fn(&T) -> R + Sync + Send,
{
    items.par_iter().map(f).collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn results_and_the_first_error_come_in_item_order() {
        let items: Vec<u32> = (0..1000).collect();
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(4)
            .build()
            .expect("a pool");
        let squares = pool.install(|| try_map(&items, |&i| Ok::<_, u32>(i * i)));
        assert_eq!(squares, Ok(items.iter().map(|i| i * i).collect()));
        let first =
            pool.install(|| try_map(&items, |&i| if i % 300 == 299 { Err(i) } else { Ok(i) }));
        assert_eq!(first, Err(299));
    }
}

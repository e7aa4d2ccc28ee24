//! Reductions over particle indices that give the same result on any number of threads.
//!
//! The per-step checks around a right-hand side (the neighbour list's rebuild test, the
//! stable-step estimate, the state checks of `after_step`) are each a few passes over the
//! particles. Run serially they are what the second core waits for: on the SPH Taylor–Green
//! vortex at 100² (leapfrog, 2 threads) the main thread alone spent about a fifth of the wall
//! time of a run in them (`perf`, session 12). [`reduce_ranges`] runs such a pass in
//! parallel chunks; its `merge` must be exact and order-free (max, min, or, first error), so
//! that the cut into chunks, and hence the thread count, cannot change the result.

use std::ops::Range;

use rayon::prelude::*;

/// Items per sequential task for a pass of a few operations per particle: large enough to
/// amortise rayon's scheduling, small enough to balance two cores.
pub const ITEMS_PER_TASK: usize = 256;

/// A pass runs in parallel from this many tasks on, serially below: rayon's dispatch
/// (microseconds) would cost more than it saves on the small 1D problems.
pub const PARALLEL_MIN_TASKS: usize = 16;

/// `map` over consecutive ranges of `per_task` items covering `0..n`, combined by `merge`,
/// in parallel from [`PARALLEL_MIN_TASKS`] ranges on; below, `map(0..n)`. `merge` must be
/// exactly associative and commutative on the values `map` gives (module documentation),
/// e.g. `f64::max` on non-NaN numbers (a NaN can be carried as its own flag).
pub fn reduce_ranges<T, Map, Merge>(
    n: usize,
    per_task: usize,
    identity: T,
    map: Map,
    merge: Merge,
) -> T
where
    T: Send + Sync + Clone,
    Map: Fn(Range<usize>) -> T + Sync,
    Merge: Fn(T, T) -> T + Sync + Send,
{
    let per_task = per_task.max(1);
    let tasks = n.div_ceil(per_task);
    if tasks < PARALLEL_MIN_TASKS {
        return merge(identity, map(0..n));
    }
    (0..tasks)
        .into_par_iter()
        .map(|task| map(task * per_task..((task + 1) * per_task).min(n)))
        .reduce(|| identity.clone(), merge)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The largest value and its first index, against the serial scan, on one and two
    /// threads and on both sides of the parallel threshold.
    #[test]
    fn a_first_maximum_does_not_depend_on_the_thread_count() {
        for n in [10, (PARALLEL_MIN_TASKS + 3) * ITEMS_PER_TASK + 7] {
            // Repeated maxima, so that the first index matters.
            let values: Vec<f64> = (0..n).map(|i| ((i * 7919) % 1013) as f64).collect();
            let serial =
                values
                    .iter()
                    .enumerate()
                    .fold((f64::NEG_INFINITY, usize::MAX), |best, (i, &v)| {
                        if v > best.0 {
                            (v, i)
                        } else {
                            best
                        }
                    });
            let first_max = |a: (f64, usize), b: (f64, usize)| {
                if b.0 > a.0 || (b.0 == a.0 && b.1 < a.1) {
                    b
                } else {
                    a
                }
            };
            for threads in [1, 2] {
                let pool = rayon::ThreadPoolBuilder::new()
                    .num_threads(threads)
                    .build()
                    .unwrap();
                let found = pool.install(|| {
                    reduce_ranges(
                        n,
                        ITEMS_PER_TASK,
                        (f64::NEG_INFINITY, usize::MAX),
                        |range| {
                            range.fold((f64::NEG_INFINITY, usize::MAX), |best, i| {
                                first_max(best, (values[i], i))
                            })
                        },
                        first_max,
                    )
                });
                assert_eq!(found, serial, "n = {n}, {threads} thread(s)");
            }
        }
    }
}

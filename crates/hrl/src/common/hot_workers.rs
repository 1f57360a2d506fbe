//! Keeping the thread pool's other threads awake through a stretch of short parallel sections.
//!
//! A round of training is thousands of parallel sections of tens to hundreds of microseconds:
//! the shards of each PPO minibatch ([`crate::ppo::SHARDS`]), the two networks' Adam steps, the
//! actor and critic of each slice's policy call, the two halves of the environments' steps.
//! Between two of them the main thread works alone for a few microseconds, and an idle rayon
//! worker falls asleep within that gap; waking it again costs about as much as the section, so
//! the second half of a section often ran on the main thread after the first.
//! [`with_hot_workers`] parks every other thread of the pool in a loop that keeps looking for
//! work (rayon's `yield_now`) until the stretch is over: each `join` inside it finds a worker
//! already awake. Which thread runs a section never changes a result.

use std::sync::atomic::{AtomicBool, Ordering};

/// Runs `work` on the current thread while every other thread of the current rayon pool spins,
/// taking any parallel work `work` offers, until `work` returns. On a pool of one thread it just
/// runs `work`.
pub fn with_hot_workers<R: Send>(work: impl FnOnce() -> R + Send) -> R {
    let others = rayon::current_num_threads().saturating_sub(1);
    if others == 0 || rayon::current_thread_index().is_none() {
        return work();
    }
    let done = AtomicBool::new(false);
    rayon::scope(|scope| {
        for _ in 0..others {
            scope.spawn(|_| spin_until(&done));
        }
        // Set when `work` returns or unwinds: the scope waits for the spinners to stop.
        let _release = Release(&done);
        work()
    })
}

/// Sets its flag when dropped.
struct Release<'a>(&'a AtomicBool);

impl Drop for Release<'_> {
    fn drop(&mut self) {
        self.0.store(true, Ordering::Release);
    }
}

/// Takes parallel work whenever there is some, until `done` is set. When there is none it
/// offers its core to the system (`sched_yield`), which costs a microsecond on an idle machine
/// and lets another process's threads run on a busy one (two runs side by side on two cores).
fn spin_until(done: &AtomicBool) {
    while !done.load(Ordering::Acquire) {
        if rayon::yield_now() != Some(rayon::Yield::Executed) {
            std::thread::yield_now();
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_work_runs_once_and_its_joins_complete_on_any_pool() {
        for threads in [1, 2, 4] {
            let pool = rayon::ThreadPoolBuilder::new()
                .num_threads(threads)
                .build()
                .unwrap();
            let sums = pool.install(|| {
                with_hot_workers(|| {
                    (0..200)
                        .map(|i| {
                            let (a, b) = rayon::join(|| i * 2, || i + 1);
                            a + b
                        })
                        .sum::<i64>()
                })
            });
            assert_eq!(sums, (0..200).map(|i| 3 * i + 1).sum::<i64>());
        }
    }

    #[test]
    fn a_panic_in_the_work_reaches_the_caller_and_stops_the_spinners() {
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(2)
            .build()
            .unwrap();
        let caught = pool.install(|| {
            std::panic::catch_unwind(|| with_hot_workers(|| panic!("inside the work")))
        });
        assert!(caught.is_err());
        assert_eq!(pool.install(|| with_hot_workers(|| 7)), 7);
    }

    #[test]
    fn outside_a_pool_the_work_runs_on_the_calling_thread() {
        let here = std::thread::current().id();
        assert_eq!(with_hot_workers(|| std::thread::current().id()), here);
    }
}

//! Many runs on threads. Each run is independent and its row depends only on its index, so
//! the threads just take the next index from a shared counter (the slow runs do not hold the
//! others up) and the rows are sorted by run at the end.

use std::sync::atomic::{AtomicUsize, Ordering};

use super::flight::Prepared;
use super::row::Row;

/// Flies `runs` (run indices) on `threads` threads (at least 1) and returns the rows sorted by
/// run. `on_done` is called from the worker threads after each run (a progress bar).
pub fn fly_runs(
    prepared: &Prepared,
    runs: &[u64],
    threads: usize,
    on_done: &(dyn Fn(&Row) + Sync),
) -> Vec<Row> {
    let next = AtomicUsize::new(0);
    let threads = threads.clamp(1, runs.len().max(1));
    let mut rows: Vec<Row> = std::thread::scope(|scope| {
        let workers: Vec<_> = (0..threads)
            .map(|_| {
                scope.spawn(|| {
                    let mut mine = Vec::new();
                    loop {
                        let k = next.fetch_add(1, Ordering::Relaxed);
                        let Some(&run) = runs.get(k) else {
                            break;
                        };
                        let row = prepared.fly(run);
                        on_done(&row);
                        mine.push(row);
                    }
                    mine
                })
            })
            .collect();
        workers
            .into_iter()
            .flat_map(|w| w.join().expect("a sweep worker panicked outside a run"))
            .collect()
    });
    rows.sort_by_key(|r| r.run);
    rows
}

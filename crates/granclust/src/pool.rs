//! A fixed number of worker threads taking items from one queue in order: what sweeps and the
//! trade-off study run their independent runs on. (An ordered queue rather than rayon's work
//! stealing: the sweep puts its longest runs first so the workers finish together, and stops
//! taking new runs when a signal arrives.)

use std::sync::Mutex;
use std::sync::atomic::{AtomicUsize, Ordering};

/// This machine's cores: the default number of runs at once, and of LAMMPS ranks a plan may use.
pub fn cores() -> usize {
    std::thread::available_parallelism().map_or(1, |n| n.get())
}

/// Runs `f` over `items` on `jobs` threads, each taking the next item in order; the results
/// come back in the order of `items`.
pub fn pool<T: Send, R: Send>(jobs: usize, items: Vec<T>, f: impl Fn(T) -> R + Sync) -> Vec<R> {
    let n = items.len();
    let slots: Vec<Mutex<Option<T>>> = items.into_iter().map(|t| Mutex::new(Some(t))).collect();
    let out: Vec<Mutex<Option<R>>> = (0..n).map(|_| Mutex::new(None)).collect();
    let next = AtomicUsize::new(0);
    std::thread::scope(|s| {
        for _ in 0..jobs.clamp(1, n.max(1)) {
            s.spawn(|| {
                loop {
                    let k = next.fetch_add(1, Ordering::SeqCst);
                    if k >= n {
                        break;
                    }
                    let item = slots[k].lock().expect("no panics hold this lock").take().expect("taken once");
                    let r = f(item);
                    *out[k].lock().expect("no panics hold this lock") = Some(r);
                }
            });
        }
    });
    out.into_iter().map(|m| m.into_inner().expect("no panics hold this lock").expect("every item ran")).collect()
}

#[cfg(test)]
mod tests {
    use super::pool;

    #[test]
    fn results_keep_the_order_of_the_items() {
        let squares = pool(3, (0..100u64).collect(), |x| {
            std::thread::sleep(std::time::Duration::from_micros((100 - x) * 10));
            x * x
        });
        assert_eq!(squares, (0..100u64).map(|x| x * x).collect::<Vec<_>>());
        assert!(pool(4, Vec::<u8>::new(), |x| x).is_empty());
    }
}

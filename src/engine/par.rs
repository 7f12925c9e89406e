//! Grain sizes of the parallel loops, and the sections the step's two big loops share.
//!
//! Every parallel loop of a step either works on fixed chunks whose results are combined in a
//! fixed order, or on bodies independently: the bits never depend on how the work is split. The
//! split only decides how much each task does, and a task much shorter than the time it takes
//! to wake another thread (tens of microseconds on a busy virtual machine) costs more than it
//! saves. The pair loop and the gather go further: each thread starts on its own section of
//! the bodies ([`for_each_in_sections`]), so that the data it touches stay in its core.

/// Smallest number of bodies per task in the cheap per-body loops (the Verlet list's
/// displacement check): a few microseconds of work.
pub const MIN_BODIES_PER_TASK: usize = 4096;

use std::sync::atomic::{AtomicUsize, Ordering};

/// Run `work(k)` once for every item `k` in `0..bounds[last]`, on the pool's threads, thread
/// `t` starting on its own section `bounds[t]..bounds[t + 1]` and then helping with the others
/// (items are claimed one at a time from each section's counter). With the same sections from
/// step to step, each thread keeps working on the same items, whose data then stay in its core's
/// cache, while a thread the machine holds back is still helped. What `work` computes must not
/// depend on which thread runs it (the items write only their own outputs).
pub fn for_each_in_sections(bounds: &[usize], work: impl Fn(usize) + Sync) {
    let sections = bounds.len().saturating_sub(1);
    if sections <= 1 {
        for k in bounds.first().copied().unwrap_or(0)..bounds.last().copied().unwrap_or(0) {
            work(k);
        }
        return;
    }
    let next: Vec<AtomicUsize> = bounds[..sections]
        .iter()
        .map(|&b| AtomicUsize::new(b))
        .collect();
    let worker = |me: usize| {
        for d in 0..sections {
            let s = (me + d) % sections;
            loop {
                let k = next[s].fetch_add(1, Ordering::Relaxed);
                if k >= bounds[s + 1] {
                    break;
                }
                work(k);
            }
        }
    };
    if sections == 2 {
        // The calling thread takes the first section; another takes the second as soon as it
        // steals it (or the caller does, once its own is done).
        rayon::join(|| worker(0), || worker(1));
    } else {
        use rayon::prelude::*;
        (0..sections).into_par_iter().for_each(worker);
    }
}

/// [`for_each_in_sections`] over owned items: `work(k, item)` gets item `k` of `items` (one per
/// index of `0..bounds[last]`, typically a disjoint `&mut` chunk of some storage) by value, and
/// the results come back in item order.
pub fn map_in_sections<T: Send, R: Send>(
    bounds: &[usize],
    items: Vec<T>,
    work: impl Fn(usize, T) -> R + Sync,
) -> Vec<R> {
    use std::sync::Mutex;
    assert_eq!(
        items.len(),
        bounds.last().copied().unwrap_or(0),
        "one item per index"
    );
    let slots: Vec<Mutex<(Option<T>, Option<R>)>> = items
        .into_iter()
        .map(|t| Mutex::new((Some(t), None)))
        .collect();
    for_each_in_sections(bounds, |k| {
        let item = slots[k].lock().expect("slot").0.take();
        let r = work(k, item.expect("each item runs once"));
        slots[k].lock().expect("slot").1 = Some(r);
    });
    slots
        .into_iter()
        .map(|s| s.into_inner().expect("slot").1.expect("every item ran"))
        .collect()
}

/// Section bounds for `n` items over the pool's threads, each section ending on a multiple of
/// `align` (or at `n`).
pub fn sections(n: usize, align: usize) -> Vec<usize> {
    let t = rayon::current_num_threads().max(1);
    let mut b: Vec<usize> = (0..t).map(|s| (s * n / t) / align * align).collect();
    b.push(n);
    b
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Every item runs exactly once, whatever the sections and the number of threads.
    #[test]
    fn every_item_runs_once() {
        for threads in [1, 2, 3] {
            let pool = rayon::ThreadPoolBuilder::new()
                .num_threads(threads)
                .build()
                .expect("pool");
            pool.install(|| {
                for bounds in [
                    vec![0, 10],
                    vec![0, 0, 7],
                    vec![0, 5, 9],
                    vec![0, 3, 3, 11],
                    sections(100, 8),
                ] {
                    let n = *bounds.last().expect("bounds");
                    let runs: Vec<AtomicUsize> = (0..n).map(|_| AtomicUsize::new(0)).collect();
                    for_each_in_sections(&bounds, |k| {
                        runs[k].fetch_add(1, Ordering::Relaxed);
                    });
                    let counts: Vec<usize> =
                        runs.iter().map(|r| r.load(Ordering::Relaxed)).collect();
                    assert_eq!(counts, vec![1; n], "bounds {bounds:?}, {threads} threads");
                }
            });
        }
    }

    /// Every item reaches its own index once, and the results come back in item order.
    #[test]
    fn map_hands_each_item_to_its_index() {
        for threads in [1, 2, 3] {
            let pool = rayon::ThreadPoolBuilder::new()
                .num_threads(threads)
                .build()
                .expect("pool");
            pool.install(|| {
                let mut data: Vec<usize> = vec![0; 40];
                let items: Vec<&mut [usize]> = data.chunks_mut(4).collect();
                let out = map_in_sections(&sections(10, 1), items, |k, chunk| {
                    chunk.iter_mut().for_each(|x| *x += k + 1);
                    10 * k
                });
                assert_eq!(out, (0..10).map(|k| 10 * k).collect::<Vec<_>>());
                let expected: Vec<usize> = (0..40).map(|i| i / 4 + 1).collect();
                assert_eq!(data, expected, "{threads} threads");
            });
        }
    }

    #[test]
    fn sections_are_aligned_and_cover_everything() {
        let b = sections(1000, 32);
        assert_eq!(b.first(), Some(&0));
        assert_eq!(b.last(), Some(&1000));
        assert!(b.windows(2).all(|w| w[0] <= w[1]));
        assert!(b[..b.len() - 1].iter().all(|x| x % 32 == 0));
    }
}

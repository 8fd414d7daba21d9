//! Data parallelism on scoped threads, one per available core: [`map`] over items and
//! [`try_chunks_mut`] over blocks of an output slice. Work is handed out in order from a shared
//! counter (the cores of a shared machine do not run at the same speed, and costly items, such as
//! grid points without trim, must not pile up on one thread). The threads live for one call
//! only: nothing keeps running inside an FMU that its importer unloads, or across a `fork()` of
//! the Python process (whose child would wait forever on a persistent pool's threads).

use std::sync::Mutex;
use std::sync::atomic::{AtomicBool, AtomicUsize, Ordering};

/// Threads for `tasks` independent tasks: one per available core, at most one per task.
fn threads_for(tasks: usize) -> usize {
    std::thread::available_parallelism().map_or(1, |n| n.get()).min(tasks).max(1)
}

/// `f` over `items`, results in order. The items are handed out one at a time.
pub fn map<T: Sync, R: Send>(items: &[T], f: impl Fn(&T) -> R + Sync) -> Vec<R> {
    let threads = threads_for(items.len());
    if threads == 1 {
        return items.iter().map(&f).collect();
    }
    let next = AtomicUsize::new(0);
    let mut done: Vec<(usize, R)> = std::thread::scope(|s| {
        let handles: Vec<_> = (0..threads)
            .map(|_| {
                s.spawn(|| {
                    let mut mine = vec![];
                    loop {
                        let k = next.fetch_add(1, Ordering::Relaxed);
                        if k >= items.len() {
                            break mine;
                        }
                        mine.push((k, f(&items[k])));
                    }
                })
            })
            .collect();
        handles.into_iter().flat_map(|h| h.join().expect("a worker thread panicked")).collect()
    });
    done.sort_unstable_by_key(|(k, _)| *k);
    done.into_iter().map(|(_, r)| r).collect()
}

/// `f(c, block)` over the blocks of `out` (`block_len` elements each, the last one shorter), `c`
/// the block's index, blocks handed out in order. After a block fails no new block is started,
/// and the error returned is that of the failing block with the smallest index: every block
/// before it was handed out earlier and runs to its end, so for an `f` that stops at its first
/// failing element the error is the first in the whole of `out`, as in a sequential loop.
pub fn try_chunks_mut<T: Send, E: Send>(
    out: &mut [T],
    block_len: usize,
    f: impl Fn(usize, &mut [T]) -> Result<(), E> + Sync,
) -> Result<(), E> {
    assert!(block_len > 0, "block_len must be positive");
    let threads = threads_for(out.len().div_ceil(block_len));
    if threads == 1 {
        return out.chunks_mut(block_len).enumerate().try_for_each(|(c, b)| f(c, b));
    }
    let blocks = Mutex::new(out.chunks_mut(block_len).enumerate());
    let failed = AtomicBool::new(false);
    let errors: Vec<(usize, E)> = std::thread::scope(|s| {
        let handles: Vec<_> = (0..threads)
            .map(|_| {
                s.spawn(|| {
                    while !failed.load(Ordering::Relaxed) {
                        let (c, block) = blocks.lock().expect("block queue").next()?;
                        if let Err(e) = f(c, block) {
                            failed.store(true, Ordering::Relaxed);
                            return Some((c, e));
                        }
                    }
                    None
                })
            })
            .collect();
        handles.into_iter().filter_map(|h| h.join().expect("a worker thread panicked")).collect()
    });
    match errors.into_iter().min_by_key(|(c, _)| *c) {
        Some((_, e)) => Err(e),
        None => Ok(()),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn map_keeps_the_order() {
        let items: Vec<u64> = (0..1000).collect();
        assert_eq!(map(&items, |&i| i * i), items.iter().map(|i| i * i).collect::<Vec<_>>());
        assert!(map(&[] as &[u64], |&i| i).is_empty());
    }

    /// Every element is visited once, in its own block; the error is the first failing element's
    /// whatever the thread timing (failures at 20 000 and 70 000, the later one in a fast block).
    #[test]
    fn chunks_cover_the_slice_and_report_the_first_failure() {
        let mut out = vec![0u32; 100_003];
        try_chunks_mut(&mut out, 256, |c, b| -> Result<(), usize> {
            for (r, v) in b.iter_mut().enumerate() {
                *v = (c * 256 + r) as u32;
            }
            Ok(())
        })
        .unwrap();
        assert!(out.iter().enumerate().all(|(i, &v)| v as usize == i));
        for _ in 0..20 {
            let mut out = vec![0u8; 100_000];
            let r = try_chunks_mut(&mut out, 256, |c, b| {
                for r in 0..b.len() {
                    let i = c * 256 + r;
                    if i == 20_000 {
                        std::thread::sleep(std::time::Duration::from_millis(2));
                        return Err(i);
                    }
                    if i == 70_000 {
                        return Err(i);
                    }
                }
                Ok(())
            });
            assert_eq!(r, Err(20_000));
        }
    }
}

//! Parallel loops that run inline when rayon has one thread.
//!
//! A rayon parallel iterator called from a thread outside the pool hands the work to
//! the pool's workers and puts the caller to sleep until it is done. With one worker
//! that hand-off is pure overhead, and on a loaded machine its wake-up latency (the
//! worker and then the caller must be scheduled again) costs far more wall time than
//! the loop itself. These helpers therefore run the loop on the calling thread when
//! the current pool has one thread. The results do not depend on the choice: every
//! loop here writes disjoint elements, and the reductions are order-independent.

use rayon::prelude::*;

/// Whether the current rayon pool has a single thread (the loops below then run inline).
#[inline]
pub fn serial() -> bool {
    rayon::current_num_threads() <= 1
}

/// `f(i)` for every i in `0..n`: in parallel (pieces of at least `min_len`) or inline.
pub fn for_each_index<F: Fn(usize) + Sync + Send>(n: usize, min_len: usize, f: F) {
    if serial() {
        (0..n).for_each(f)
    } else {
        (0..n).into_par_iter().with_min_len(min_len).for_each(f)
    }
}

/// `f(i, &mut v[i])` for every element of `v`: in parallel or inline.
pub fn for_each_mut<T: Send, F: Fn(usize, &mut T) + Sync + Send>(v: &mut [T], min_len: usize, f: F) {
    if serial() {
        v.iter_mut().enumerate().for_each(|(i, x)| f(i, x))
    } else {
        v.par_iter_mut().enumerate().with_min_len(min_len).for_each(|(i, x)| f(i, x))
    }
}

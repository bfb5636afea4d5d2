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
use std::cell::Cell;

thread_local! {
    /// Set inside [`serially`]: the loops run inline whatever the pool size.
    static FORCED_SERIAL: Cell<bool> = const { Cell::new(false) };
}

/// Whether the loops below run inline: the current rayon pool has a single thread, or
/// the caller is inside [`serially`].
#[inline]
pub fn serial() -> bool {
    FORCED_SERIAL.with(|f| f.get()) || rayon::current_num_threads() <= 1
}

/// Run `f` with every loop of this module (and every engine pass that asks [`serial`])
/// inline on the calling thread. Used by the engine's own thread team
/// ([`super::team::Team`]) for the phases it does not split itself, so that they do not
/// wake the rayon pool while the team's helpers spin.
pub fn serially<R>(f: impl FnOnce() -> R) -> R {
    struct Restore(bool);
    impl Drop for Restore {
        fn drop(&mut self) {
            FORCED_SERIAL.with(|c| c.set(self.0));
        }
    }
    let _restore = Restore(FORCED_SERIAL.with(|c| c.replace(true)));
    f()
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

/// Pieces of this many indices for a team (in one share of pieces per member).
const TEAM_PIECE: usize = 1024;

/// `f(lo, hi)` over contiguous pieces `lo..hi` covering `0..n`: pieces of `TEAM_PIECE`
/// shared by the members of `team` ([`super::team::Team::blocks`]), else rayon pieces
/// (four per thread), else one piece inline when [`serial`]. The pieces must write
/// disjoint data; the results then do not depend on how `0..n` was cut.
pub fn ranges<F: Fn(usize, usize) + Sync>(team: Option<&super::team::Team>, n: usize, f: F) {
    if let Some(t) = team {
        t.blocks(n.div_ceil(TEAM_PIECE), |b| f(b * TEAM_PIECE, ((b + 1) * TEAM_PIECE).min(n)));
    } else if serial() || n < 1024 {
        f(0, n)
    } else {
        let pieces = 4 * rayon::current_num_threads();
        (0..pieces).into_par_iter().with_min_len(1).for_each(|c| f(n * c / pieces, n * (c + 1) / pieces));
    }
}

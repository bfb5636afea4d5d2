//! A persistent team of threads for the time loop of one [`super::World`].
//!
//! A rayon parallel loop called from a thread outside the pool hands its work to the
//! pool and puts the caller to sleep on a lock until the work is done; a pool worker
//! that finds no work yields a few dozen times and then sleeps too. A time step of the
//! N = 8000 benchmark takes ~0.4 ms on two cores and has three parallel passes with
//! serial gaps between them, so every step paid several sleeps and wake-ups (about two
//! voluntary context switches per step were counted with two threads), each of them a
//! wake-up latency on the critical path.
//!
//! The team instead keeps `size − 1` helper threads of its own beside the calling
//! thread, which is member 0 and does its share of every job. Between jobs a helper
//! spins, then yields its core, and only after that parks; the caller waits for the
//! helpers by spinning, then yielding, never by sleeping. A job is one closure
//! `f(member)` run once by every member; [`Barrier`] synchronises the members inside a
//! job. Results never depend on the team: every job writes disjoint data, and which
//! member runs which part does not change any value (the engine's sums have a fixed
//! order independent of the split).

use std::cell::UnsafeCell;
use std::sync::atomic::{AtomicBool, AtomicU64, AtomicUsize, Ordering};
use std::sync::{Arc, Condvar, Mutex};
use std::thread::JoinHandle;

/// `spin_loop` rounds before a waiting member starts to yield its core.
const SPIN_ROUNDS: u32 = 4_000;
/// `yield_now` rounds of an idle helper before it parks.
const YIELD_ROUNDS: u32 = 400;

/// The job of the current epoch: a borrowed closure with its lifetime erased (valid
/// until every helper has decremented `pending`).
type Job = dyn Fn(usize) + Sync;

struct Shared {
    size: usize,
    /// Incremented once per job; helpers run the job of each new epoch.
    epoch: AtomicU64,
    job: UnsafeCell<*const Job>,
    /// Helpers that have not finished the current job.
    pending: AtomicUsize,
    /// Helpers parked (or about to park) on `cv`.
    parked: AtomicUsize,
    lock: Mutex<()>,
    cv: Condvar,
    exit: AtomicBool,
    panicked: AtomicBool,
}

// SAFETY: `job` is written by the caller only while no helper reads it (before the epoch
// is published, after every helper finished the previous job); the rest is atomics and
// a mutex.
unsafe impl Sync for Shared {}
unsafe impl Send for Shared {}

/// A team of `size` members: the calling thread (member 0) and `size − 1` helpers.
pub struct Team {
    shared: Arc<Shared>,
    handles: Vec<JoinHandle<()>>,
}

/// Wait until `done()` holds: spin first, then yield the core between checks.
#[inline]
fn wait_until(mut done: impl FnMut() -> bool) {
    let mut rounds = 0u32;
    while !done() {
        if rounds < SPIN_ROUNDS {
            std::hint::spin_loop();
            rounds += 1;
        } else {
            std::thread::yield_now();
        }
    }
}

impl Team {
    /// A team of `size` ≥ 1 members (spawns `size − 1` threads).
    pub fn new(size: usize) -> Self {
        let size = size.max(1);
        let dummy: &Job = &|_| {};
        let shared = Arc::new(Shared {
            size,
            epoch: AtomicU64::new(0),
            // SAFETY: a 'static closure; replaced before any helper runs a job.
            job: UnsafeCell::new(dummy as *const Job),
            pending: AtomicUsize::new(0),
            parked: AtomicUsize::new(0),
            lock: Mutex::new(()),
            cv: Condvar::new(),
            exit: AtomicBool::new(false),
            panicked: AtomicBool::new(false),
        });
        let handles = (1..size)
            .map(|m| {
                let s = Arc::clone(&shared);
                std::thread::Builder::new()
                    .name(format!("dem-team-{m}"))
                    .spawn(move || helper(&s, m))
                    .expect("spawning a DEM team thread")
            })
            .collect();
        Self { shared, handles }
    }

    /// Number of members (the caller included).
    pub fn size(&self) -> usize {
        self.shared.size
    }

    /// Run `f(member)` for every member 0..size (member 0 on the calling thread) and
    /// return when all have finished. A panic in any member is re-raised here, after
    /// every member has stopped using `f`.
    pub fn run(&self, f: &(dyn Fn(usize) + Sync)) {
        let s = &*self.shared;
        if s.size == 1 {
            f(0);
            return;
        }
        // SAFETY: every helper finished the previous job (pending was 0 when the last
        // `run` returned), so nobody reads `job` now. The lifetime is erased: `run` does
        // not return before every helper is done with `f`.
        unsafe {
            *s.job.get() = std::mem::transmute::<&(dyn Fn(usize) + Sync), *const Job>(f);
        }
        s.pending.store(s.size - 1, Ordering::Relaxed);
        s.epoch.fetch_add(1, Ordering::SeqCst);
        if s.parked.load(Ordering::SeqCst) > 0 {
            let _g = s.lock.lock().unwrap_or_else(|e| e.into_inner());
            s.cv.notify_all();
        }
        let mine = std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| f(0)));
        wait_until(|| s.pending.load(Ordering::Acquire) == 0);
        if let Err(p) = mine {
            std::panic::resume_unwind(p);
        }
        if s.panicked.swap(false, Ordering::Relaxed) {
            panic!("a DEM team thread panicked");
        }
    }
}

fn helper(s: &Shared, member: usize) {
    let mut seen = 0u64;
    loop {
        // Wait for a new epoch: spin, yield, then park.
        let mut rounds = 0u32;
        loop {
            if s.exit.load(Ordering::Acquire) {
                return;
            }
            let e = s.epoch.load(Ordering::Acquire);
            if e != seen {
                seen = e;
                break;
            }
            if rounds < SPIN_ROUNDS {
                std::hint::spin_loop();
            } else if rounds < SPIN_ROUNDS + YIELD_ROUNDS {
                std::thread::yield_now();
            } else {
                let mut g = s.lock.lock().unwrap_or_else(|e| e.into_inner());
                s.parked.fetch_add(1, Ordering::SeqCst);
                while s.epoch.load(Ordering::SeqCst) == seen && !s.exit.load(Ordering::SeqCst) {
                    g = s.cv.wait(g).unwrap_or_else(|e| e.into_inner());
                }
                s.parked.fetch_sub(1, Ordering::SeqCst);
                rounds = 0;
                continue;
            }
            rounds += 1;
        }
        // SAFETY: the job of this epoch stays valid until `pending` reaches 0.
        let f = unsafe { &**s.job.get() };
        if std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| f(member))).is_err() {
            s.panicked.store(true, Ordering::Relaxed);
        }
        s.pending.fetch_sub(1, Ordering::Release);
    }
}

impl Drop for Team {
    fn drop(&mut self) {
        let s = &*self.shared;
        s.exit.store(true, Ordering::SeqCst);
        {
            let _g = s.lock.lock().unwrap_or_else(|e| e.into_inner());
            s.cv.notify_all();
        }
        for h in self.handles.drain(..) {
            let _ = h.join();
        }
    }
}

impl std::fmt::Debug for Team {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Team").field("size", &self.shared.size).finish()
    }
}

/// A reusable barrier for the members of one team job (all `size` members must call
/// [`Barrier::wait`] the same number of times). It spins, then yields; it never parks,
/// so it is only for members that run concurrently on their own threads (a [`Team`]'s).
#[derive(Debug)]
pub struct Barrier {
    size: usize,
    count: AtomicUsize,
    generation: AtomicUsize,
}

impl Barrier {
    /// A barrier for `size` members.
    pub fn new(size: usize) -> Self {
        Self { size, count: AtomicUsize::new(0), generation: AtomicUsize::new(0) }
    }

    /// Block until all members have called `wait` (memory written before the call by
    /// any member is visible to every member after it).
    pub fn wait(&self) {
        let g = self.generation.load(Ordering::Acquire);
        if self.count.fetch_add(1, Ordering::AcqRel) + 1 == self.size {
            self.count.store(0, Ordering::Relaxed);
            self.generation.store(g.wrapping_add(1), Ordering::Release);
        } else {
            wait_until(|| self.generation.load(Ordering::Acquire) != g);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_member_runs_each_job_once_and_sees_the_others_writes() {
        let team = Team::new(3);
        let hits: Vec<AtomicUsize> = (0..3).map(|_| AtomicUsize::new(0)).collect();
        let data: Vec<AtomicUsize> = (0..3).map(|_| AtomicUsize::new(0)).collect();
        let bar = Barrier::new(3);
        for round in 1..=200usize {
            team.run(&|m| {
                hits[m].fetch_add(1, Ordering::Relaxed);
                data[m].store(round * 10 + m, Ordering::Relaxed);
                bar.wait();
                // After the barrier every member sees every member's write of this round.
                for (k, d) in data.iter().enumerate() {
                    assert_eq!(d.load(Ordering::Relaxed), round * 10 + k);
                }
                bar.wait();
            });
        }
        for h in &hits {
            assert_eq!(h.load(Ordering::Relaxed), 200);
        }
    }

    #[test]
    fn a_helper_panic_reaches_the_caller() {
        let team = Team::new(2);
        let r = std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| {
            team.run(&|m| {
                if m == 1 {
                    panic!("member 1 fails");
                }
            })
        }));
        assert!(r.is_err());
        // The team still works afterwards.
        let n = AtomicUsize::new(0);
        team.run(&|_| {
            n.fetch_add(1, Ordering::Relaxed);
        });
        assert_eq!(n.load(Ordering::Relaxed), 2);
    }
}

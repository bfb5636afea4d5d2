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
//! thread, which is member 0 and works on every job. Between jobs a helper spins, then
//! yields its core, and only after that parks; a waiting member spins, then yields (and
//! sleeps between checks only when the machine is oversubscribed). A job is one closure
//! `f(member)`; its work is cut into [`Blocks`] that the members take in turn, so a
//! helper that is late (descheduled by a loaded machine) or never joins holds nobody
//! up: the caller then does the work alone. Results never depend on the team: every
//! block writes disjoint data, and which member runs which block does not change any
//! value (the engine's sums have a fixed order independent of the split).

use std::cell::UnsafeCell;
use std::sync::atomic::{AtomicBool, AtomicU64, AtomicUsize, Ordering};
use std::sync::{Arc, Condvar, Mutex};
use std::thread::JoinHandle;

/// `spin_loop` rounds before a waiting member starts to yield its core.
const SPIN_ROUNDS: u32 = 4_000;
/// `yield_now` rounds of an idle helper before it parks, and of a waiting caller before
/// it sleeps between checks (the machine is then oversubscribed).
const YIELD_ROUNDS: u32 = 400;

/// The job of the current epoch: a borrowed closure with its lifetime erased (valid
/// while the epoch is open, and for every helper that entered it until it leaves).
type Job = dyn Fn(usize) + Sync;

struct Shared {
    size: usize,
    /// Incremented once per job; helpers join the job of each new epoch.
    epoch: AtomicU64,
    /// The last epoch closed to new entrants.
    closed: AtomicU64,
    job: UnsafeCell<*const Job>,
    /// Helpers inside the current job.
    active: AtomicUsize,
    /// Helpers parked (or about to park) on `cv`.
    parked: AtomicUsize,
    lock: Mutex<()>,
    cv: Condvar,
    exit: AtomicBool,
    panicked: AtomicBool,
}

// SAFETY: `job` is written by the caller only while no helper can read it (between
// closing an epoch, with no helper inside, and publishing the next); the rest is
// atomics and a mutex.
unsafe impl Sync for Shared {}
unsafe impl Send for Shared {}

/// A team of `size` members: the calling thread (member 0) and `size − 1` helpers.
pub struct Team {
    shared: Arc<Shared>,
    handles: Vec<JoinHandle<()>>,
}

/// Wait until `done()` holds: spin first, then yield the core between checks, and on an
/// oversubscribed machine sleep briefly between checks.
#[inline]
pub fn wait_until(mut done: impl FnMut() -> bool) {
    let mut rounds = 0u32;
    while !done() {
        if rounds < SPIN_ROUNDS {
            std::hint::spin_loop();
        } else if rounds < SPIN_ROUNDS + YIELD_ROUNDS {
            std::thread::yield_now();
        } else {
            std::thread::sleep(std::time::Duration::from_micros(20));
        }
        rounds = rounds.saturating_add(1);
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
            closed: AtomicU64::new(0),
            job: UnsafeCell::new(dummy as *const Job),
            active: AtomicUsize::new(0),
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

    /// Run `f(0)` on the calling thread while every helper that is free joins with
    /// `f(member)`; return once `f(0)` has returned and every helper that joined has
    /// left. Helpers may join late or not at all (a helper descheduled by the system
    /// never holds the caller up), so `f` must share its work dynamically (e.g. through
    /// [`Blocks`]) and `f(0)` must return only when all of it is done. A panic in any
    /// member is re-raised here, after every member has stopped using `f`.
    pub fn run(&self, f: &(dyn Fn(usize) + Sync)) {
        let s = &*self.shared;
        if s.size == 1 {
            f(0);
            return;
        }
        // SAFETY: the previous epoch is closed and no helper is inside it, so nobody reads
        // `job` now. The lifetime is erased: `run` does not return before the epoch is
        // closed and every helper that entered it has left.
        unsafe {
            *s.job.get() = std::mem::transmute::<&(dyn Fn(usize) + Sync), *const Job>(f);
        }
        let e = s.epoch.fetch_add(1, Ordering::SeqCst) + 1;
        if s.parked.load(Ordering::SeqCst) > 0 {
            let _g = s.lock.lock().unwrap_or_else(|e| e.into_inner());
            s.cv.notify_all();
        }
        let mine = std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| f(0)));
        s.closed.store(e, Ordering::SeqCst);
        wait_until(|| s.active.load(Ordering::SeqCst) == 0);
        if let Err(p) = mine {
            std::panic::resume_unwind(p);
        }
        if s.panicked.swap(false, Ordering::Relaxed) {
            panic!("a DEM team thread panicked");
        }
    }

    /// `f(b)` for every block b in `0..n`, the blocks taken in turn by the members;
    /// returns when all are done.
    pub fn blocks(&self, n: usize, f: impl Fn(usize) + Sync) {
        let b = Blocks::new(n);
        self.run(&|_| {
            b.work(&f);
            b.wait();
        });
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
        // Enter the epoch unless the caller has closed it already.
        s.active.fetch_add(1, Ordering::SeqCst);
        if s.closed.load(Ordering::SeqCst) >= seen || s.epoch.load(Ordering::SeqCst) != seen {
            s.active.fetch_sub(1, Ordering::SeqCst);
            continue;
        }
        // SAFETY: the epoch is open and we are counted in `active`: the caller neither
        // returns nor replaces `job` before we leave.
        let f = unsafe { &**s.job.get() };
        if std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| f(member))).is_err() {
            s.panicked.store(true, Ordering::Relaxed);
        }
        s.active.fetch_sub(1, Ordering::SeqCst);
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

/// `n` blocks of work shared by the members of a team job: each member takes the next
/// free block until none is left ([`Blocks::work`]); [`Blocks::wait`] returns when every
/// block is done (whoever took it), with its writes visible.
#[derive(Debug)]
pub struct Blocks {
    n: usize,
    next: AtomicUsize,
    done: AtomicUsize,
}

impl Blocks {
    /// `n` blocks, none taken.
    pub fn new(n: usize) -> Self {
        Self { n, next: AtomicUsize::new(0), done: AtomicUsize::new(0) }
    }

    /// Take free blocks and run `f(block)` on each until none is left.
    pub fn work(&self, f: &(impl Fn(usize) + ?Sized)) {
        loop {
            let b = self.next.fetch_add(1, Ordering::Relaxed);
            if b >= self.n {
                return;
            }
            f(b);
            self.done.fetch_add(1, Ordering::Release);
        }
    }

    /// Wait until every block is done.
    pub fn wait(&self) {
        wait_until(|| self.done.load(Ordering::Acquire) >= self.n);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_block_runs_once_and_its_writes_are_visible_after_wait() {
        let team = Team::new(3);
        let data: Vec<AtomicUsize> = (0..64).map(|_| AtomicUsize::new(0)).collect();
        for round in 1..=300usize {
            let (p1, p2) = (Blocks::new(64), Blocks::new(64));
            team.run(&|_| {
                p1.work(&|b| {
                    data[b].fetch_add(round, Ordering::Relaxed);
                });
                p1.wait();
                // After the wait every block of phase 1 is done, whoever ran it.
                p2.work(&|b| assert_eq!(data[63 - b].load(Ordering::Relaxed), round * (round + 1) / 2));
                p2.wait();
            });
        }
        let hits = AtomicUsize::new(0);
        team.blocks(1000, |_| {
            hits.fetch_add(1, Ordering::Relaxed);
        });
        assert_eq!(hits.load(Ordering::Relaxed), 1000);
    }

    #[test]
    fn a_helper_panic_reaches_the_caller() {
        let team = Team::new(2);
        let joined = AtomicBool::new(false);
        let r = std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| {
            team.run(&|m| {
                if m == 1 {
                    joined.store(true, Ordering::SeqCst);
                    panic!("member 1 fails");
                }
                // The caller keeps the job open until the helper has joined.
                wait_until(|| joined.load(Ordering::SeqCst));
            })
        }));
        assert!(r.is_err());
        // The team still works afterwards.
        let n = AtomicUsize::new(0);
        team.blocks(10, |_| {
            n.fetch_add(1, Ordering::Relaxed);
        });
        assert_eq!(n.load(Ordering::Relaxed), 10);
    }
}

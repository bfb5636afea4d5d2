//! Independent in-process runs, several at a time, each alone on one thread.
//!
//! The fidelity ladders time every run and the deposition stage runs a few long scenes of
//! ~500–2 000 spheres, where the engine's own two threads give little (the 1→2-thread
//! speed-up is 1.2–1.3×, bench/results). Running two whole runs at once, each on a
//! private one-thread rayon pool, uses both cores fully, and each run's CPU time is the
//! CPU time of its own thread ([`thread_cpu_seconds`]): its cost, whatever runs beside it.
//! The engine gives the same bits on one thread as on two, so the results do not depend
//! on how the runs are spread; they come back in input order.

use std::sync::atomic::{AtomicUsize, Ordering};
use std::sync::Mutex;

/// Run `f(i, job_i)` for every job, at most `workers` at a time, each call on its own
/// one-thread rayon pool (so that any `par_iter` inside it runs on that thread alone);
/// `done()` after each call returns. Results in input order.
pub fn run_isolated<T: Send, R: Send>(
    jobs: Vec<T>,
    workers: usize,
    f: &(dyn Fn(usize, T) -> R + Sync),
    done: &(dyn Fn() + Sync),
) -> Vec<R> {
    let n = jobs.len();
    let slots: Vec<Mutex<Option<T>>> = jobs.into_iter().map(|j| Mutex::new(Some(j))).collect();
    let out: Vec<Mutex<Option<R>>> = (0..n).map(|_| Mutex::new(None)).collect();
    let next = AtomicUsize::new(0);
    std::thread::scope(|s| {
        for _ in 0..workers.clamp(1, n.max(1)) {
            s.spawn(|| {
                let pool = rayon::ThreadPoolBuilder::new().num_threads(1).build().expect("a one-thread rayon pool");
                loop {
                    let i = next.fetch_add(1, Ordering::Relaxed);
                    if i >= n {
                        break;
                    }
                    let job = slots[i].lock().expect("job slot").take().expect("each job is claimed once");
                    let r = pool.install(|| f(i, job));
                    *out[i].lock().expect("result slot") = Some(r);
                    done();
                }
            });
        }
    });
    out.into_iter().map(|m| m.into_inner().expect("result slot").expect("every job ran")).collect()
}

/// CPU time (user + system) of the calling thread so far, s; NaN where unavailable
/// (non-Unix).
pub fn thread_cpu_seconds() -> f64 {
    #[cfg(unix)]
    {
        let mut ts = libc::timespec { tv_sec: 0, tv_nsec: 0 };
        // SAFETY: `ts` is a valid, writable timespec; the clock id is a constant.
        let rc = unsafe { libc::clock_gettime(libc::CLOCK_THREAD_CPUTIME_ID, &mut ts) };
        if rc == 0 {
            return ts.tv_sec as f64 + ts.tv_nsec as f64 * 1e-9;
        }
        f64::NAN
    }
    #[cfg(not(unix))]
    {
        f64::NAN
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn results_keep_input_order_and_every_job_runs_once() {
        let count = AtomicUsize::new(0);
        let r = run_isolated((0..17u64).collect(), 3, &|i, j| (i as u64, j * j), &|| {
            count.fetch_add(1, Ordering::Relaxed);
        });
        assert_eq!(count.load(Ordering::Relaxed), 17);
        for (k, (i, sq)) in r.iter().enumerate() {
            assert_eq!(*i, k as u64);
            assert_eq!(*sq, (k * k) as u64);
        }
    }

    #[test]
    fn a_job_sees_a_one_thread_pool_and_its_thread_cpu_time_grows() {
        let r = run_isolated(
            vec![(); 2],
            2,
            &|_, ()| {
                let c0 = thread_cpu_seconds();
                let mut x = 0u64;
                for k in 0..20_000_000u64 {
                    x = x.wrapping_mul(6364136223846793005).wrapping_add(k);
                }
                std::hint::black_box(x);
                (rayon::current_num_threads(), thread_cpu_seconds() - c0)
            },
            &|| {},
        );
        for (threads, cpu) in r {
            assert_eq!(threads, 1);
            assert!(cpu > 0.0 && cpu < 60.0, "thread CPU {cpu} s");
        }
    }
}

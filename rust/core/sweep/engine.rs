//! The batch engine: R realisations × P design points × S speeds, run on
//! all cores by rayon, chunk by chunk.
//!
//! Reproducibility: a task's result depends only on the task (point, speed,
//! realisation) — each road realisation is a pure function of (seed,
//! realisation) — and results are collected in task order, so the output is
//! bit-identical for any thread count or chunk size. The same realisation
//! index is used at every point and speed (common random numbers).

use rayon::prelude::*;

use crate::error::{Error, Result};

/// One run of a sweep.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub struct Task {
    /// Design-point index.
    pub point: usize,
    /// Speed index.
    pub speed: usize,
    /// Road realisation index.
    pub realisation: u64,
}

/// Every task of a full grid, ordered point-major, then speed, then realisation.
#[must_use]
pub fn task_grid(n_points: usize, n_speeds: usize, n_realisations: u64) -> Vec<Task> {
    let mut out = Vec::with_capacity(n_points * n_speeds * n_realisations as usize);
    for point in 0..n_points {
        for speed in 0..n_speeds {
            for realisation in 0..n_realisations {
                out.push(Task { point, speed, realisation });
            }
        }
    }
    out
}

/// Hooks the caller uses between chunks (the Python binding checks for
/// Ctrl-C and updates a progress bar here).
pub trait BatchControl {
    /// Called after each chunk with the number of tasks done; return
    /// `Err` to stop (the results so far are returned to the caller via
    /// `on_chunk`'s side effects, e.g. persisted).
    fn after_chunk(&mut self, done: usize, total: usize) -> Result<()>;
}

impl BatchControl for () {
    fn after_chunk(&mut self, _done: usize, _total: usize) -> Result<()> {
        Ok(())
    }
}

/// Run `work` on every task, `chunk` tasks at a time, on `threads` threads
/// (all cores when `None`). A failed task yields its error in place; the
/// sweep goes on. `on_chunk` receives each finished chunk's results in order.
pub fn run_tasks<T, F, C>(
    tasks: &[Task],
    chunk: usize,
    threads: Option<usize>,
    work: F,
    mut on_chunk: C,
    control: &mut dyn BatchControl,
) -> Result<()>
where
    T: Send,
    F: Fn(&Task) -> Result<T> + Sync,
    C: FnMut(&[Task], Vec<Result<T>>) -> Result<()>,
{
    if chunk == 0 {
        return Err(Error::parameter("chunk", 0, ">= 1"));
    }
    let pool = match threads {
        Some(0) => return Err(Error::parameter("n_threads", 0, ">= 1")),
        Some(n) => Some(
            rayon::ThreadPoolBuilder::new()
                .num_threads(n)
                .build()
                .map_err(|e| Error::Resource { what: format!("thread pool of {n} threads: {e}") })?,
        ),
        None => None,
    };
    let mut done = 0;
    for part in tasks.chunks(chunk) {
        let compute = || part.par_iter().map(&work).collect::<Vec<Result<T>>>();
        let results = match &pool {
            Some(p) => p.install(compute),
            None => compute(),
        };
        on_chunk(part, results)?;
        done += part.len();
        control.after_chunk(done, tasks.len())?;
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    fn work(t: &Task) -> Result<f64> {
        // A deterministic, order-independent function of the task.
        let mut x = (t.realisation as f64 + 1.0) * 0.618 + t.point as f64 * 1.3 + t.speed as f64;
        for _ in 0..100 {
            x = (x * 1.000_1).sin() + 1.5;
        }
        Ok(x)
    }

    fn collect(threads: Option<usize>, chunk: usize) -> Vec<f64> {
        let tasks = task_grid(3, 2, 17);
        let mut out = Vec::new();
        let r = run_tasks(
            &tasks,
            chunk,
            threads,
            work,
            |_, res| {
                out.extend(res.into_iter().map(|r| r.unwrap_or(f64::NAN)));
                Ok(())
            },
            &mut (),
        );
        assert!(r.is_ok());
        out
    }

    #[test]
    fn results_do_not_depend_on_threads_or_chunks() {
        let a = collect(Some(1), 1000);
        assert_eq!(a.len(), 102);
        for (threads, chunk) in [(Some(2), 7), (Some(3), 1), (None, 50)] {
            let b = collect(threads, chunk);
            assert!(a.iter().zip(&b).all(|(x, y)| x.to_bits() == y.to_bits()));
        }
    }
}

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
    on_chunk: C,
    control: &mut dyn BatchControl,
) -> Result<()>
where
    T: Send,
    F: Fn(&Task) -> Result<T> + Sync,
    C: FnMut(&[Task], Vec<Result<T>>) -> Result<()>,
{
    run_task_groups(tasks, chunk, threads, 1, |group| group.iter().map(&work).collect(), on_chunk, control)
}

/// As [`run_tasks`], handing `work` groups of up to `group` consecutive tasks
/// of the same design point and speed (the stepped runs advance several
/// realisations at once); `work` returns one result per task, in order. A
/// task's result must not depend on its group (the runners guarantee it), so
/// the output is still the same for any thread count, chunk or group size.
pub fn run_task_groups<T, F, C>(
    tasks: &[Task],
    chunk: usize,
    threads: Option<usize>,
    group: usize,
    work: F,
    mut on_chunk: C,
    control: &mut dyn BatchControl,
) -> Result<()>
where
    T: Send,
    F: Fn(&[Task]) -> Vec<Result<T>> + Sync,
    C: FnMut(&[Task], Vec<Result<T>>) -> Result<()>,
{
    if chunk == 0 {
        return Err(Error::parameter("chunk", 0, ">= 1"));
    }
    let group = group.max(1);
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
        // Groups: runs of at most `group` tasks sharing point and speed.
        let mut groups = Vec::new();
        let mut start = 0;
        for i in 1..=part.len() {
            let split = i == part.len() || i - start == group || (part[i].point, part[i].speed) != (part[start].point, part[start].speed);
            if split {
                groups.push(&part[start..i]);
                start = i;
            }
        }
        let compute = || {
            groups
                .par_iter()
                .flat_map_iter(|g| {
                    let mut r = work(g);
                    // A result per task, whatever `work` returned.
                    r.resize_with(g.len(), || {
                        Err(Error::Numerical { what: "internal: the runner returned no result for this task".into() })
                    });
                    r
                })
                .collect::<Vec<Result<T>>>()
        };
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

    /// Groups hold consecutive tasks of one point and speed, every task once, in order.
    #[test]
    fn groups_keep_point_and_speed_and_order() {
        let tasks = task_grid(2, 3, 5);
        for group in [1, 2, 4, 7] {
            let mut seen = Vec::new();
            let r = run_task_groups(
                &tasks,
                9,
                Some(2),
                group,
                |g: &[Task]| {
                    assert!(g.len() <= group && g.iter().all(|t| (t.point, t.speed) == (g[0].point, g[0].speed)));
                    g.iter().map(|t| Ok(*t)).collect()
                },
                |_, res| {
                    seen.extend(res.into_iter().flatten());
                    Ok(())
                },
                &mut (),
            );
            assert!(r.is_ok());
            assert_eq!(seen, tasks);
        }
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
